# SPDX-License-Identifier: BSD-3-Clause
#
# Sourced by the build scripts (build.sh, run_sanitizers.sh, fuzz_decoder.sh, colcon_check.sh): the
# CMake configure arguments that make every build of the test command faster, in PPSS_BUILD_OPTIONS.
#
# - A unity build (CMAKE_UNITY_BUILD): CMake compiles the sources of a target in batches of 8, so
#   PCL's and Eigen's headers are parsed once a batch, not once a file. PPSS_UNITY=0 turns it off
#   (an edit then recompiles one file, not its batch).
# - ccache, when it is installed (scripts/install_deps.sh installs it), with the base directory
#   BASE (the repository; the colcon check's workspace): paths under it are hashed relative to the
#   build directory, so two build trees of one clone share the objects that have the same flags (the
#   sanitizer build's tests take the normal build's), and a second run of the test command in the
#   same clone compiles nothing again. (CMake's unity sources include the files by absolute path,
#   so a clone elsewhere shares only what was built with PPSS_UNITY=0.) PPSS_CCACHE=0 turns it off.
#
#   source scripts/build_options.sh BASE   (always give BASE: a sourced file sees the caller's arguments)
ppss_options_base="${1:?build_options.sh: give the base directory}"
PPSS_BUILD_OPTIONS=()
if [[ "${PPSS_UNITY:-1}" == "1" ]]; then
  PPSS_BUILD_OPTIONS+=(-DCMAKE_UNITY_BUILD=ON)
else
  PPSS_BUILD_OPTIONS+=(-DCMAKE_UNITY_BUILD=OFF)
fi
if [[ "${PPSS_CCACHE:-1}" == "1" ]] && command -v ccache >/dev/null 2>&1; then
  PPSS_BUILD_OPTIONS+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="$ppss_options_base"
  # The debug builds (the sanitizers', the fuzzer's) would otherwise hash their directory.
  export CCACHE_NOHASHDIR=1
else
  PPSS_BUILD_OPTIONS+=(-UCMAKE_CXX_COMPILER_LAUNCHER -UCMAKE_C_COMPILER_LAUNCHER)
fi
unset ppss_options_base
