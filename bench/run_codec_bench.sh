#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Rate-distortion benchmark of the PPSS codec against Draco and PCL's octree codec: builds the tools,
# runs bench/codec_bench.py (arguments are passed on) and writes its report to the terminal and to
# out/codec_bench.txt, the plot to out/codec_rate_distortion.png.
# Environment: BUILD_DIR (default build/), OUT_DIR (default out/), JOBS (default 2).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-${root}/build}"
out="${OUT_DIR:-${root}/out}"
cd "${root}"

if [[ ! -f "${build}/CMakeCache.txt" ]]; then
  cmake -S "${root}" -B "${build}" -DCMAKE_BUILD_TYPE=Release
fi
# ppss_error measures every codec and pcl_octree_codec is the baseline: both are needed. Without
# ppss_encode/ppss_decode the script runs the other codecs and says that it skipped PPSS.
cmake --build "${build}" --target ppss_error pcl_octree_codec -j "${JOBS:-2}"
if ! cmake --build "${build}" --target ppss_encode ppss_decode -j "${JOBS:-2}"; then
  echo "run_codec_bench.sh: ppss_encode/ppss_decode did not build; the PPSS rows will be skipped." >&2
fi

mkdir -p "${out}"
# Debian's interpreter: it has python3-matplotlib (the python3 first on PATH may not).
# Progress lines go to stderr, the report to stdout (kept in codec_bench.txt).
/usr/bin/python3 "${root}/bench/codec_bench.py" --build "${build}" --out "${out}" "$@" | tee "${out}/codec_bench.txt"
