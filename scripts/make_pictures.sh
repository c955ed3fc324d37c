#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
#
# The pictures of README.md and docs/RESULTS.md, from the bunny: its PPSS stream decoded level by level (the paper's Fig. 7),
# the displacement magnitudes of the last level (Fig. 4), the stream filtered by level gains (fine
# bands removed / kept / doubled, coloured by mean curvature) and decoded with two view-dependent
# levels for an eye in front of its face (coloured by level); and the two RGB-D frames of data/ decoded
# at levels 1, 2 and 3 in their coded colour. Rendered off-screen by ppss_view (under xvfb-run when
# there is no display). Writes docs/images/*.png; the streams and clouds go to out/.
#
#   bash scripts/make_pictures.sh      (after scripts/build.sh)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
BUILD="${BUILD_DIR:-build}"
mkdir -p out docs/images

view () {
  if [[ -n "${DISPLAY:-}" ]]; then
    "$BUILD/samples/ppss_view" "$@"
  else
    xvfb-run -a -s "-screen 0 1920x1080x24" "$BUILD/samples/ppss_view" "$@"
  fi
}

"$BUILD/samples/ppss_encode" data/bunny.pcd out/bunny.ppss -error 1e-4 >/dev/null
"$BUILD/samples/ppss_info" out/bunny.ppss
view out/bunny.ppss@0 out/bunny.ppss@1 out/bunny.ppss@2 out/bunny.ppss -color level \
  -screenshot docs/images/bunny_levels.png -size 1600x420 -camera 0,10,1.2 -point_size 2
view out/bunny.ppss -color displacement -screenshot docs/images/bunny_displacement.png -size 800x640 \
  -camera 0,10,1.2 -point_size 2
"$BUILD/samples/ppss_filter" out/bunny.ppss out/bunny_smoothed.pcd -gains 1,0,0 >/dev/null
"$BUILD/samples/ppss_filter" out/bunny.ppss out/bunny_plain.pcd -gains 1,1,1 >/dev/null
"$BUILD/samples/ppss_filter" out/bunny.ppss out/bunny_enhanced.pcd -gains 1,2,2 >/dev/null
view out/bunny_smoothed.pcd out/bunny_plain.pcd out/bunny_enhanced.pcd -color curvature -range -150,150 \
  -screenshot docs/images/bunny_filtered.png -size 1500x520 -camera 0,10,1.2 -point_size 2
"$BUILD/samples/ppss_decode" out/bunny.ppss out/bunny_view.pcd -view_point -0.13,0.14,0.06 -view_angle 0.005 \
  >/dev/null
view out/bunny_view.pcd -color level -screenshot docs/images/bunny_adaptive.png -size 900x640 \
  -camera 0,10,1.2 -point_size 1
# The RGB-D frames, seen from just behind the sensor (at the origin, looking along +z, y down).
for frame in kinect_table_scene rgbd_learn10; do
  "$BUILD/samples/ppss_encode" "data/$frame.pcd" "out/$frame.ppss" -color_error 3,8 >/dev/null
  view "out/$frame.ppss@1" "out/$frame.ppss@2" "out/$frame.ppss@3" -color rgb \
    -screenshot "docs/images/${frame}_color_levels.png" -size 1200x336 \
    -camera "0.01,100/0.13,-0.17,1.6/0.13,-0.17,-0.1/0,-1,0/0.75" -point_size 2
done
echo "[make_pictures] wrote docs/images/bunny_levels.png, bunny_displacement.png, bunny_filtered.png," \
  "bunny_adaptive.png, kinect_table_scene_color_levels.png, rgbd_learn10_color_levels.png"
