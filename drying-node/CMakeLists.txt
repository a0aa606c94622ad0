# drying-node: per-particle heat, film drying and spray kernels (std only) and the executable.
add_library(wurster_drying STATIC src/lumped_heat.cpp src/properties.cpp src/transfer.cpp
  src/film_drying.cpp src/spray.cpp)
target_include_directories(wurster_drying PUBLIC include)
# The spray cone is libs/geometry's (one definition with the analysis regions).
target_link_libraries(wurster_drying PUBLIC wurster_geometry PRIVATE wurster_warnings)

add_executable(drying-node src/main.cpp src/drying_checkpoint.cpp)
target_link_libraries(drying-node PRIVATE wurster_drying wurster_node wurster_messages wurster_runconfig wurster_cli
  wurster_geometry_config wurster_warnings)

add_executable(drying_tests tests/drying_tests.cpp)
target_link_libraries(drying_tests PRIVATE wurster_drying wurster_runconfig GTest::gtest_main
  wurster_warnings)
gtest_discover_tests(drying_tests)
