# wurster_config: typed config schema and validated YAML loading.
add_library(wurster_config STATIC
  src/config.cpp
  src/key_tree.cpp
  src/reference.cpp
  src/schema.cpp
  src/value_text.cpp)
target_include_directories(wurster_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# yaml-cpp stays an implementation detail: no public header includes it.
target_link_libraries(wurster_config PRIVATE yaml-cpp wurster_warnings)

add_executable(config_tests tests/config_tests.cpp)
target_link_libraries(config_tests PRIVATE wurster_config wurster_warnings GTest::gtest_main)
# The prefix lets `ctest -R config` select this library's tests.
gtest_discover_tests(config_tests TEST_PREFIX "config.")
