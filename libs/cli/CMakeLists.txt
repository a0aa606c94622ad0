# The command line every Wurster executable shares (CLI11, Debian libcli11-dev, header
# only): --help, --version (one version string), --set KEY=VALUE, and one way to report
# a bad command line (CLI11's message, a pointer to --help, exit status 2).
find_package(CLI11 2.1 REQUIRED CONFIG)

# The version string: the project version plus the git revision when the source is a git
# checkout. Regenerated at every build (the file is rewritten only when the text changes,
# so nothing relinks unless a commit did happen).
set(_cli_version_cpp ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
add_custom_target(wurster_cli_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${_cli_version_cpp}
          -DPROJECT_VERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${_cli_version_cpp}
  COMMENT "wurster version string"
  VERBATIM)

add_library(wurster_cli STATIC src/cli.cpp ${_cli_version_cpp})
add_dependencies(wurster_cli wurster_cli_version)
target_include_directories(wurster_cli PUBLIC include)
target_link_libraries(wurster_cli PUBLIC CLI11::CLI11 PRIVATE wurster_warnings)

add_executable(cli_tests tests/cli_tests.cpp)
target_link_libraries(cli_tests PRIVATE wurster_cli GTest::gtest_main wurster_warnings)
gtest_discover_tests(cli_tests TEST_PREFIX "cli." DISCOVERY_TIMEOUT 30)
target_compile_definitions(cli_tests PRIVATE WURSTER_TEST_PROJECT_VERSION="${PROJECT_VERSION}")
