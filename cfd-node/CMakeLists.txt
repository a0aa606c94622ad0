# cfd-node: the finite-volume gas kernel (Eigen + std only), gas backends chosen by name
# (protobuf side), and the executable.
find_package(OpenMP REQUIRED COMPONENTS CXX)

# The registration of the backends (backend_table.hpp) is libs/cfd_backends'.
add_library(wurster_cfd_kernel STATIC src/fv_solver.cpp src/fv_topology.cpp src/fv_jet.cpp
  src/fv_momentum.cpp src/fv_projection.cpp src/fv_scalars.cpp src/fv_exchange.cpp
  src/fv_multigrid.cpp src/fv_team.cpp src/fv_slabs.cpp src/blocking.cpp
  src/porous_screen.cpp src/distributor_plenum.cpp src/distributor_split.cpp)
target_include_directories(wurster_cfd_kernel PUBLIC include)
target_link_libraries(wurster_cfd_kernel PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE wurster_warnings)

# The pressure solve through hypre over MPI ranks (docs/parallel-cfd.md): hypre_pressure.cpp
# is the one file that includes mpi.h and hypre's headers (Debian's libhypre-dev, built on
# Open MPI; it ships no CMake package, so found by header and library).
find_package(MPI REQUIRED COMPONENTS C)
find_path(HYPRE_INCLUDE_DIR HYPRE_struct_ls.h PATH_SUFFIXES hypre REQUIRED)
find_library(HYPRE_LIBRARY HYPRE REQUIRED)
add_library(wurster_cfd_hypre STATIC src/hypre_pressure.cpp)
target_include_directories(wurster_cfd_hypre PUBLIC include PRIVATE ${HYPRE_INCLUDE_DIR})
target_link_libraries(wurster_cfd_hypre PUBLIC wurster_parallel_mpi
  PRIVATE ${HYPRE_LIBRARY} MPI::MPI_C wurster_warnings)
# The C API only: without these mpi.h pulls in the deprecated C++ bindings (libmpi_cxx).
target_compile_definitions(wurster_cfd_hypre PRIVATE OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)

# The slab halo of the kernel over libs/parallel's Communicator (docs/parallel-cfd.md,
# stage 2): the kernel sees only its SlabComm interface (slab_comm.hpp).
add_library(wurster_cfd_slabs STATIC src/slab_halo.cpp)
target_include_directories(wurster_cfd_slabs PUBLIC include)
target_link_libraries(wurster_cfd_slabs PUBLIC wurster_parallel PRIVATE wurster_warnings)

add_library(wurster_cfd STATIC src/backend.cpp src/fv_backend.cpp src/fv_distributor.cpp src/geometry_blocking.cpp
  src/fv_checkpoint.cpp)
target_include_directories(wurster_cfd PUBLIC include)
target_link_libraries(wurster_cfd PUBLIC wurster_cfd_kernel wurster_cfd_backends wurster_config
  wurster_proto wurster_geometry_config PRIVATE wurster_cfd_hypre wurster_checkpoint wurster_warnings)

# Protocol side (CfdNode) and the standalone driver, which writes the gas fields itself
# (HDF5 output, wurster_io, linked here only).
add_library(wurster_cfd_node STATIC src/cfd_node.cpp)
target_link_libraries(wurster_cfd_node PUBLIC wurster_cfd wurster_node
  PRIVATE wurster_messages wurster_warnings)
add_library(wurster_cfd_standalone STATIC src/standalone.cpp)
target_link_libraries(wurster_cfd_standalone PUBLIC wurster_cfd_node
  PRIVATE wurster_runconfig wurster_io wurster_cfd_hypre wurster_cfd_slabs wurster_warnings)

# main.cpp parses (libs/cli), builds, runs, catches.
add_executable(cfd-node src/main.cpp)
target_link_libraries(cfd-node PRIVATE wurster_cfd_node wurster_cfd_standalone wurster_cli
  wurster_cfd_hypre wurster_cfd_slabs wurster_warnings)

# CfdNode and the standalone driver; the backend registry (a regression entry per backend).
add_executable(cfd_node_tests tests/cfd_node_tests.cpp tests/backend_registry_tests.cpp
  tests/cfd_ranks_tests.cpp)
target_link_libraries(cfd_node_tests PRIVATE wurster_cfd_node wurster_cfd_standalone
  wurster_runconfig wurster_io wurster_messages GTest::gtest_main wurster_warnings)
gtest_discover_tests(cfd_node_tests TEST_PREFIX "cfd." DISCOVERY_TIMEOUT 30
  PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive")

add_executable(cfd_tests tests/fv_tests.cpp tests/scalar_tests.cpp tests/fv_mms_tests.cpp
  tests/fv_multigrid_tests.cpp
  tests/distributor_tests.cpp
  tests/fv_jet_tests.cpp)
target_link_libraries(cfd_tests PRIVATE wurster_cfd_kernel GTest::gtest_main wurster_warnings)
# Passive OpenMP waits: with spinning threads a 2-thread test next to another test on a
# 2-core machine ran 8x slower (33 s instead of 4 s at load 15).
gtest_discover_tests(cfd_tests TEST_PREFIX "cfd." DISCOVERY_TIMEOUT 30
  PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive")

# The kernel with hypre's pressure solve under mpirun -np 1, 2, 4 against its own CG
# (tests/integration/test_cfd_ranks.py runs it; not a GoogleTest: MPI ranks).
add_executable(fv_ranks_check tests/fv_ranks_check.cpp)
target_link_libraries(fv_ranks_check PRIVATE wurster_cfd_kernel wurster_cfd_hypre wurster_warnings)

# The slab decomposition and halo with ranks as threads (no MPI).
add_executable(cfd_slab_tests tests/slab_tests.cpp)
target_link_libraries(cfd_slab_tests PRIVATE wurster_cfd_slabs GTest::gtest_main wurster_warnings)
gtest_discover_tests(cfd_slab_tests TEST_PREFIX "cfd." DISCOVERY_TIMEOUT 30)

# GeometryBlocking (backend layer: libs/geometry behind the kernel's BlockingGeometry).
add_executable(cfd_geometry_tests tests/geometry_blocking_tests.cpp)
target_link_libraries(cfd_geometry_tests PRIVATE wurster_cfd wurster_runconfig GTest::gtest_main
  wurster_warnings)
gtest_discover_tests(cfd_geometry_tests TEST_PREFIX "cfd." DISCOVERY_TIMEOUT 30
  PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive")

# Cost per cell-step on a lid-driven cavity (the case of bench/run-openfoam-comparison.sh).
add_executable(fv_cavity_bench bench/fv_cavity_bench.cpp)
target_link_libraries(fv_cavity_bench PRIVATE wurster_cfd_kernel wurster_warnings)

# Free round jet of the sub-grid jet model at 10-40 nozzle diameters (run-jet-bench.sh).
add_executable(fv_jet_bench bench/fv_jet_bench.cpp)
target_link_libraries(fv_jet_bench PRIVATE wurster_cfd_kernel wurster_warnings)

# The fv solver in the coater (STREA-1 base case through the backend, a circulating bed made
# in the bench): cell-steps/s and the phases per coupling step (run-coater-bench.sh).
add_executable(fv_coater_bench bench/fv_coater_bench.cpp)
target_link_libraries(fv_coater_bench PRIVATE wurster_cfd wurster_runconfig wurster_drag
  wurster_geometry_config wurster_warnings)
