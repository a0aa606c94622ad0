cmake_minimum_required(VERSION 3.25)
project(wurster VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()
# All executables land in one folder so the launcher finds its siblings.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(WURSTER_WERROR "Treat warnings as errors" OFF)
add_library(wurster_warnings INTERFACE)
target_compile_options(wurster_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wold-style-cast -Wconversion -Wno-sign-conversion)
if(WURSTER_WERROR)
  target_compile_options(wurster_warnings INTERFACE -Werror)
endif()

# Fuzzing build (preset "fuzz", fuzz/README.md): clang's libFuzzer with address and
# undefined-behaviour sanitizers on every library; the GCC build is untouched.
option(WURSTER_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
if(WURSTER_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "WURSTER_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
  endif()
  # Any sanitizer report aborts the run (no recovery), so the fuzzer records it as a crash.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)
find_package(cppzmq REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(yaml-cpp REQUIRED)
find_package(GTest REQUIRED)

enable_testing()
include(GoogleTest)

# Layering (each arrow is a link dependency; nothing points back):
#   proto -> messages -> transport -> nodes/coupler/launcher
#   config, io (HDF5), drag (Eigen + std only) are leaves.
add_subdirectory(proto)
add_subdirectory(libs/config)
add_subdirectory(libs/messages)
add_subdirectory(libs/transport)
add_subdirectory(libs/io)
add_subdirectory(libs/drag)
add_subdirectory(libs/geometry)
add_subdirectory(libs/runconfig)
add_subdirectory(libs/node)
add_subdirectory(dem-node)
add_subdirectory(cfd-node)
add_subdirectory(drying-node)
add_subdirectory(coupler)
add_subdirectory(launcher)
add_subdirectory(analysis)
add_subdirectory(bench)
add_subdirectory(tests)
if(WURSTER_FUZZ)
  add_subdirectory(fuzz)
endif()
