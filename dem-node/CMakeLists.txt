# dem-node: DEM kernel (Eigen + OpenMP + std only), its protocol side, and the executable.
find_package(OpenMP REQUIRED COMPONENTS CXX)

# The kernel needs only the geometry contract header (geometry::Surface), not its library.
# One file per concern (src/solver_parts.hpp lists them).
add_library(wurster_dem_kernel STATIC src/dem_solver.cpp src/contact_setup.cpp src/cell_grid.cpp
  src/neighbour_list.cpp src/pair_contacts.cpp src/walls.cpp src/integrator.cpp
  src/state_io.cpp)
target_include_directories(wurster_dem_kernel PUBLIC include
  ${PROJECT_SOURCE_DIR}/libs/geometry/include)
target_compile_definitions(wurster_dem_kernel PUBLIC EIGEN_DONT_PARALLELIZE)
# The contact loop is small fixed-size Eigen arithmetic: at -O2 GCC leaves Eigen's
# assignment loops out of line (a call per 3-vector operation, ~20 % of the step in perf);
# -O3 inlines them. Later flags win, so this overrides the build type's -O2 for the kernel.
target_compile_options(wurster_dem_kernel PRIVATE $<$<CONFIG:RelWithDebInfo,Release>:-O3>)
# std::sqrt without the errno branch (the kernel never reads errno): one sqrtsd, and the
# batched square roots of the pair loop can be vectorised (sqrtpd). No change in results.
target_compile_options(wurster_dem_kernel PRIVATE -fno-math-errno)
target_link_libraries(wurster_dem_kernel PUBLIC Eigen3::Eigen wurster_contact_models
  PRIVATE OpenMP::OpenMP_CXX wurster_warnings)

# Protocol side, insertion (fill, bed files) and the vessel from the config: the geometry
# library (config part) and HDF5 (bed files, private) are linked here, not to the kernel.
# dem_backend.cpp: the engines of dem.backend; liggghts_input.cpp: our keys as LIGGGHTS
# commands and the refusals (no LIGGGHTS header: built and tested without libliggghts).
add_library(wurster_dem_node STATIC src/dem_node.cpp src/insertion.cpp src/bed_file.cpp
  src/dem_checkpoint.cpp src/dem_backend.cpp src/liggghts_input.cpp)
target_link_libraries(wurster_dem_node PUBLIC wurster_dem_kernel wurster_dem_parallel wurster_node
  wurster_geometry_config PRIVATE HDF5::HDF5 wurster_warnings)

# The LIGGGHTS backend (docs/dem-backends.md): LIGGGHTS 3.8 as a library, Debian
# libliggghts-dev (scripts/install-deps.sh). Without it dem.backend = liggghts is refused
# with a message saying so, and its integration tests are skipped.
option(WURSTER_WITH_LIGGGHTS "Build the LIGGGHTS DEM backend when libliggghts-dev is found" ON)
find_path(LIGGGHTS_INCLUDE_DIR lammps.h PATH_SUFFIXES liggghts)
find_library(LIGGGHTS_LIBRARY liggghts)
find_package(MPI REQUIRED COMPONENTS C)
if(WURSTER_WITH_LIGGGHTS AND LIGGGHTS_INCLUDE_DIR AND LIGGGHTS_LIBRARY)
  message(STATUS "LIGGGHTS backend: found ${LIGGGHTS_LIBRARY} (dem.backend: liggghts)")
  set(WURSTER_HAVE_LIGGGHTS ON CACHE INTERNAL "LIGGGHTS backend built")
  # The only code that includes LIGGGHTS headers; SYSTEM: their warnings are not ours.
  add_library(wurster_dem_liggghts STATIC src/liggghts/liggghts_backend.cpp)
  target_include_directories(wurster_dem_liggghts SYSTEM PRIVATE ${LIGGGHTS_INCLUDE_DIR})
  target_compile_definitions(wurster_dem_liggghts PRIVATE OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
  # A cycle of static libraries (the backend uses make_solver; the registry makes the
  # backend): CMake repeats them on the link line.
  target_link_libraries(wurster_dem_liggghts PUBLIC wurster_dem_node
    PRIVATE ${LIGGGHTS_LIBRARY} MPI::MPI_C wurster_warnings)
  target_compile_definitions(wurster_dem_node PRIVATE WURSTER_HAVE_LIGGGHTS)
  target_link_libraries(wurster_dem_node PUBLIC wurster_dem_liggghts)
else()
  message(STATUS "LIGGGHTS backend: libliggghts-dev not found (or WURSTER_WITH_LIGGGHTS off): "
                 "dem.backend = liggghts is refused and its tests are skipped")
  set(WURSTER_HAVE_LIGGGHTS OFF CACHE INTERNAL "LIGGGHTS backend built")
endif()

# Decomposition over ranks (docs/parallel-dem.md): the slab halo speaks only to the
# Communicator interface (libs/parallel, shared with cfd-node), so neither it nor the kernel
# includes mpi.h; the MPI side (wurster_parallel_mpi) is linked to the executable.
add_library(wurster_dem_parallel STATIC src/parallel/slab_halo.cpp)
target_link_libraries(wurster_dem_parallel PUBLIC wurster_dem_kernel wurster_parallel
  PRIVATE wurster_warnings)

# The standalone driver writes particles itself: HDF5 output (wurster_io) is linked here
# only, not to the protocol side.
add_library(wurster_dem_standalone STATIC src/standalone.cpp)
target_link_libraries(wurster_dem_standalone PUBLIC wurster_dem_node wurster_dem_parallel
  PRIVATE wurster_runconfig wurster_io wurster_warnings)

# main.cpp parses (libs/cli), builds, runs, catches.
add_executable(dem-node src/main.cpp)
target_link_libraries(dem-node PRIVATE wurster_dem_node wurster_dem_standalone wurster_parallel_mpi
  wurster_cli wurster_warnings)

add_executable(dem_tests tests/dem_tests.cpp tests/contact_model_tests.cpp tests/insertion_tests.cpp
                         tests/state_tests.cpp
                         tests/wall_motion_tests.cpp tests/standalone_tests.cpp
                         tests/skin_tests.cpp tests/neighbour_list_tests.cpp tests/parallel_tests.cpp
                         tests/backend_tests.cpp)
# HDF5: state_tests.cpp writes damaged bed files itself.
target_link_libraries(dem_tests PRIVATE wurster_dem_kernel wurster_dem_node wurster_dem_standalone
  wurster_dem_parallel wurster_runconfig
  wurster_io HDF5::HDF5 GTest::gtest_main wurster_warnings)
gtest_discover_tests(dem_tests)

# Benchmark (not a test): the cost of a neighbour-list build on a saved state
# (dem-node/bench/run-build-bench.sh).
add_executable(neighbour_build_bench bench/neighbour_build_bench.cpp)
target_link_libraries(neighbour_build_bench PRIVATE wurster_dem_node wurster_runconfig
  wurster_warnings)

# Benchmark tool (not a test): the LIGGGHTS commands of a config (liggghts_commands), for
# dem-node/bench/run-coater-liggghts.sh's LIGGGHTS input.
add_executable(liggghts_input bench/liggghts_input_main.cpp)
target_link_libraries(liggghts_input PRIVATE wurster_dem_node wurster_runconfig wurster_warnings)

# Benchmark (not a test): the cost of the DEM steps on a saved state, per phase and per
# thread of the pair pass (dem-node/bench/run-step-bench.sh).
add_executable(step_bench bench/step_bench.cpp)
target_link_libraries(step_bench PRIVATE wurster_dem_node wurster_runconfig wurster_warnings)
