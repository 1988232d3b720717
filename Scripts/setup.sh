#!/usr/bin/env bash
# Installs every Debian 12 package the plugin needs (only those missing), then configures and
# builds FoldRemoval in Release. Idempotent: a second run installs nothing and rebuilds only
# what changed. Run as root on a fresh machine (or with sudo).
#   BUILD_DIR   build folder (default: <repo>/build)
#   JOBS        parallel build jobs (default: number of cores)
#   CMAKE_ARGS  extra configure arguments, e.g. "-DFOLDREMOVAL_SANITIZE=address;undefined"
#               (Scripts/run-sanitizers.sh)
#   AMG_LIBRARIES=1  also install hypre and PETSc (libhypre-dev, libpetsc-real-dev: 61 more
#               packages, 54 MB to download, 260 MB on disk), for BenchmarkStretchAmg --compare-amg
#               only; the plugin and its tests do not use them (Documentation/Performance.md)
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$repo/build}"
jobs="${JOBS:-$(nproc)}"

# The packages ParaView 5.11's CMake config needs (see README "Requirements"), the solver's
# libraries, OpenBLAS (CHOLMOD runs about 2x slower on the reference BLAS), GoogleTest, Xvfb,
# and PyQt5 (the GUI test drives ParaView's Qt menus with it).
packages=(
  build-essential cmake pkg-config git
  paraview paraview-dev python3-paraview python3-numpy python3-mpi4py python3-dev
  libeigen3-dev libsuitesparse-dev libopenblas0-pthread libgtest-dev
  qtbase5-dev qttools5-dev libqt5svg5-dev libqt5opengl5-dev libqt5x11extras5-dev
  libqt5xmlpatterns5-dev qtxmlpatterns5-dev-tools
  libutfcpp-dev libopenmpi-dev libhdf5-dev libnetcdf-dev
  libavformat-dev libavcodec-dev libswscale-dev libavutil-dev
  libexpat1-dev libfreetype-dev libgl2ps-dev libglew-dev libjpeg-dev liblz4-dev liblzma-dev
  libxml2-dev libpng-dev libtiff-dev libtheora-dev libx11-dev libxt-dev zlib1g-dev
  libdouble-conversion-dev libboost-dev libgdal-dev
  libgl1-mesa-dri xvfb xauth python3-pyqt5
)
if [ "${AMG_LIBRARIES:-0}" = 1 ]; then
  packages+=(libhypre-dev libpetsc-real-dev)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: missing packages: ${missing[*]}" >&2
    echo "setup: run this script as root (or with sudo) to install them." >&2
    exit 1
  fi
  echo "setup: installing ${#missing[@]} missing packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#packages[@]} required packages are installed"
fi

# CHOLMOD calls whatever libblas.so.3 the alternatives point at: make sure it is OpenBLAS.
blas_alt=libblas.so.3-x86_64-linux-gnu
openblas=/usr/lib/x86_64-linux-gnu/openblas-pthread/libblas.so.3
if [ "$(id -u)" -eq 0 ] && [ -e "$openblas" ] &&
   [ "$(readlink -f /etc/alternatives/$blas_alt 2>/dev/null)" != "$(readlink -f $openblas)" ]; then
  update-alternatives --set "$blas_alt" "$openblas"
fi

# shellcheck disable=SC2086 # CMAKE_ARGS is a list of arguments
cmake -S "$repo" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-}
cmake --build "$build_dir" -j "$jobs"
echo "setup: built in $build_dir"
