# libFuzzer targets for the readers of untrusted input (issue 17): the run config, the frame
# decoder and message validator, PEPT text, STL meshes and bed files. Built only with
# -DWURSTER_FUZZ=ON and clang (CMake preset "fuzz", build-fuzz/); the top-level CMakeLists
# then compiles every library with -fsanitize=fuzzer-no-link,address,undefined. Run them
# with scripts/fuzz.sh (README.md beside this file).

# The libFuzzer driver (main) links into the targets only; the libraries carry just the
# coverage instrumentation.
function(wurster_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARGN} wurster_warnings)
  set_property(GLOBAL APPEND PROPERTY WURSTER_FUZZ_TARGETS ${name})
endfunction()

wurster_fuzz_target(fuzz_config wurster_runconfig wurster_config)
wurster_fuzz_target(fuzz_frames wurster_transport wurster_messages cppzmq)
# The tests and this target reach the private frame encoding (libs/transport/src/frames.hpp).
target_include_directories(fuzz_frames PRIVATE ${PROJECT_SOURCE_DIR}/libs/transport/src)
wurster_fuzz_target(fuzz_pept wurster_analysis)
wurster_fuzz_target(fuzz_stl wurster_geometry)
wurster_fuzz_target(fuzz_bed wurster_dem_node HDF5::HDF5)

# Writes the generated seeds (encoded frames, HDF5 bed files) of fuzz/corpus/ and
# fuzz/config.dict: run after a format or schema change,
# `build-fuzz/bin/fuzz_make_seeds fuzz/corpus`.
add_executable(fuzz_make_seeds make_seeds.cpp)
target_include_directories(fuzz_make_seeds PRIVATE ${PROJECT_SOURCE_DIR}/libs/transport/src)
target_link_libraries(fuzz_make_seeds PRIVATE wurster_transport wurster_messages wurster_dem_node
  wurster_runconfig HDF5::HDF5 cppzmq wurster_warnings)

get_property(_targets GLOBAL PROPERTY WURSTER_FUZZ_TARGETS)
add_custom_target(fuzz_all DEPENDS ${_targets})
