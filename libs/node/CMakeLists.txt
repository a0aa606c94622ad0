# Shared node runtime: handshake, request loop, signals, exit codes.
add_library(wurster_node STATIC src/node_runtime.cpp)
target_include_directories(wurster_node PUBLIC include)
target_link_libraries(wurster_node
  PUBLIC wurster_transport wurster_config wurster_proto
  PRIVATE wurster_messages wurster_runconfig wurster_warnings)
