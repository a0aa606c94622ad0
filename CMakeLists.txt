cmake_minimum_required(VERSION 3.25)
project(wurster VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Installed executables keep the run path to the libraries outside the system folders
# (Debian's serial HDF5 lives in lib/x86_64-linux-gnu/hdf5/serial).
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH TRUE)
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
add_subdirectory(libs/cli)
add_subdirectory(libs/config)
add_subdirectory(libs/messages)
add_subdirectory(libs/transport)
add_subdirectory(libs/io)
add_subdirectory(libs/drag)
add_subdirectory(libs/exchange)
add_subdirectory(libs/geometry)
add_subdirectory(libs/contact_models)
add_subdirectory(libs/cfd_backends)
add_subdirectory(libs/drying_models)
add_subdirectory(libs/runconfig)
add_subdirectory(libs/node)
add_subdirectory(libs/parallel)
add_subdirectory(dem-node)
add_subdirectory(cfd-node)
add_subdirectory(drying-node)
add_subdirectory(coupler)
add_subdirectory(launcher)
add_subdirectory(analysis)
add_subdirectory(bench)
add_subdirectory(tests)

# Installation (cmake --install build [--prefix DIR]): the executables side by side in
# bin/ (the launcher starts its siblings from its own folder), the presets and examples
# in share/wurster/, the Python package into the prefix's site-packages through pip
# (offline, no build isolation: the Debian python3-setuptools builds it).
include(GNUInstallDirs)
install(TARGETS wurster coupler dem-node cfd-node drying-node wurster-analyze wurster-drag
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/wurster/configs)
install(DIRECTORY dem-node/examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/wurster/examples/dem-node)
install(DIRECTORY cfd-node/examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/wurster/examples/cfd-node)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
# The Python package as files (no pip: Debian's pip refuses the system prefix under
# PEP 668): into lib/python3.X/dist-packages (Debian; site-packages elsewhere), which is on
# sys.path for the prefix /usr/local; for another prefix put that folder on PYTHONPATH.
find_program(WURSTER_INSTALL_PYTHON_EXE NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(WURSTER_INSTALL_PYTHON_EXE)
  execute_process(COMMAND ${WURSTER_INSTALL_PYTHON_EXE} -c
    "import os, sys; d = 'dist' if os.path.isdir('/usr/lib/python3/dist-packages') else 'site'; print(f'lib/python{sys.version_info[0]}.{sys.version_info[1]}/{d}-packages')"
    OUTPUT_VARIABLE _wurster_py_rel OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(WURSTER_PYTHON_INSTALL_DIR "${_wurster_py_rel}" CACHE STRING
      "where cmake --install puts the Python package, relative to the prefix")
  install(DIRECTORY python/wurster DESTINATION ${WURSTER_PYTHON_INSTALL_DIR}
          PATTERN "__pycache__" EXCLUDE)
  install(PROGRAMS python/bin/wurster-plots DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
if(WURSTER_FUZZ)
  add_subdirectory(fuzz)
endif()

# The link graph of the build, for the layering test libs.link_no_node_target
# (scripts/check-layering.py): one line per target, its folder and what it links (its
# LINK_LIBRARIES and INTERFACE_LINK_LIBRARIES, as CMake holds them), written at configure
# time into the build tree.
function(wurster_write_link_graph dir file)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t IN LISTS targets)
    get_target_property(src ${t} SOURCE_DIR)
    file(RELATIVE_PATH rel ${CMAKE_SOURCE_DIR} ${src})
    set(links "")
    foreach(prop LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
      get_target_property(v ${t} ${prop})
      if(v)
        list(APPEND links ${v})
      endif()
    endforeach()
    list(JOIN links " " links)
    file(APPEND ${file} "${t}\t${rel}\t${links}\n")
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(d IN LISTS subdirs)
    wurster_write_link_graph(${d} ${file})
  endforeach()
endfunction()
file(WRITE ${CMAKE_BINARY_DIR}/link-graph.tsv "")
wurster_write_link_graph(${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/link-graph.tsv)
