#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Build the progressive hierarchy benchmark and run it with its defaults (extra arguments are passed
# on, e.g. --repeats 5, --dataset horse, --points 250000, --data-dir D, --base-radius-factor F,
# --levels L, --rho0-factor F, --h0-factor F, --threads N). The report goes to the terminal and to
# out/hierarchy_bench.txt.
# Environment: BUILD_DIR (default build/), OUT_DIR (default out/), JOBS (default 2).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-${root}/build}"
cd "${root}"

if [[ ! -f "${build}/CMakeCache.txt" ]]; then
  cmake -S "${root}" -B "${build}" -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "${build}" --target hierarchy_bench -j "${JOBS:-2}"

out="${OUT_DIR:-${root}/out}"
mkdir -p "${out}"
# Progress lines go to stderr, the report to stdout; both are kept.
"${build}/bench/hierarchy_bench" "$@" 2>&1 | tee "${out}/hierarchy_bench.txt"
