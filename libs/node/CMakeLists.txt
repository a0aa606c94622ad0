# Checkpoint files (state files, manifest, atomic writes): standard library only, so the
# coupler and the launcher use it without the node runtime.
add_library(wurster_checkpoint STATIC src/checkpoint.cpp)
target_include_directories(wurster_checkpoint PUBLIC include)
target_compile_features(wurster_checkpoint PUBLIC cxx_std_20)
target_link_libraries(wurster_checkpoint PRIVATE wurster_warnings)

# Shared node runtime: handshake, request loop, signals, exit codes, checkpoint requests.
add_library(wurster_node STATIC src/node_runtime.cpp)
target_include_directories(wurster_node PUBLIC include)
target_link_libraries(wurster_node
  PUBLIC wurster_transport wurster_config wurster_proto wurster_checkpoint
  PRIVATE wurster_messages wurster_runconfig wurster_cli wurster_warnings)

add_executable(checkpoint_tests tests/checkpoint_tests.cpp)
target_link_libraries(checkpoint_tests PRIVATE wurster_checkpoint GTest::gtest_main wurster_warnings)
gtest_discover_tests(checkpoint_tests TEST_PREFIX "checkpoint.")
