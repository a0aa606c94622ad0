# drying-node: per-particle heat, film drying and spray kernels (std only), the drying models
# behind the protocol, the standalone driver, and the executable.
add_library(wurster_drying STATIC src/lumped_heat.cpp src/properties.cpp src/transfer.cpp
  src/film_drying.cpp src/spray.cpp)
target_include_directories(wurster_drying PUBLIC include)
# The spray cone is libs/geometry's (one definition with the analysis regions).
# The registration of the drying models and transfer correlations (drying_models.hpp) is
# libs/drying_models' (header-only; the config schema reads it too).
target_link_libraries(wurster_drying PUBLIC wurster_geometry wurster_drying_models
  PRIVATE wurster_warnings)

# Protocol side: DryingNode and the drying models with their checkpoints. Each model is one
# file in src/models/ (registered in drying_models.hpp), picked up here without a new line.
file(GLOB WURSTER_DRYING_MODELS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/models/*.cpp)
add_library(wurster_drying_node STATIC src/drying_node.cpp src/drying_model.cpp
  src/drying_checkpoint.cpp ${WURSTER_DRYING_MODELS})
target_link_libraries(wurster_drying_node PUBLIC wurster_drying wurster_node wurster_config
  wurster_proto PRIVATE wurster_geometry_config wurster_messages wurster_warnings)
add_library(wurster_drying_standalone STATIC src/standalone.cpp)
target_link_libraries(wurster_drying_standalone PUBLIC wurster_drying_node
  PRIVATE wurster_runconfig wurster_warnings)

# main.cpp parses (libs/cli), builds, runs, catches.
add_executable(drying-node src/main.cpp)
target_link_libraries(drying-node PRIVATE wurster_drying_node wurster_drying_standalone
  wurster_cli wurster_warnings)

add_executable(drying_tests tests/drying_tests.cpp)
target_link_libraries(drying_tests PRIVATE wurster_drying wurster_runconfig GTest::gtest_main
  wurster_warnings)
gtest_discover_tests(drying_tests)

# DryingNode, the model registry (a regression entry per model) and the standalone driver.
add_executable(drying_node_tests tests/drying_node_tests.cpp)
target_link_libraries(drying_node_tests PRIVATE wurster_drying_node wurster_drying_standalone
  wurster_runconfig GTest::gtest_main wurster_warnings)
gtest_discover_tests(drying_node_tests TEST_PREFIX "drying_node." DISCOVERY_TIMEOUT 30)
