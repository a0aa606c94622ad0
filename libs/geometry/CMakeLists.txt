# Geometry kernel (Eigen + std only): analytic walls, STL meshes, the Wurster vessels and
# their analysis regions. Shared by dem-node (contacts), cfd-node (blocked faces) and
# analysis (regions).
add_library(wurster_geometry STATIC
  src/primitives.cpp
  src/mesh.cpp
  src/stl.cpp
  src/surface.cpp
  src/regions.cpp
  src/spray_cone.cpp
  src/vessel.cpp
  src/tessellate.cpp)
target_include_directories(wurster_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(wurster_geometry PUBLIC cxx_std_20)
target_link_libraries(wurster_geometry PUBLIC Eigen3::Eigen PRIVATE wurster_warnings)

# The vessel from a run config (geometry.* keys): kept apart so the kernel stays Eigen-only.
add_library(wurster_geometry_config STATIC config/src/vessel_config.cpp)
target_include_directories(wurster_geometry_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/config/include)
target_link_libraries(wurster_geometry_config PUBLIC wurster_geometry wurster_config
  PRIVATE wurster_warnings)

add_executable(geometry_tests tests/geometry_tests.cpp tests/vessel_config_tests.cpp
  tests/spray_cone_tests.cpp
  tests/tessellate_tests.cpp)
target_link_libraries(geometry_tests PRIVATE wurster_geometry wurster_geometry_config
  wurster_runconfig GTest::gtest_main wurster_warnings)
# The prefix lets `ctest -R geometry` select these tests.
gtest_discover_tests(geometry_tests TEST_PREFIX "geometry.")

# nearest()/contacts() throughput on a generated 10k-triangle mesh: `geometry-bench`.
add_executable(geometry-bench tools/mesh_bench.cpp)
target_link_libraries(geometry-bench PRIVATE wurster_geometry wurster_warnings)
