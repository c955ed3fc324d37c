#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Build one benchmark target and run it: bench/run_bench.sh NAME [arguments passed on]. The report
# goes to the terminal and to out/NAME.txt (run_mls_bench.sh and run_hierarchy_bench.sh call this).
# Environment: BUILD_DIR (default build/), OUT_DIR (default out/), JOBS (default 2).
set -euo pipefail

name="$1"
shift
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-${root}/build}"
cd "${root}"

if [[ ! -f "${build}/CMakeCache.txt" ]]; then
  cmake -S "${root}" -B "${build}" -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "${build}" --target "${name}" -j "${JOBS:-2}"

out="${OUT_DIR:-${root}/out}"
mkdir -p "${out}"
# Progress lines go to stderr, the report to stdout; both are kept.
"${build}/bench/${name}" "$@" 2>&1 | tee "${out}/${name}.txt"
