#!/bin/bash
# SPDX-License-Identifier: BSD-3-Clause
# Command-line behaviour of the refinement stages: ppss_filter IN OUT -gains g0,g1,... (IN a .ppss
# stream or a cloud), ppss_decode's -gains, -adaptive, -max_points and target-spacing options
# (-view_point, -view_angle, -roi, -roi_spacing, -roi_grade, -curvature_spacing, -curvature_scale), and
# ppss_refine's -gains and target-spacing options. PCD outputs are read with Debian's python3
# (tests/tools/pcd_tool.py).
# Usage: ppss_filter_cases.sh CASE PPSS_FILTER PPSS_ENCODE PPSS_DECODE PPSS_REFINE DATA_DIR
CASE=$1
FILTER=$2
ENCODE=$3
DECODE=$4
REFINE=$5
DATA=$6
source "$(dirname "$0")/tool_test_lib.sh"

PYTHON=/usr/bin/python3
[ -x "$PYTHON" ] || fail "$PYTHON is missing (Debian package python3)"
PY_HELPER="$WORK/stages.py"

cat >"$WORK/stages.py" <<'PY'
import os, sys
sys.path.insert(0, os.environ['PCD_TOOL_DIR'])  # tests/tools: pcd_tool.py
from pcd_tool import die, emit, load_pcd, column, xyz_prefix

def near(path, x, y, z, radius, first):
    """Of the points after the FIRST ones, how many lie farther than RADIUS from (x, y, z)."""
    names, records = load_pcd(path)
    c = [float(v) for v in (x, y, z)]
    xyz = list(zip(*(column(names, records, k) for k in 'xyz')))[int(first):]
    far = sum(1 for p in xyz if sum((p[i] - c[i]) ** 2 for i in range(3)) > float(radius) ** 2)
    emit([('added', len(xyz)), ('far', far)])

def inside(path, x0, y0, z0, x1, y1, z1, first, margin):
    """Of the points after the FIRST ones, how many lie farther than MARGIN outside the box."""
    names, records = load_pcd(path)
    m = float(margin)
    lo, hi = [float(v) - m for v in (x0, y0, z0)], [float(v) + m for v in (x1, y1, z1)]
    xyz = list(zip(*(column(names, records, k) for k in 'xyz')))[int(first):]
    out = sum(1 for p in xyz if any(p[i] < lo[i] or p[i] > hi[i] for i in range(3)))
    emit([('added', len(xyz)), ('outside', out)])

{'xyz_prefix': xyz_prefix, 'near': near, 'inside': inside}[sys.argv[1]](*sys.argv[2:])
PY
# ok TOOL ARGS...: runs it, expects success, keeps its stdout as OUT's last argument... in $LOG/stdout.
ok () { run "$@"; expect_success; }

# A stream of bunny_small (3 levels) in in/.
make_stream ()
{
  ok "$ENCODE" "$DATA/bunny_small.pcd" "$IN/small.ppss" -schedule uniform
}

