#!/usr/bin/env bash
# Installs the Debian 12 packages Wurster needs to build and test. Idempotent; run as root
# (or with sudo). Network steps are retried because mirrors are sometimes slow.
#
#   scripts/install-deps.sh          what the build (GCC) and the test suite need
#   scripts/install-deps.sh --fuzz   also clang and libFuzzer, for scripts/fuzz.sh
set -euo pipefail
PKGS=(
  build-essential cmake ninja-build pkg-config
  libzmq3-dev cppzmq-dev            # transport
  libprotobuf-dev protobuf-compiler # messages
  libeigen3-dev                     # physics kernels
  libhdf5-dev                       # run output
  libyaml-cpp-dev                   # config files (line numbers in errors)
  libcli11-dev                      # command line of every executable (libs/cli; header only)
  libboost-dev                      # Boost.Math headers: t and normal quantiles of the analysis estimators
  libgtest-dev                      # tests
  libopenmpi-dev openmpi-bin        # dem-node over MPI ranks (mpi.h for dem-node/src/parallel; mpirun for integration.dem_ranks)
  libliggghts-dev                   # dem.backend: liggghts (LIGGGHTS 3.8 as a library, docs/dem-backends.md) and its integration.*.liggghts tests
  libhypre-dev                      # cfd-node's pressure solve over MPI ranks (hypre Struct PCG + PFMG; Debian's is built on Open MPI)
  clang-format-14                   # test style.clang_format (scripts/check-format.sh)
  clang-tidy-14                     # scripts/check-tidy.sh (.clang-tidy), a step of .ci/run
  universal-ctags                   # test style.sizes: function extents (scripts/check-sizes.py)
  python3 python3-h5py python3-numpy python3-yaml # test helpers that read output like a user would
  python3-matplotlib python3-pandas               # the Python package's plots and tables (python/)
  python3-pip python3-venv python3-setuptools      # installing python/ (pip --no-build-isolation, offline)
  python3-zmq                       # the rogue-client test speaks ZeroMQ to a live run
  # integration.readers opens the run's .xmf files in the readers users have: ParaView's
  # pvpython (offscreen, no display) and meshio's XDMF reader
  paraview python3-paraview python3-meshio
)
if [ "${1:-}" = "--fuzz" ]; then
  PKGS+=(
    clang-14           # the fuzzing build (CMake preset "fuzz", fuzz/README.md)
    libclang-rt-14-dev # libFuzzer and the address/undefined sanitizer runtimes (only Recommended by clang-14)
    libomp-14-dev      # OpenMP for clang (dem-node's kernel); GCC's libgomp does not serve it
    llvm-14            # llvm-symbolizer: sanitizer reports with file:line
  )
elif [ $# -gt 0 ]; then
  echo "install-deps: unknown argument $1 (only --fuzz)" >&2
  exit 2
fi
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PKGS[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
for attempt in 1 2 3; do
  if timeout 600 $SUDO apt-get update -q && timeout 1200 $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"; then
    echo "install-deps: installed ${missing[*]}"
    exit 0
  fi
  echo "install-deps: attempt $attempt failed, retrying in 10 s" >&2
  sleep 10
done
echo "install-deps: could not install: ${missing[*]}" >&2
exit 1
