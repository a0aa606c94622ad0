# coupler: the run loop and the executable, on the exchange kernels of libs/exchange.
# The run loop and its parts, each in its own file (coupler.cpp drives them): the run
# session, the exchange step, the drying link, the run output and balances, the
# checkpoint, the timings, and the coupling schemes (registered by name).
add_library(wurster_coupler STATIC src/coupler.cpp src/session.cpp src/exchange_step.cpp
  src/drying_link.cpp src/run_output.cpp src/run_balances.cpp src/coupler_checkpoint.cpp
  src/timings.cpp src/dem_link.cpp src/cfd_link.cpp src/coupling_scheme.cpp src/sequential_scheme.cpp src/parallel_scheme.cpp)
target_include_directories(wurster_coupler PUBLIC include)
target_link_libraries(wurster_coupler
  PUBLIC wurster_exchange wurster_transport wurster_config wurster_messages wurster_io
  PRIVATE wurster_checkpoint wurster_runconfig wurster_warnings)

add_executable(coupler src/main.cpp)
target_link_libraries(coupler PRIVATE wurster_coupler wurster_runconfig wurster_io wurster_cli
  wurster_warnings)

# The run loop through the in-process channel with fake nodes (node::serve in threads).
add_executable(coupler_run_loop_tests tests/run_loop_tests.cpp)
target_link_libraries(coupler_run_loop_tests PRIVATE wurster_coupler wurster_node wurster_runconfig
  wurster_checkpoint GTest::gtest_main wurster_warnings)
gtest_discover_tests(coupler_run_loop_tests TEST_PREFIX "coupler.")

# The coupler links no solver library (cfd-node, dem-node, drying-node): the solvers tell
# it what it needs in their messages (issue 19). Reads the link line of the build.
find_program(WURSTER_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_test(NAME coupler.links_no_solver_library
         COMMAND ${WURSTER_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_links.py
                 ${CMAKE_BINARY_DIR} coupler)

# The coupler reads no key of a solver's inside (cfd.*, dem.*, drying.* but drying.enabled and
# dem.substeps) and names no gas backend or drying model: the solvers tell it in their Ready
# (issue 19). A script over the sources; the self-test shows it catches each kind of read.
add_test(NAME coupler.reads_no_solver_keys
         COMMAND ${WURSTER_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/check-solver-keys.py)
add_test(NAME coupler.reads_no_solver_keys_selftest
         COMMAND ${WURSTER_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/check-solver-keys.py --self-test)
set_tests_properties(coupler.reads_no_solver_keys coupler.reads_no_solver_keys_selftest
                     PROPERTIES TIMEOUT 60 LABELS style)

# The timings plumbing: the nodes' phase seconds into the coupler's totals, checkpoints and
# timings.csv (coupler/src/timings.cpp, libs/node add_phase_seconds).
add_executable(coupler_timings_tests tests/timings_tests.cpp)
target_link_libraries(coupler_timings_tests PRIVATE wurster_coupler wurster_node GTest::gtest_main wurster_warnings)
gtest_discover_tests(coupler_timings_tests TEST_PREFIX "coupler_timings.")

