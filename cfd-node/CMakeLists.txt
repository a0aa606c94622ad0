# cfd-node: gas backends chosen by name, and the executable.
add_library(wurster_cfd STATIC src/backend.cpp)
target_include_directories(wurster_cfd PUBLIC include)
target_link_libraries(wurster_cfd PUBLIC wurster_config wurster_proto PRIVATE wurster_warnings)

add_executable(cfd-node src/main.cpp)
target_link_libraries(cfd-node PRIVATE wurster_cfd wurster_node wurster_messages wurster_warnings)
