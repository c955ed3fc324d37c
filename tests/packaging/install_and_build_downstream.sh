#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
#
# Driver of the CTest test packaging.install_and_downstream:
#  1. cmake --install BUILD_DIR into a temporary prefix;
#  2. check the installed files (config, targets, headers without the internal detail/ ones,
#     package.xml) and that the exported targets name no path of the source or build tree;
#  3. configure tests/downstream with CMAKE_PREFIX_PATH=<prefix> (no package registry), build it,
#     check it found pcl_ppss in the prefix, and run it;
#  4. the same for tests/downstream/io, which asks for the component io (pcl_ppss::pcl_ppss_io), and
#     its second program: one template function compiled against PCL's octree codec and PPSSCodec.
# Everything happens under one temporary directory, removed on exit. No network.
set -euo pipefail

CMAKE=cmake
BUILD_DIR=
SOURCE_DIR=
DOWNSTREAM_DIR=
CONFIG=
C_COMPILER=
CXX_COMPILER=
while [[ $# -gt 0 ]]; do
  case "$1" in
    --cmake) CMAKE="$2"; shift 2 ;;
    --build-dir) BUILD_DIR="$2"; shift 2 ;;
    --source-dir) SOURCE_DIR="$2"; shift 2 ;;
    --downstream-dir) DOWNSTREAM_DIR="$2"; shift 2 ;;
    --config) CONFIG="$2"; shift 2 ;;
    --c-compiler) C_COMPILER="$2"; shift 2 ;;
    --cxx-compiler) CXX_COMPILER="$2"; shift 2 ;;
    *) echo "unknown argument: $1" >&2; exit 2 ;;
  esac
done
[[ -n "$BUILD_DIR" && -n "$SOURCE_DIR" && -n "$DOWNSTREAM_DIR" ]] || {
  echo "usage: $0 --build-dir DIR --source-dir DIR --downstream-dir DIR [--cmake CMAKE] [--config CFG]" \
       "[--c-compiler CC] [--cxx-compiler CXX]" >&2
  exit 2
}
BUILD_DIR="$(cd "$BUILD_DIR" && pwd)"
SOURCE_DIR="$(cd "$SOURCE_DIR" && pwd)"
CONFIG="${CONFIG:-Release}"

WORK="$(mktemp -d "${TMPDIR:-/tmp}/pcl_ppss_packaging.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT
PREFIX="$WORK/prefix"
DOWNSTREAM_BUILD="$WORK/downstream-build"

fail() { echo "[packaging] FAILED: $*" >&2; exit 1; }

echo "[packaging] install $BUILD_DIR into $PREFIX"
"$CMAKE" --install "$BUILD_DIR" --prefix "$PREFIX" --config "$CONFIG" >"$WORK/install.log" \
  || { cat "$WORK/install.log"; fail "cmake --install"; }

cmake_dir="$(dirname "$(find "$PREFIX" -name pcl_ppssConfig.cmake -print -quit)")"
[[ "$cmake_dir" != "." && -f "$cmake_dir/pcl_ppssConfig.cmake" ]] || fail "no pcl_ppssConfig.cmake installed"
for f in pcl_ppssConfigVersion.cmake pcl_ppssTargets.cmake; do
  [[ -f "$cmake_dir/$f" ]] || fail "$f not installed beside pcl_ppssConfig.cmake"
done
[[ -f "$cmake_dir/pcl_ppss_ioTargets.cmake" ]] || fail "pcl_ppss_ioTargets.cmake (the component io) not installed"
for f in include/pcl_ppss/pcl_ppss_export.h include/pcl_ppss/mls_smoothing.h \
         include/pcl_ppss/mls/mls_projection.h include/pcl_ppss/impl/mls_smoothing.hpp \
         include/pcl_ppss/io/cloud_reader.h include/pcl_ppss/io/pcl_ppss_io_export.h \
         share/pcl_ppss/package.xml; do
  [[ -f "$PREFIX/$f" ]] || fail "$f not installed"
done
# The layers' internals (<layer>/detail/) are not installed, but for those installed headers include.
[[ -f "$PREFIX/include/pcl_ppss/codec/detail/range_coder.h" ]] \
  || fail "include/pcl_ppss/codec/detail/range_coder.h (included by codec/displacement_coder.h) not installed"
[[ -f "$PREFIX/include/pcl_ppss/common/detail/cell_hash.h" ]] \
  || fail "include/pcl_ppss/common/detail/cell_hash.h (included by mls/cell_grid.h) not installed"
[[ -f "$PREFIX/include/pcl_ppss/common/detail/parallel_for.h" ]] \
  || fail "include/pcl_ppss/common/detail/parallel_for.h (included by impl/mls_surface.hpp) not installed"
internals="$(find "$PREFIX/include/pcl_ppss" -path '*/detail/*' ! -path '*/codec/detail/range_coder.h' \
  ! -path '*/common/detail/cell_hash.h' ! -path '*/common/detail/parallel_for.h' -print)"
