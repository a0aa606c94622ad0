# The coupler's exchange kernels (Eigen + drag): the coupling grid, the particle-to-grid
# mapping methods (one file each in src/mappings/, registered in src/mapping_registry.cpp),
# the forces and cell terms, the heat exchange, the gas walls, the coating classes and the
# balance check. In libs/ so that libs/runconfig reads the mapping methods' table without
# linking anything of coupler/ (issue 19; test libs.link_no_node_target). Headers and
# namespace stay the coupler's: wurster/coupler/*.hpp, wurster::coupler.
# Threads: the per-particle parts of the mapping and the force evaluation run in blocks on
# all cores (src/block_team.cpp; the nodes wait for the coupler then; OpenMP's thread count
# sets how many); the cell sums stay serial, so results do not depend on threads.
find_package(OpenMP REQUIRED COMPONENTS CXX)
file(GLOB WURSTER_MAPPING_METHODS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/mappings/*.cpp)
add_library(wurster_exchange STATIC src/block_team.cpp src/coupling_grid.cpp src/exchange.cpp src/mapping.cpp
  src/mapping_registry.cpp ${WURSTER_MAPPING_METHODS} src/gas_walls.cpp src/coating.cpp
  src/balance_check.cpp)
target_include_directories(wurster_exchange PUBLIC include)
target_link_libraries(wurster_exchange PUBLIC Eigen3::Eigen wurster_drag
  PRIVATE OpenMP::OpenMP_CXX wurster_warnings)

# The kernels: conservation, the drag and heat exchange, walls, coating, the balance check.
add_executable(coupler_tests tests/exchange_tests.cpp)
target_link_libraries(coupler_tests PRIVATE wurster_exchange OpenMP::OpenMP_CXX GTest::gtest_main wurster_warnings)
gtest_discover_tests(coupler_tests)

# The mapping methods against their references, and the schema built from their table.
add_executable(coupler_mapping_tests tests/mapping_tests.cpp)
target_link_libraries(coupler_mapping_tests PRIVATE wurster_exchange wurster_runconfig
  GTest::gtest_main wurster_warnings)
gtest_discover_tests(coupler_mapping_tests TEST_PREFIX "coupler.")

# The block team of the kernels: every block once, the caller not held up by late helpers.
add_executable(coupler_block_team_tests tests/block_team_tests.cpp)
target_link_libraries(coupler_block_team_tests PRIVATE wurster_exchange GTest::gtest_main wurster_warnings)
gtest_discover_tests(coupler_block_team_tests TEST_PREFIX "coupler.")
