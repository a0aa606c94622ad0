# Names, docs and the combination rule of the DEM contact sub-models (std only). Both the
# kernel (dem-node) and the config schema (libs/runconfig) link it, so the schema lists and
# checks the kernel's names without linking any dem-node library.
add_library(wurster_contact_models STATIC src/contact_models.cpp)
target_include_directories(wurster_contact_models PUBLIC include)
target_link_libraries(wurster_contact_models PRIVATE wurster_warnings)
