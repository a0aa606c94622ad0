# wurster_io: particle and gas-field output to HDF5 + XDMF. HDF5 is linked PRIVATE and
# appears in no public header, so users of this library need no HDF5 include path.
add_library(wurster_io STATIC
  src/grid_writer.cpp
  src/h5_util.cpp
  src/particle_writer.cpp
  src/recovery.cpp
  src/run_dir.cpp
  src/xdmf.cpp
)
target_include_directories(wurster_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(wurster_io PRIVATE HDF5::HDF5 wurster_warnings)
target_compile_features(wurster_io PUBLIC cxx_std_20)

# The tests read the files back with the HDF5 C API themselves.
add_executable(io_tests tests/io_tests.cpp)
target_link_libraries(io_tests PRIVATE wurster_io HDF5::HDF5 GTest::gtest_main
                                       wurster_warnings)
# Run in the build tree; the tests make their own folders under the system temp folder.
# Select them with `ctest -R '^io\.'` or `ctest -L '^io$'` (both take regexes): a bare
# `-R io` also matches other folders' tests whose names contain "io" (integration.*, ...).
gtest_discover_tests(io_tests TEST_PREFIX "io." DISCOVERY_TIMEOUT 30 PROPERTIES LABELS io)
