#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Build the adaptive refinement benchmark and run it (extra arguments are passed on, e.g. --repeats 5,
# --view-angle 0.004, --eye x,y,z, --threads N, --data-dir D). The report goes to the terminal and to
# out/adaptive_bench.txt.
# Environment: BUILD_DIR (default build/), OUT_DIR (default out/), JOBS (default 2); see run_bench.sh.
exec bash "$(dirname "${BASH_SOURCE[0]}")/run_bench.sh" adaptive_bench "$@"
