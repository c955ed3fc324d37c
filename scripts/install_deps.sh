#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
#
# Install the Debian 12 packages needed to build, test and run pcl_ppss.
# This list is the one place that names them.
#
#   bash scripts/install_deps.sh          install what is missing (fast no-op when nothing is)
#   bash scripts/install_deps.sh --list   print the package list and exit
#
# Non-interactive. Runs apt-get directly as root, through sudo otherwise (when sudo exists).
set -euo pipefail

PACKAGES=(
  # toolchain (OpenMP with g++ is libgomp, which comes with gcc: no libomp-dev needed)
  cmake
  g++
  make
  # Debian's PCL 1.13 (its -dev package brings VTK, Qt, Qhull, OpenNI, Boost headers for PCL's config)
  libpcl-dev
  libeigen3-dev
  libboost-dev
  libflann-dev
  # PCL's command-line tools (pcl_mls_smoothing, for comparisons)
  pcl-tools
  # libFuzzer for the decoder's fuzz target (fuzz/, scripts/fuzz_decoder.sh): clang, and the
  # compiler-rt runtimes (libFuzzer, AddressSanitizer, UBSan); no OpenMP runtime (the fuzz build
  # compiles the library without OpenMP)
  clang
  libclang-rt-dev
  # the codec benchmark (bench/run_codec_bench.sh): Draco's encoder and decoder, and Debian's python3
  # with numpy and matplotlib for its report and rate-distortion plot
  draco
  python3-numpy
  python3-matplotlib
  # the layout check of the C++ sources (scripts/check_format.sh: the test style.clang_format)
  clang-format
  # the Python package (python/): pybind11, the interpreter's headers, pytest and Hypothesis for its
  # tests (Hypothesis: the property tests), and Dask (its distributed scheduler runs pcl_ppss.tiles)
  pybind11-dev
  python3-dev
  python3-pytest
  python3-hypothesis
  python3-dask
  python3-distributed
  # the test command's builds share objects through ccache (scripts/build_options.sh)
  ccache
  # tests and benchmarks (GNU time: the benches' peak-memory figures)
  time
  libgtest-dev
  libgmock-dev
  libbenchmark-dev
  # ROS-style workspace builds (the bare colcon package discovers no packages; colcon-bash writes
  # install/setup.bash)
  colcon
  python3-colcon-ros
  python3-colcon-cmake
  python3-colcon-recursive-crawl
  python3-colcon-library-path
  python3-colcon-test-result
  python3-colcon-bash
  # ppss_view -screenshot on a machine without a display: a virtual X server (xvfb-run needs xauth)
  # and Mesa's software OpenGL for VTK; the tool tests decode the PNGs with Debian's python3 and
  # check their size with file
  xvfb
  xauth
  libgl1-mesa-dri
  python3
  file
)

if [[ "${1:-}" == "--list" ]]; then
  printf '%s\n' "${PACKAGES[@]}"
  exit 0
fi

is_installed() {
  [[ "$(dpkg-query -W -f='${db:Status-Status}' "$1" 2>/dev/null || true)" == "installed" ]]
}

missing=()
for pkg in "${PACKAGES[@]}"; do
  is_installed "$pkg" || missing+=("$pkg")
done

echo "[install_deps] packages: ${PACKAGES[*]}"
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "[install_deps] all ${#PACKAGES[@]} packages are installed; nothing to do"
  exit 0
fi

SUDO=()
if [[ "$(id -u)" -ne 0 ]]; then
  if command -v sudo >/dev/null 2>&1; then
    SUDO=(sudo)
  else
    echo "[install_deps] not root and no sudo: install these as root: ${missing[*]}" >&2
    exit 1
  fi
fi

echo "[install_deps] installing ${#missing[@]} missing: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -q
"${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"

still_missing=()
for pkg in "${missing[@]}"; do
  is_installed "$pkg" || still_missing+=("$pkg")
done
if [[ ${#still_missing[@]} -ne 0 ]]; then
  echo "[install_deps] still missing after apt-get: ${still_missing[*]}" >&2
  exit 1
fi
echo "[install_deps] done"
