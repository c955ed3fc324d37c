#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Build the MLS smoothing benchmark and run it with its defaults (extra arguments are passed on,
# e.g. --repeats 5 or --dataset bunny). The report goes to the terminal and to out/mls_bench.txt.
# Environment: BUILD_DIR (default build/), OUT_DIR (default out/), JOBS (default 2); see run_bench.sh.
exec bash "$(dirname "${BASH_SOURCE[0]}")/run_bench.sh" mls_bench "$@"
