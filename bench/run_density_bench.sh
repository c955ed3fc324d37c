#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Density benchmark: builds the tools, runs bench/density_bench.py (arguments are passed on, e.g.
# --configs 'uniform=-schedule uniform;local=-schedule local' or --clouds bunny_gradient) and writes
# its report to the terminal and to out/density_bench.txt, the raw figures to out/density_bench.json.
# Environment: BUILD_DIR (default build/), OUT_DIR (default out/), JOBS (default 2).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-${root}/build}"
out="${OUT_DIR:-${root}/out}"
cd "${root}"

# Build output goes to stderr: stdout is the report alone.
if [[ ! -f "${build}/CMakeCache.txt" ]]; then
  cmake -S "${root}" -B "${build}" -DCMAKE_BUILD_TYPE=Release >&2
fi
# The data helper needs only PCL; the tools and spacing_compare need the library. If they do not
# build, the binaries already in the build directory are measured, and the report says so.
cmake --build "${build}" --target make_height_field -j "${JOBS:-2}" >&2
notes=()
if ! cmake --build "${build}" --target ppss_encode ppss_decode ppss_error spacing_compare -j "${JOBS:-2}" >&2; then
  echo "run_density_bench.sh: the tools did not build; measuring the binaries already in ${build}." >&2
  notes=(--note "the tools did not build at this commit: the binaries already in the build directory were measured")
fi

mkdir -p "${out}"
# Debian's interpreter, as in run_codec_bench.sh (the python3 first on PATH may differ).
# Progress lines go to stderr, the report to stdout; the driver writes density_bench.txt itself.
exec /usr/bin/python3 "${root}/bench/density_bench.py" --build "${build}" --out "${out}" "${notes[@]}" "$@"
