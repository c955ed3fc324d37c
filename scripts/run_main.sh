#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
#
# The main job: install the dependencies, build, smooth the bunny with the PPSS projection operator
# and measure the result against the bunny's mesh. Results go to out/.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

bash scripts/install_deps.sh
bash scripts/build.sh

mkdir -p out
echo "[run_main] ppss_smooth data/bunny.pcd out/bunny_smooth.pcd"
build/samples/ppss_smooth data/bunny.pcd out/bunny_smooth.pcd
echo "[run_main] ppss_error out/bunny_smooth.pcd data/bunny.pcd -mesh data/bunny.ply"
build/samples/ppss_error out/bunny_smooth.pcd data/bunny.pcd -mesh data/bunny.ply
echo "[run_main] done: out/bunny_smooth.pcd"
