#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Build the progressive hierarchy benchmark and run it with its defaults (extra arguments are passed
# on, e.g. --repeats 5, --dataset horse, --points 250000, --data-dir D, --base-width-factor F,
# --levels L, --rho0-factor F, --h0-factor F, --threads N). The report goes to the terminal and to
# out/hierarchy_bench.txt.
# Environment: BUILD_DIR (default build/), OUT_DIR (default out/), JOBS (default 2); see run_bench.sh.
exec bash "$(dirname "${BASH_SOURCE[0]}")/run_bench.sh" hierarchy_bench "$@"
