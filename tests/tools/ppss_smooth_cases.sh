#!/bin/bash
# SPDX-License-Identifier: BSD-3-Clause
# Command-line behaviour of ppss_smooth IN OUT [-width h] [-order m] [-threads n].
# Usage: ppss_smooth_cases.sh CASE PPSS_SMOOTH PPSS_ERROR DATA_DIR
CASE=$1
SMOOTH=$2
ERROR=$3
DATA=$4
source "$(dirname "$0")/tool_test_lib.sh"

make_grid_cloud "$IN/grid.pcd"

case "$CASE" in
  help)
    run "$SMOOTH" -h
    expect_help ppss_smooth
    run "$SMOOTH" --help
    expect_help ppss_smooth
    ;;
  missing_input)
    run "$SMOOTH" "$IN/does_not_exist.pcd" "$OUT/out.pcd"
    expect_clean_failure
    ;;
  garbage_input)
    make_garbage "$IN/garbage.pcd"
    run "$SMOOTH" "$IN/garbage.pcd" "$OUT/out.pcd"
    expect_clean_failure
    make_garbage "$IN/garbage.ply"
    run "$SMOOTH" "$IN/garbage.ply" "$OUT/out.ply"
    expect_clean_failure
    ;;
  empty_cloud)
    make_empty_cloud "$IN/empty.pcd"
    run "$SMOOTH" "$IN/empty.pcd" "$OUT/out.pcd"
    expect_clean_failure
    ;;
  bad_width_negative)
    run "$SMOOTH" "$IN/grid.pcd" "$OUT/out.pcd" -width -1
    expect_clean_failure
    ;;
  bad_width_text)
    run "$SMOOTH" "$IN/grid.pcd" "$OUT/out.pcd" -width abc
    expect_clean_failure
    ;;
  renamed_flags)
    expect_renamed ppss_smooth -radius -width 0.2 "$SMOOTH" "$IN/grid.pcd" "$OUT/out.pcd"
    ;;
  bad_order)
    run "$SMOOTH" "$IN/grid.pcd" "$OUT/out.pcd" -order 7
    expect_clean_failure
    ;;
  bad_threads)
    run "$SMOOTH" "$IN/grid.pcd" "$OUT/out.pcd" -threads x
    expect_clean_failure
    ;;
  bad_output_extension)
    run "$SMOOTH" "$IN/grid.pcd" "$OUT/out.xyz"
    expect_clean_failure
    ;;
  nan_points)
    make_nan_cloud "$IN/nan.pcd"
    run "$SMOOTH" "$IN/nan.pcd" "$OUT/out.pcd"
    expect_success
    [ -s "$OUT/out.pcd" ] || fail "no output written"
    # The three non-finite points are reported: a line about them that carries the count 3.
    grep -iE 'non-finite|nan|skip' "$LOG/stdout" "$LOG/stderr" | grep -qE '(^|[^0-9.])3([^0-9.]|$)' ||
      fail "the 3 skipped non-finite points are not reported"
    ;;
  bunny_small_pcd | bunny_small_ply)
    ext=${CASE##*_}
    run "$SMOOTH" "$DATA/bunny_small.pcd" "$OUT/smooth.$ext"
    expect_success
    [ -s "$OUT/smooth.$ext" ] || fail "no output written"
    left=$(ls -A "$OUT")
    [ "$left" = "smooth.$ext" ] || fail "stray files beside the output: $left"
    # The header names the pcl::PointNormal fields; the count is positive and at most the input's.
    if [ "$ext" = pcd ]; then
      head -c 2000 "$OUT/smooth.pcd" | grep -a -q '^FIELDS x y z.*normal_x normal_y normal_z' ||
        fail "the PCD header lacks the normal fields"
      count=$(head -c 2000 "$OUT/smooth.pcd" | grep -a '^POINTS ' | awk '{ print $2 }')
    else
      # PCL's PLY writer names the normal fields nx, ny, nz.
      head -c 2000 "$OUT/smooth.ply" | grep -a -qE '^property float (nx|normal_x)' || fail "the PLY header lacks the normals"
      count=$(head -c 2000 "$OUT/smooth.ply" | grep -a '^element vertex ' | awk '{ print $3 }')
    fi
    [ -n "$count" ] && [ "$count" -gt 0 ] && [ "$count" -le 397 ] || fail "bad point count '$count'"
    # Readable by the other tool, and close to the input's MLS surface.
    run "$ERROR" "$OUT/smooth.$ext" "$DATA/bunny_small.pcd" -samples 5000
    expect_success
    points=$(value test_points "$LOG/stdout") || fail "no test_points from ppss_error"
    [ "$points" -eq "$count" ] || fail "ppss_error read $points points, the header says $count"
    metro=$(value metro_mean "$LOG/stdout") || fail "no metro_mean from ppss_error"
    less_than "$metro" 100 || fail "the smoothed cloud is far from the input's surface: metro_mean=$metro"
    ;;
  *)
    fail "unknown case $CASE"
    ;;
esac
echo "PASS: ppss_smooth $CASE" >&2
