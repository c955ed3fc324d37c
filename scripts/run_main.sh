#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
#
# The main job: install the dependencies, build, then on the bunny
#  1. smooth it with the PPSS projection operator and measure the result against the bunny's mesh;
#  2. build its progressive point set surface: a base set (ppss_base, ~6% of the points), refined in
#     three levels towards the scan (ppss_refine), and measure every level (ppss_error).
#  3. compress it into a .ppss stream (ppss_encode, error bound 1e-4 of the diagonal), print the
#     stream's table (ppss_info), decode it (ppss_decode) and measure the decoded surface;
#  4. render the pictures (README.md, docs/RESULTS.md) of the stream's levels and displacements (scripts/make_pictures.sh).
# Results go to out/ (pictures to docs/images/).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

bash scripts/install_deps.sh
bash scripts/build.sh

mkdir -p out
run () {
  echo "[run_main] $*"
  "$@"
}
run build/samples/ppss_smooth data/bunny.pcd out/bunny_smooth.pcd
run build/samples/ppss_error out/bunny_smooth.pcd data/bunny.pcd -mesh data/bunny.ply

# The bench's configuration (bench/README.md): base-set h = 3.4 x the scan's spacing (1.227e-3 for
# the bunny), rho_0 = 4 x 0.8 x that spacing, so that the last of three levels has about the scan's
# point count.
run build/samples/ppss_base data/bunny.pcd out/bunny_base.pcd -width 0.0041718
run build/samples/ppss_refine out/bunny_base.pcd out/bunny_ppss.pcd -reference data/bunny.pcd -levels 3 \
  -rho 0.0039264 -save_levels out/bunny_ppss -displacement_colors out/bunny_displacements.ply
for level in 0 1 2 3; do
  echo "[run_main] level ${level}:"
  build/samples/ppss_error "out/bunny_ppss_level${level}.pcd" data/bunny.pcd -mesh data/bunny.ply
done
# make_pictures.sh encodes the stream (ppss_encode -error 1e-4) and prints its table (ppss_info).
run bash scripts/make_pictures.sh
run build/samples/ppss_decode out/bunny.ppss out/bunny_decoded.pcd
run build/samples/ppss_error out/bunny_decoded.pcd data/bunny.pcd -mesh data/bunny.ply
echo "[run_main] done: out/bunny_smooth.pcd, out/bunny_ppss.pcd (levels: out/bunny_ppss_level*.pcd," \
     "displacement colours: out/bunny_displacements.ply), out/bunny.ppss, out/bunny_decoded.pcd," \
     "docs/images/bunny_levels.png, docs/images/bunny_displacement.png"
