#!/bin/bash
# SPDX-License-Identifier: BSD-3-Clause
# Command-line behaviour of ppss_base IN OUT [-width h] [-epsilon e] [-seed s] [-no_coverage] [-threads n].
# Usage: ppss_base_cases.sh CASE PPSS_BASE DATA_DIR
CASE=$1
BASE=$2
DATA=$3
source "$(dirname "$0")/tool_test_lib.sh"

make_grid_cloud "$IN/grid.pcd"

# pcd_count FILE: the POINTS of a PCD header.
pcd_count ()
{
  head -c 2000 "$1" | grep -a '^POINTS ' | awk '{ print $2 }'
}

# pcd_records FILE: the points of a binary PCD of x y z floats, one hex line of 12 bytes each, sorted.
pcd_records ()
{
  local at
  at=$(grep -a -b -m1 '^DATA binary$' "$1" | cut -d: -f1)
  [ -n "$at" ] || fail "$1 is not a binary PCD"
  tail -c +$((at + 13)) "$1" | od -An -v -tx1 -w12 | sort
}

case "$CASE" in
  help)
    run "$BASE" -h
    expect_help ppss_base
    grep -q -- "-epsilon" "$LOG/all" || fail "help does not mention -epsilon"
    grep -q -- "-seed" "$LOG/all" || fail "help does not mention -seed"
    grep -q -- "-no_coverage" "$LOG/all" || fail "help does not mention -no_coverage"
    run "$BASE" --help
    expect_help ppss_base
    ;;
  missing_input)
    run "$BASE" "$IN/does_not_exist.pcd" "$OUT/out.pcd"
    expect_clean_failure
    run "$BASE" "$IN/grid.pcd"
    expect_clean_failure
    ;;
  garbage_input)
    make_garbage "$IN/garbage.pcd"
    run "$BASE" "$IN/garbage.pcd" "$OUT/out.pcd"
    expect_clean_failure
    make_garbage "$IN/garbage.ply"
    run "$BASE" "$IN/garbage.ply" "$OUT/out.ply"
    expect_clean_failure
    ;;
  empty_cloud)
    make_empty_cloud "$IN/empty.pcd"
    run "$BASE" "$IN/empty.pcd" "$OUT/out.pcd"
    expect_clean_failure
    ;;
  bad_width)
    for width in -1 0 abc nan; do
      run "$BASE" "$IN/grid.pcd" "$OUT/out.pcd" -width "$width"
      expect_clean_failure
    done
    ;;
  bad_epsilon)
    for epsilon in -0.1 1.5 abc; do
      run "$BASE" "$IN/grid.pcd" "$OUT/out.pcd" -epsilon "$epsilon"
      expect_clean_failure
    done
    ;;
  bad_seed)
    for seed in abc -1 1.5 0x 12x 99999999999999999999999; do
      run "$BASE" "$IN/grid.pcd" "$OUT/out.pcd" -seed "$seed"
      expect_clean_failure
    done
    run "$BASE" "$IN/grid.pcd" "$OUT/out.pcd" -seed
    expect_clean_failure
    ;;
  bad_threads)
    run "$BASE" "$IN/grid.pcd" "$OUT/out.pcd" -threads x
    expect_clean_failure
    ;;
  unknown_option)
    run "$BASE" "$IN/grid.pcd" "$OUT/out.pcd" -coverage
    expect_clean_failure
    ;;
  nan_points)
    make_nan_cloud "$IN/nan.pcd"
    run "$BASE" "$IN/nan.pcd" "$OUT/out.pcd"
    expect_success
    grep -iE 'non-finite' "$LOG/stdout" "$LOG/stderr" | grep -qE '(^|[^0-9.])3([^0-9.]|$)' ||
      fail "the 3 skipped non-finite points are not reported"
    count=$(pcd_count "$OUT/out.pcd")
    [ -n "$count" ] && [ "$count" -gt 0 ] && [ "$count" -lt 900 ] || fail "bad point count '$count'"
    ;;
  renamed_flags)
    expect_renamed ppss_base -radius -width 0.01 "$BASE" "$DATA/bunny_small.pcd" "$OUT/old.pcd"
    run "$BASE" "$DATA/bunny_small.pcd" "$OUT/new.pcd" -width 0.01
    expect_success
    run "$BASE" "$DATA/bunny_small.pcd" "$OUT/old.pcd" -radius 0.01
    expect_success
    cmp -s "$OUT/old.pcd" "$OUT/new.pcd" || fail "-radius and -width give different base sets"
    ;;
  bunny_small)
    # Every point is its own base point when h is far below the spacing: a copy through the same writer.
    run "$BASE" "$DATA/bunny_small.pcd" "$OUT/all.pcd" -width 1e-9
    expect_success
    all=$(pcd_count "$OUT/all.pcd")
    [ "$all" = 397 ] || fail "with a tiny h all 397 points should be kept, got '$all'"
    run "$BASE" "$DATA/bunny_small.pcd" "$OUT/base.pcd"
    expect_success
    grep -q 'Derived -width' "$LOG/stdout" || fail "the derived h is not printed"
    grep -qE 'Base set: [0-9]+ of 397 points \([0-9.]+%\) in [0-9]+ ms' "$LOG/stdout" || fail "no count, percentage and time"
    count=$(pcd_count "$OUT/base.pcd")
    [ -n "$count" ] && [ "$count" -gt 3 ] && [ "$count" -lt 100 ] || fail "bad base count '$count' (of 397)"
    left=$(ls -A "$OUT" | tr '\n' ' ')
    [ "$left" = "all.pcd base.pcd " ] || fail "stray files beside the output: $left"
    pcd_records "$OUT/all.pcd" >"$WORK/all.txt"
    pcd_records "$OUT/base.pcd" >"$WORK/base.txt"
    [ "$(grep -c . "$WORK/base.txt")" -eq "$count" ] || fail "the header says $count points, the data differ"
    extra=$(comm -23 "$WORK/base.txt" "$WORK/all.txt" | grep -c .)
    [ "$extra" -eq 0 ] || fail "$extra base points are not input points"
    # The same in PLY.
    run "$BASE" "$DATA/bunny_small.pcd" "$OUT/base.ply"
    expect_success
    ply=$(head -c 2000 "$OUT/base.ply" | grep -a '^element vertex ' | awk '{ print $3 }')
    [ "$ply" = "$count" ] || fail "the PLY has $ply points, the PCD $count"
    ;;
  same_seed)
    run "$BASE" "$DATA/bunny_small.pcd" "$OUT/a.pcd" -seed 42 -threads 1
    expect_success
    run "$BASE" "$DATA/bunny_small.pcd" "$OUT/b.pcd" -seed 42 -threads 2
    expect_success
    cmp -s "$OUT/a.pcd" "$OUT/b.pcd" || fail "same seed, different output"
    run "$BASE" "$DATA/bunny_small.pcd" "$OUT/c.pcd" -seed 0x2a
    expect_success
    cmp -s "$OUT/a.pcd" "$OUT/c.pcd" || fail "-seed 42 and -seed 0x2a differ"
    ;;
  different_seed)
    run "$BASE" "$DATA/bunny_small.pcd" "$OUT/a.pcd" -seed 1
    expect_success
    run "$BASE" "$DATA/bunny_small.pcd" "$OUT/b.pcd" -seed 2
    expect_success
    ! cmp -s "$OUT/a.pcd" "$OUT/b.pcd" || fail "different seeds, same output"
    ;;
  no_coverage)
    run "$BASE" "$DATA/bunny_small.pcd" "$OUT/covered.pcd"
    expect_success
    run "$BASE" "$DATA/bunny_small.pcd" "$OUT/paper.pcd" -no_coverage
    expect_success
    grep -q 'coverage pass: off' "$LOG/stdout" || fail "the skipped coverage pass is not reported"
    covered=$(pcd_count "$OUT/covered.pcd")
    paper=$(pcd_count "$OUT/paper.pcd")
    [ "$paper" -le "$covered" ] || fail "the coverage pass removed points: $paper > $covered"
    ;;
  *)
    fail "unknown case $CASE"
    ;;
esac
echo "PASS: ppss_base $CASE" >&2
