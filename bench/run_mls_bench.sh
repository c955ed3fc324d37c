#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Build the MLS smoothing benchmark and run it with its defaults (extra arguments are passed on,
# e.g. --repeats 5 or --dataset bunny). The report goes to the terminal and to out/mls_bench.txt.
# Environment: BUILD_DIR (default build/), OUT_DIR (default out/), JOBS (default 2).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-${root}/build}"
cd "${root}"

if [[ ! -f "${build}/CMakeCache.txt" ]]; then
  cmake -S "${root}" -B "${build}" -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "${build}" --target mls_bench -j "${JOBS:-2}"

out="${OUT_DIR:-${root}/out}"
mkdir -p "${out}"
# Progress lines go to stderr, the report to stdout; both are kept.
"${build}/bench/mls_bench" "$@" 2>&1 | tee "${out}/mls_bench.txt"
