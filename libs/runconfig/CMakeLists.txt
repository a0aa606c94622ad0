# The run-config schema shared by the launcher and every node.
add_library(wurster_runconfig STATIC src/run_schema.cpp src/dem_schema.cpp src/cfd_schema.cpp
  src/coupling_schema.cpp src/drying_schema.cpp src/geometry_schema.cpp src/ranges.cpp src/memory.cpp)
target_include_directories(wurster_runconfig PUBLIC include)
# wurster_contact_models (libs/contact_models) names the contact sub-models the dem.* keys
# offer: the same table the DEM kernel uses, without linking it. wurster_cfd_backends and
# wurster_drying_models (libs/, header-only, no library on the link line) the gas backends
# of cfd.backend and the drying models and transfer correlations of the drying.* keys;
# wurster_exchange (libs/exchange) the mapping methods of coupling.mapping.
target_link_libraries(wurster_runconfig PUBLIC wurster_config
  PRIVATE wurster_drag wurster_contact_models wurster_cfd_backends wurster_drying_models
  wurster_exchange wurster_warnings)

add_executable(runconfig_tests tests/runconfig_tests.cpp)
target_link_libraries(runconfig_tests PRIVATE wurster_runconfig GTest::gtest_main wurster_warnings)
gtest_discover_tests(runconfig_tests TEST_PREFIX "runconfig." DISCOVERY_TIMEOUT 30)
