# coupler: grid, exchange kernels (Eigen + drag), the run loop, and the executable.
# OpenMP: the per-particle part of the force evaluation runs on all cores (the nodes wait
# for the coupler then); the cell sums stay serial, so results do not depend on threads.
find_package(OpenMP REQUIRED COMPONENTS CXX)
add_library(wurster_exchange STATIC src/coupling_grid.cpp src/exchange.cpp src/coating.cpp
  src/balance_check.cpp)
target_include_directories(wurster_exchange PUBLIC include)
target_link_libraries(wurster_exchange PUBLIC Eigen3::Eigen wurster_drag
  PRIVATE OpenMP::OpenMP_CXX wurster_warnings)

add_library(wurster_coupler STATIC src/coupler.cpp)
target_link_libraries(wurster_coupler
  PUBLIC wurster_exchange wurster_transport wurster_config
  PRIVATE wurster_messages wurster_io wurster_checkpoint wurster_cfd wurster_runconfig
          wurster_warnings)

add_executable(coupler src/main.cpp)
target_link_libraries(coupler PRIVATE wurster_coupler wurster_runconfig wurster_io wurster_cli
  wurster_warnings)

add_executable(coupler_tests tests/coupler_tests.cpp)
target_link_libraries(coupler_tests PRIVATE wurster_exchange OpenMP::OpenMP_CXX GTest::gtest_main wurster_warnings)
gtest_discover_tests(coupler_tests)