[[ -z "$internals" ]] || fail "internal headers installed: $internals"
# The export must be relocatable: no path into the source tree or the build tree.
if grep -n -F -e "$SOURCE_DIR" -e "$BUILD_DIR" "$cmake_dir"/*.cmake; then
  fail "the installed CMake files name the source or build tree (lines above)"
fi

echo "[packaging] configure $DOWNSTREAM_DIR against $PREFIX"
compilers=()
[[ -n "$C_COMPILER" ]] && compilers+=("-DCMAKE_C_COMPILER=$C_COMPILER")
[[ -n "$CXX_COMPILER" ]] && compilers+=("-DCMAKE_CXX_COMPILER=$CXX_COMPILER")
"$CMAKE" -S "$DOWNSTREAM_DIR" -B "$DOWNSTREAM_BUILD" \
  -DCMAKE_BUILD_TYPE="$CONFIG" \
  -DCMAKE_PREFIX_PATH="$PREFIX" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF \
  -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON \
  "${compilers[@]}" >"$WORK/configure.log" 2>&1 \
  || { cat "$WORK/configure.log"; fail "configure of the downstream project"; }
found_dir="$(sed -n 's/^pcl_ppss_DIR:PATH=//p' "$DOWNSTREAM_BUILD/CMakeCache.txt")"
[[ "$(cd "$found_dir" && pwd)" == "$(cd "$cmake_dir" && pwd)" ]] \
  || fail "the downstream project found pcl_ppss in '$found_dir', not in the prefix"

# tests/downstream enables CXX only; finding pcl_ppss (PCL, VTK) must not have enabled C for it.
if compgen -G "$DOWNSTREAM_BUILD/CMakeFiles/*/CMakeCCompiler.cmake" >/dev/null; then
  fail "configuring the downstream project enabled the C language (through find_package(pcl_ppss)?)"
fi

echo "[packaging] build the downstream project"
"$CMAKE" --build "$DOWNSTREAM_BUILD" --config "$CONFIG" --parallel 2 >"$WORK/build.log" 2>&1 \
  || { cat "$WORK/build.log"; fail "build of the downstream project"; }

exe="$(find "$DOWNSTREAM_BUILD" -type f -name ppss_downstream -perm -u+x -print -quit)"
[[ -n "$exe" ]] || fail "no ppss_downstream executable built"
if command -v ldd >/dev/null 2>&1; then
  lib="$(ldd "$exe" | sed -n 's/.*libpcl_ppss\.so[^ ]* => \([^ ]*\).*/\1/p' | head -n 1)"
  [[ "$lib" == "$PREFIX/"* ]] || fail "ppss_downstream loads libpcl_ppss from '$lib', not from the prefix"
fi
echo "[packaging] run $exe"
"$exe" || fail "ppss_downstream returned non-zero"

# The component io: pcl_ppss::pcl_ppss_io, found, built against and run (in the build directory: the
# program writes its files into the current directory).
IO_BUILD="$WORK/downstream-io-build"
echo "[packaging] configure $DOWNSTREAM_DIR/io (COMPONENTS io) against $PREFIX"
"$CMAKE" -S "$DOWNSTREAM_DIR/io" -B "$IO_BUILD" \
  -DCMAKE_BUILD_TYPE="$CONFIG" \
  -DCMAKE_PREFIX_PATH="$PREFIX" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF \
  -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON \
  "${compilers[@]}" >"$WORK/configure-io.log" 2>&1 \
  || { cat "$WORK/configure-io.log"; fail "configure of the downstream io project"; }
"$CMAKE" --build "$IO_BUILD" --config "$CONFIG" --parallel 2 >"$WORK/build-io.log" 2>&1 \
  || { cat "$WORK/build-io.log"; fail "build of the downstream io project"; }
io_exe="$(find "$IO_BUILD" -type f -name ppss_downstream_io -perm -u+x -print -quit)"
[[ -n "$io_exe" ]] || fail "no ppss_downstream_io executable built"
if command -v ldd >/dev/null 2>&1; then
  lib="$(ldd "$io_exe" | sed -n 's/.*libpcl_ppss_io\.so[^ ]* => \([^ ]*\).*/\1/p' | head -n 1)"
  [[ "$lib" == "$PREFIX/"* ]] || fail "ppss_downstream_io loads libpcl_ppss_io from '$lib', not from the prefix"
fi
echo "[packaging] run $io_exe"
(cd "$IO_BUILD" && "$io_exe") || fail "ppss_downstream_io returned non-zero"
codecs_exe="$(find "$IO_BUILD" -type f -name ppss_downstream_codecs -perm -u+x -print -quit)"
[[ -n "$codecs_exe" ]] || fail "no ppss_downstream_codecs executable built"
echo "[packaging] run $codecs_exe"
"$codecs_exe" || fail "ppss_downstream_codecs returned non-zero"
echo "[packaging] passed"
