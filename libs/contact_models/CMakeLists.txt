# The DEM contact sub-models: each a type in its own header (include/wurster/dem/sub_models,
# std and Eigen only) with its name, doc, stored id and physics; the type lists of
# contact_model_list.hpp register them. The registry (names, docs, combination rule) is
# built here from those lists. Both the kernel (dem-node) and the config schema
# (libs/runconfig) link it, so the schema lists and checks the kernel's names without
# linking any dem-node library.
add_library(wurster_contact_models STATIC src/contact_models.cpp)
target_include_directories(wurster_contact_models PUBLIC include)
target_link_libraries(wurster_contact_models PUBLIC Eigen3::Eigen PRIVATE wurster_warnings)