case "$CASE" in
  help)
    run "$FILTER" -h
    expect_success
    grep -q -- "-gains" "$LOG/stdout" "$LOG/stderr" || fail "ppss_filter -h does not mention -gains"
    grep -q -- "Usage: .*ppss_filter" "$LOG/stdout" "$LOG/stderr" || fail "no usage line"
    for tool in "$DECODE" "$REFINE"; do
      run "$tool" -h
      expect_success
      for flag in -gains -view_point -roi -curvature_spacing; do
        grep -q -- "$flag" "$LOG/stdout" "$LOG/stderr" || fail "$(basename "$tool") -h does not mention $flag"
      done
    done
    grep -q -- "-adaptive" <("$DECODE" -h 2>&1) || fail "ppss_decode -h does not mention -adaptive"
    ;;
  bad_options)
    make_stream
    run "$FILTER" "$IN/small.ppss" "$OUT/f.pcd"
    expect_clean_failure # no -gains
    for gains in "1,x" "1,,2" "nan" "1,inf" ""; do
      run "$FILTER" "$IN/small.ppss" "$OUT/f.pcd" -gains "$gains"
      expect_clean_failure
    done
    run "$FILTER" "$IN/small.ppss" "$OUT/f.pcd" -gains
    expect_clean_failure
    run "$FILTER" "$DATA/bunny_small.pcd" "$OUT/f.pcd" -gains 1,2 -level 1 # -level is for streams
    expect_clean_failure
    printf 'not a stream\n' >"$IN/x.txt"
    run "$FILTER" "$IN/x.txt" "$OUT/f.pcd" -gains 1
    expect_clean_failure
    make_garbage "$IN/garbage.ppss"
    run "$FILTER" "$IN/garbage.ppss" "$OUT/f.pcd" -gains 1
    expect_clean_failure
    run "$DECODE" "$IN/small.ppss" "$OUT/d.pcd" -view_angle 0.01 # no -view_point
    expect_clean_failure
    run "$DECODE" "$IN/small.ppss" "$OUT/d.pcd" -roi 0,0,0,1,1 -roi_spacing 0.01 # five numbers
    expect_clean_failure
    run "$DECODE" "$IN/small.ppss" "$OUT/d.pcd" -roi 0,0,0,1,1,1 # no -roi_spacing
    expect_clean_failure
    run "$DECODE" "$IN/small.ppss" "$OUT/d.pcd" -view_point 0,0,0 -adaptive 9
    expect_clean_failure
    run "$DECODE" "$IN/small.ppss" "$OUT/d.pcd" -max_points 1000 # nothing adaptive to bound
    expect_clean_failure
    run "$DECODE" "$IN/small.ppss" "$OUT/d.pcd" -adaptive 1 -max_points 1000.5
    expect_clean_failure
    run "$REFINE" "$DATA/bunny_small.pcd" "$OUT/r.pcd" -gains 1,q
    expect_clean_failure
    ;;
  stream_gains)
    make_stream
    ok "$DECODE" "$IN/small.ppss" "$OUT/plain.pcd"
    plain_points=$(key points "$LOG/stdout")
    ok "$FILTER" "$IN/small.ppss" "$OUT/unit.pcd" -gains 1,1,1
    cp "$LOG/stdout" "$WORK/unit.out"
    [ "$(key points "$WORK/unit.out")" = "$plain_points" ] || fail "unit gains changed the point count"
    py xyz_prefix "$OUT/plain.pcd" "$OUT/unit.pcd"
    [ "$(info prefix)" = 1 ] && [ "$(info points)" = "$plain_points" ] || fail "unit gains moved points"
    ok "$FILTER" "$IN/small.ppss" "$OUT/enhanced.pcd" -gains 1,2,2
    cp "$LOG/stdout" "$WORK/enhanced.out"
    ok "$FILTER" "$IN/small.ppss" "$OUT/smooth.pcd" -gains 1,0,0
    cp "$LOG/stdout" "$WORK/smooth.out"
    unit=$(key mean_abs_curvature "$WORK/unit.out")
    enhanced=$(key mean_abs_curvature "$WORK/enhanced.out")
    smooth=$(key mean_abs_curvature "$WORK/smooth.out")
    echo "fine levels' mean |H|: gains 1,0,0 $smooth, 1,1,1 $unit, 1,2,2 $enhanced" >&2
    less_than "$(awk -v u="$unit" 'BEGIN { print 1.1 * u }')" "$enhanced" || fail "gains 1,2,2 did not sharpen"
    less_than "$smooth" "$(awk -v u="$unit" 'BEGIN { print 0.95 * u }')" || fail "gains 1,0,0 did not smooth"
    py xyz_prefix "$OUT/plain.pcd" "$OUT/enhanced.pcd"
    [ "$(info prefix)" = 0 ] || fail "gains 1,2,2 left every point in place"
    # ppss_decode -gains is the same filter.
    ok "$DECODE" "$IN/small.ppss" "$OUT/decoded_enhanced.pcd" -gains 1,2,2
    py xyz_prefix "$OUT/enhanced.pcd" "$OUT/decoded_enhanced.pcd"
    [ "$(info prefix)" = 1 ] && [ "$(info points)" = "$(info whole)" ] || fail "ppss_decode -gains differs from ppss_filter"
    ;;
  cloud_input)
    ok "$FILTER" "$DATA/bunny_small.pcd" "$OUT/f.pcd" -gains 1,0 -levels 2 -threads 2
    cp "$LOG/stdout" "$WORK/two.out"
    [ "$(key levels "$WORK/two.out")" = 2 ] || fail "-levels 2 gave $(key levels "$WORK/two.out") levels"
    ok "$FILTER" "$DATA/bunny_small.pcd" "$OUT/g.pcd" -gains 1,0 -levels 2 -threads 1
    cmp "$OUT/f.pcd" "$OUT/g.pcd" >&2 || fail "the output depends on the thread count"
    ;;
  decode_adaptive)
    make_stream
    ok "$DECODE" "$IN/small.ppss" "$OUT/plain.pcd"
    plain_points=$(key points "$LOG/stdout")
    # An eye 0.05 in front of a point near the top of the bunny: the added points stay near it.
    ok "$DECODE" "$IN/small.ppss" "$OUT/view.pcd" -view_point -0.03,0.2,0.08 -view_angle 0.01
    cp "$LOG/stdout" "$WORK/view.out"
    [ "$(key adaptive_levels "$WORK/view.out")" = 2 ] || fail "a target without -adaptive should add 2 levels"
    [ "$(key levels_decoded "$WORK/view.out")" = 3 ] || fail "the coded levels were not all decoded"
    py xyz_prefix "$OUT/view.pcd" "$OUT/plain.pcd"
    [ "$(info prefix)" = 1 ] || fail "adaptive levels changed the coded ones"
    less_than "$plain_points" "$(info whole)" || fail "no point was added"
    # rho of the first adaptive step is half the last coded one's; a point is added only where
    # 0.01 x distance < 2 rho.
    py near "$OUT/view.pcd" -0.03 0.2 0.08 0.2 "$plain_points"
    [ "$(info far)" = 0 ] || fail "$(info far) added points far from the eye"
    # A point budget: never more points, the coded ones all kept.
    budget=$(( plain_points + 40 ))
    ok "$DECODE" "$IN/small.ppss" "$OUT/budget.pcd" -view_point -0.03,0.2,0.08 -view_angle 0.01 -max_points "$budget"
    [ "$(key points "$LOG/stdout")" -le "$budget" ] || fail "-max_points $budget gave $(key points "$LOG/stdout") points"
    less_than "$plain_points" "$(key points "$LOG/stdout")" || fail "-max_points left no room for an added point"
    py xyz_prefix "$OUT/budget.pcd" "$OUT/plain.pcd"
    [ "$(info prefix)" = 1 ] || fail "-max_points changed the coded levels"
    ok "$DECODE" "$IN/small.ppss" "$OUT/box.pcd" -roi -0.05,0.1,-0.05,0,0.15,0.05 -roi_spacing 0.0001 -roi_grade 0 -adaptive 1
    # The target is asked at the candidate; the point is then projected onto the surface, which
    # moves it by less than the step's rho (0.0034 here).
    py inside "$OUT/box.pcd" -0.05 0.1 -0.05 0 0.15 0.05 "$plain_points" 0.0035
    [ "$(info outside)" = 0 ] || fail "$(info outside) points added outside the box"
    less_than 0 "$(info added)" || fail "nothing added inside the box"
    ok "$DECODE" "$IN/small.ppss" "$OUT/uniform.pcd" -adaptive 1 # no target: everywhere
    less_than "$(info added)" "$(( $(key points "$LOG/stdout") - plain_points ))" || fail "uniform adds less than the box"
    ;;
  refine_adaptive)
    ok "$REFINE" "$DATA/bunny_small.pcd" "$OUT/uniform.pcd" -levels 2
    uniform=$(grep -o 'Refined [0-9]* -> [0-9]*' "$LOG/stdout" "$LOG/stderr" | awk '{ print $4 }' | head -1)
    ok "$REFINE" "$DATA/bunny_small.pcd" "$OUT/roi.pcd" -levels 2 -roi -0.05,0.1,-0.05,0,0.15,0.05 -roi_spacing 0.0005 -roi_grade 0
    roi=$(grep -o 'Refined [0-9]* -> [0-9]*' "$LOG/stdout" "$LOG/stderr" | awk '{ print $4 }' | head -1)
    grep -q "not-wanted" "$LOG/stdout" "$LOG/stderr" || fail "no not-wanted column in the report"
    echo "points: uniform $uniform, region of interest $roi" >&2
    less_than "$roi" "$uniform" || fail "the region of interest did not reduce the points"
    py inside "$OUT/roi.pcd" -0.05 0.1 -0.05 0 0.15 0.05 6475 0.005
    [ "$(info outside)" = 0 ] || fail "$(info outside) points inserted outside the box"
    ;;
  *)
    fail "unknown case $CASE"
    ;;
esac
echo "PASS: stages $CASE" >&2
