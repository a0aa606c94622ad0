# wurster_analysis: cycle and residence-time analysis of Wurster runs and PEPT data
# (issue 7). Standard library + Eigen (locator) + yaml-cpp (parameter files); HDF5 is
# used by src/run_reader.cpp only and linked PRIVATE, so no public header needs it.
# Boost.Math (header-only, libboost-dev) gives the Student t and normal quantiles of
# the estimators' intervals (src/estimators.cpp).
find_package(Boost 1.74 REQUIRED)
add_library(wurster_analysis STATIC
  src/analyzer.cpp
  src/cli.cpp
  src/estimators.cpp
  src/errors.cpp
  src/growth.cpp
  src/liggghts_reader.cpp
  src/locator.cpp
  src/params.cpp
  src/pept_reader.cpp
  src/regions.cpp
  src/report.cpp
  src/run_reader.cpp
  src/statistics.cpp
  src/svg.cpp)
target_include_directories(wurster_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                            PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(wurster_analysis PUBLIC cxx_std_20)
# libs/geometry: the spray cone (one definition with the drying node).
target_link_libraries(wurster_analysis PUBLIC wurster_geometry)
target_link_libraries(wurster_analysis PRIVATE HDF5::HDF5 yaml-cpp Eigen3::Eigen Boost::headers wurster_io
                                               wurster_cli wurster_warnings)

add_executable(wurster-analyze tools/wurster_analyze.cpp)
target_link_libraries(wurster-analyze PRIVATE wurster_analysis wurster_warnings)

# Synthetic inputs (run directory via wurster_io, PEPT text, list-mode LORs) for the
# end-to-end tests, and the performance measurement (100,000 particles x 10 s x 100 Hz).
add_executable(analysis_make_inputs tests/make_inputs.cpp)
target_link_libraries(analysis_make_inputs PRIVATE wurster_analysis wurster_io wurster_warnings)
add_executable(analysis_bench tests/bench.cpp)
target_link_libraries(analysis_bench PRIVATE wurster_analysis wurster_warnings)

add_executable(analysis_tests tests/analysis_tests.cpp tests/estimators_tests.cpp)
target_link_libraries(analysis_tests PRIVATE wurster_analysis wurster_io GTest::gtest_main wurster_warnings)
gtest_discover_tests(analysis_tests TEST_PREFIX "analysis." DISCOVERY_TIMEOUT 30 PROPERTIES LABELS analysis)

# End to end: generate inputs, run the executable on each, check the report.
set(_in ${CMAKE_CURRENT_BINARY_DIR}/e2e)
add_test(NAME analysis.e2e.make_inputs COMMAND analysis_make_inputs ${_in})
set_tests_properties(analysis.e2e.make_inputs PROPERTIES FIXTURES_SETUP analysis_inputs LABELS analysis)
add_test(NAME analysis.e2e.run
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:wurster-analyze> -DOUT=${_in}/report_run
          "-DARGS=analyze;${_in}/run;--set;statistics.bootstrap_samples=200"
          -DEXPECT_FILES=index.html;summary.json;summary.csv;ctd_km.csv;ctd_km.svg;cycles.csv;ctd.svg;rtd.svg;entrance_distance.svg;velocity_field.svg;growth.csv
          -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_and_check.cmake)
add_test(NAME analysis.e2e.pept
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:wurster-analyze> -DOUT=${_in}/report_pept
          "-DARGS=analyze;${_in}/tracer.csv;--config;${_in}/pept.yaml"
          -DEXPECT_FILES=index.html;summary.json;ctd.svg;velocity_field.svg
          -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_and_check.cmake)
add_test(NAME analysis.e2e.compare
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:wurster-analyze> -DOUT=${_in}/report_compare
          "-DARGS=compare;sim=${_in}/run;pept=${_in}/tracer.csv;--config;${_in}/pept.yaml"
          -DEXPECT_FILES=index.html;compare.csv;compare_ctd.svg;compare_means.svg;sim/index.html;pept/index.html
          -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_and_check.cmake)
add_test(NAME analysis.e2e.locate
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:wurster-analyze> -DOUT=${_in}/located.csv
          "-DARGS=locate;${_in}/lors.csv;--set;locator.events_per_slice=200"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_and_check.cmake)
add_test(NAME analysis.e2e.malformed_pept
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:wurster-analyze> -DOUT=${_in}/report_bad
          "-DARGS=analyze;${_in}/malformed.csv" -DEXPECT_RC=2
          "-DEXPECT_STDERR=malformed.csv:5: column 3 \\(y\\): '1.2.3' is not a number"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_and_check.cmake)
set_tests_properties(analysis.e2e.run analysis.e2e.pept analysis.e2e.compare analysis.e2e.locate
                     analysis.e2e.malformed_pept
                     PROPERTIES FIXTURES_REQUIRED analysis_inputs LABELS analysis)

# The drying node's and the analysis's spray zone from one config (docs/models/spray-cone.md).
add_executable(spray_agreement_tests tests/spray_agreement_tests.cpp)
target_link_libraries(spray_agreement_tests PRIVATE wurster_analysis wurster_drying
  wurster_geometry_config wurster_runconfig GTest::gtest_main wurster_warnings)
gtest_discover_tests(spray_agreement_tests TEST_PREFIX "analysis." PROPERTIES LABELS analysis)
