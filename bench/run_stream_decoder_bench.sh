#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Progressive transmission's cost: data/bunny.pcd and data/kinect_table_scene.pcd encoded with
# ppss_encode's defaults, then stream_decoder_bench (feeding in 4 KB chunks against one whole decode,
# median of 3). Extra arguments are passed on (e.g. --chunk 1024, --runs 5, --threads 2). The report
# goes to the terminal and to out/stream_decoder_bench.txt.
# Environment: BUILD_DIR (default build/), OUT_DIR (default out/), JOBS (default 2).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUILD_DIR:-${root}/build}"
out="${OUT_DIR:-${root}/out}"
cmake --build "${build}" --target ppss_encode stream_decoder_bench -j "${JOBS:-2}"
mkdir -p "${out}"
streams=()
for model in bunny kinect_table_scene; do
  "${build}/samples/ppss_encode" "${root}/data/${model}.pcd" "${out}/${model}.ppss" >/dev/null
  streams+=("${out}/${model}.ppss")
done
"${build}/bench/stream_decoder_bench" "$@" "${streams[@]}" 2>&1 | tee "${out}/stream_decoder_bench.txt"
