#!/usr/bin/env bash
# One command sets up a fresh Debian 12 machine (as root) and builds grainhodge:
#   sudo bash scripts/setup.sh            # Debian packages + Release build in ./build
#   sudo bash scripts/setup.sh --compare  # also YADE and LAMMPS, for the side-by-side benchmarks
# Only Debian packages are installed; nothing is downloaded from anywhere else.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev          # linear algebra, sparse matrices
  libcgal-dev            # Delaunay triangulations (2D/3D, regular)
  libsuitesparse-dev     # CHOLMOD sparse Cholesky
  libhypre-dev           # BoomerAMG preconditioner for large HHD solves
  libopenmpi-dev openmpi-bin  # MPI: hypre's, and the distributed DEM step with its mpiexec tests
  libtomlplusplus-dev    # scenario files
  libcli11-dev           # command line
  libfmt-dev             # formatting
  nlohmann-json3-dev     # JSON summaries
  libhdf5-dev            # HDF5 for ParaView (XDMF) output
  libjemalloc-dev        # allocator with transparent huge pages (apps/grainhodge/allocator.cpp)
  libgtest-dev libgmock-dev  # tests
  libbenchmark-dev       # micro-benchmarks
  python3 python3-numpy python3-matplotlib  # figures (grainhodge report)
  python3-dev pybind11-dev python3-pytest    # the Python module grainhodge and its tests (docs/python.md)
  paraview python3-paraview  # pvpython: tests/cli/test_paraview.cpp opens our files with ParaView's readers
  xvfb                   # a virtual display for `grainhodge report --paraview` on a machine without one
)
compare=0
for a in "$@"; do
  case "$a" in
    --compare) compare=1 ;;
    *) echo "setup.sh: unknown option $a" >&2; exit 2 ;;
  esac
done
if [ "$compare" = 1 ]; then packages+=(yade lammps); fi

export DEBIAN_FRONTEND=noninteractive
if [ "$(id -u)" = 0 ]; then
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${packages[@]}"
else
  echo "setup.sh: not root; assuming these Debian packages are installed: ${packages[*]}" >&2
fi

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
echo "setup.sh: built build/apps/grainhodge/grainhodge"
# `import grainhodge` for Debian's python3 without further steps: a .pth file in its site folder
# names build/python (a rebuild updates the module in place).
python_path="$(pwd)/build/python"
if [ "$(id -u)" = 0 ]; then
  site="$(/usr/bin/python3 -c 'import site; print(site.getsitepackages()[0])')"
  mkdir -p "$site"
  echo "$python_path" > "$site/grainhodge.pth"
  echo "setup.sh: /usr/bin/python3 finds the module grainhodge ($site/grainhodge.pth -> $python_path)"
else
  echo "setup.sh: not root; for the Python module: export PYTHONPATH=$python_path" >&2
fi
