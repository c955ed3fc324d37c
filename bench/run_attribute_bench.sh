#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Build the attribute benchmark and run it with its defaults (every section: colour against Draco and
# PCL's octree codec, the Kinect stress case, the intensity terrain, the decode time); extra arguments
# are passed on (e.g. -sections ppss,timing -repeats 5). The report goes to the terminal and to
# out/attribute_bench.txt. Environment: BUILD_DIR (default build/), OUT_DIR (default out/), JOBS
# (default 2); see run_bench.sh.
exec bash "$(dirname "${BASH_SOURCE[0]}")/run_bench.sh" attribute_bench "$@"
