# Ranks of a decomposed node (issue 20; docs/parallel-dem.md, docs/parallel-cfd.md): the
# Communicator interface both nodes speak (header-only: communicator.hpp, the one-rank
# SerialCommunicator, the test ranks of thread_communicator.hpp), and its MPI side, a
# library of its own linked to the executables, so that no kernel includes mpi.h.
add_library(wurster_parallel INTERFACE)
target_include_directories(wurster_parallel INTERFACE include)

find_package(MPI REQUIRED COMPONENTS C)
add_library(wurster_parallel_mpi STATIC src/mpi_communicator.cpp)
target_link_libraries(wurster_parallel_mpi PUBLIC wurster_parallel PRIVATE MPI::MPI_C
  wurster_warnings)
# The C API only: without these mpi.h pulls in the deprecated C++ bindings (libmpi_cxx).
target_compile_definitions(wurster_parallel_mpi PRIVATE OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
