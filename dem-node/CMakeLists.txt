# dem-node: DEM kernel (Eigen + std only), its protocol side, and the executable.
add_library(wurster_dem_kernel STATIC src/dem_solver.cpp)
target_include_directories(wurster_dem_kernel PUBLIC include)
target_link_libraries(wurster_dem_kernel PUBLIC Eigen3::Eigen PRIVATE wurster_warnings)

add_library(wurster_dem_node STATIC src/dem_node.cpp)
target_link_libraries(wurster_dem_node PUBLIC wurster_dem_kernel wurster_node
  PRIVATE wurster_warnings)

add_executable(dem-node src/main.cpp)
target_link_libraries(dem-node PRIVATE wurster_dem_node wurster_warnings)

add_executable(dem_tests tests/dem_tests.cpp)
target_link_libraries(dem_tests PRIVATE wurster_dem_kernel GTest::gtest_main wurster_warnings)
gtest_discover_tests(dem_tests)
