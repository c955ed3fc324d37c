#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
#
# Issue 15's benchmark on the synthetic survey of scripts/make_survey.py (terrain, buildings, one
# kind with a roof opening, thin trunks and fences, sampled from meshes) and the real LiDAR tile:
#
#   1. memory: ppss_tile_encode out of core on the N-point survey (1 job, then 2 jobs; the same
#      container), wall time and peak resident set (GNU time);
#   2. region reads: ppss_tile_decode -roi on R seeded squares of 1% of the survey's area, bytes read
#      over the container's bytes (median and max), and one square aligned with the tile grid;
#   3. workers: python3 -m pcl_ppss.tiles on a LocalCluster of 1 and 2 workers (bench/dask_bench.py)
#      on the small survey (M points, the same density);
#   4. seams: coverage and accuracy within 2 halo widths of a seam against the interior
#      (bench/survey_seams.py) on the small survey, tiled and, as the baseline, as one stream;
#   5. tiling cost: bits of the tiles over one stream's, on the terrain tile and the horse, for
#      tile budgets of 1/2, 1/4 and 1/8 of the cloud.
#
#   bash bench/run_survey_bench.sh [-points N] [-small M] [-tile_size S] [-regions R] [-repeats K]
#                                  [-build DIR] [-out DIR] [-skip_large]
#
# Defaults: N = 20,000,000 (1000 m x 1000 m), M = 2,000,000, S = a thirtieth of the survey's side
# (33.334 m: a third of a region square's side, so that a square meets 4 x 4 tiles of 900), R = 9,
# K = 3, build/, out/survey_bench/. Prints Markdown tables.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
POINTS=20000000
SMALL=2000000
TILE=
REGIONS=9
REPEATS=3
BUILD="$ROOT/build"
OUT="$ROOT/out/survey_bench"
SKIP_LARGE=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    -points) POINTS=$2; shift 2 ;;
    -small) SMALL=$2; shift 2 ;;
    -tile_size) TILE=$2; shift 2 ;;
    -regions) REGIONS=$2; shift 2 ;;
    -repeats) REPEATS=$2; shift 2 ;;
    -build) BUILD=$2; shift 2 ;;
    -out) OUT=$2; shift 2 ;;
    -skip_large) SKIP_LARGE=1; shift ;;
    *) echo "run_survey_bench: unknown option $1" >&2; exit 2 ;;
  esac
done
PY=/usr/bin/python3
[[ -x /usr/bin/time ]] || { echo "run_survey_bench: needs GNU time (Debian package time)" >&2; exit 2; }
mkdir -p "$OUT"
[[ -n "$TILE" ]] || TILE=$("$PY" -c "import math; print('%.3f' % (math.sqrt($POINTS / 20.0) / 30 + 0.0005))")
export PYTHONPATH="$BUILD/python${PYTHONPATH:+:$PYTHONPATH}"
# The survey's extent for a point count at 20 points per square metre.
extent_for () { "$PY" -c "import math; print('%.3f' % math.sqrt($1 / 20.0))"; }
# value KEY FILE: the value of KEY in FILE's key=value words.
value () { grep -o -E "(^| )$1=[^ ]+" "$2" | tail -n 1 | cut -d= -f2; }

# measure NAME COMMAND...: a table row (wall s, peak MB) and the command's stdout in $OUT/stdout.
measure () {
  local name=$1
  shift
  /usr/bin/time -f "%e %M" -o "$OUT/time" "$@" >"$OUT/stdout" 2>"$OUT/stderr" ||
    { echo "run_survey_bench: $name failed:" >&2; tail -n 5 "$OUT/stderr" >&2; exit 1; }
  read -r wall kb <"$OUT/time"
  printf '| %s | %s | %d | %s |\n' "$name" "$wall" $((kb / 1024)) "$(value bytes "$OUT/stdout")"
}

survey () { # survey N: makes $OUT/survey_N.{pcd,ply} once
  local extent
  extent=$(extent_for "$1")
  [[ -s "$OUT/survey_$1.pcd" && -s "$OUT/survey_$1.ply" ]] ||
    "$PY" "$ROOT/scripts/make_survey.py" "$OUT/survey_$1.pcd" --points "$1" --extent "$extent" \
      --mesh "$OUT/survey_$1.ply" >"$OUT/survey_$1.txt"
  cat "$OUT/survey_$1.txt"
}

echo "$(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg) at the start."
echo
if [[ $SKIP_LARGE == 0 ]]; then
  survey "$POINTS"
  large="$OUT/survey_$POINTS.pcd"
  echo
  echo "### Memory: $POINTS points, tiles of $TILE m"
  echo
  echo "| run | wall s | peak MB | bytes |"
  echo "|---|---|---|---|"
  measure "ppss_tile_encode out of core, 1 job" "$BUILD/samples/ppss_tile_encode" "$large" "$OUT/large1.ppsst" \
    -tile_size "$TILE" -threads 1
  cp "$OUT/stdout" "$OUT/large1.txt"
  measure "ppss_tile_encode out of core, 2 jobs" "$BUILD/samples/ppss_tile_encode" "$large" "$OUT/large2.ppsst" \
    -tile_size "$TILE" -jobs 2
  cmp -s "$OUT/large1.ppsst" "$OUT/large2.ppsst" || { echo "run_survey_bench: the containers differ" >&2; exit 1; }
  echo
  echo "The 1-job and 2-job containers are identical (cmp). $(cat "$OUT/large1.txt")"
  echo
  echo "### Region reads: squares of 1% of the area"
  echo
  "$PY" "$ROOT/bench/survey_regions.py" "$OUT/large1.ppsst" "$large" -tile_size "$TILE" -regions "$REGIONS" \
    -tool "$BUILD/samples/ppss_tile_decode" -scratch "$OUT"
fi

survey "$SMALL"
small="$OUT/survey_$SMALL.pcd"
small_extent=$(extent_for "$SMALL")
small_tile=$("$PY" -c "print('%.3f' % ($small_extent / 4.0))")
echo
echo "### Workers: $SMALL points, tiles of $small_tile m"
echo
"$PY" "$ROOT/bench/dask_bench.py" "$small" -tile_size "$small_tile" -repeats "$REPEATS"

echo
echo "### Seams: $SMALL points, tiles of $small_tile m (1e-4 of the diagonal)"
echo
"$BUILD/samples/ppss_tile_encode" "$small" "$OUT/small.ppsst" -tile_size "$small_tile" >/dev/null 2>&1
halo=$("$BUILD/samples/ppss_info" "$OUT/small.ppsst" | sed -n -E 's/.*halo ([0-9.eE+-]+).*/\1/p' | head -n 1)
"$BUILD/samples/ppss_tile_decode" "$OUT/small.ppsst" "$OUT/small_tiled.pcd" >/dev/null 2>&1
"$BUILD/samples/ppss_encode" "$small" "$OUT/small.ppss" -threads 2 >/dev/null 2>&1
"$BUILD/samples/ppss_decode" "$OUT/small.ppss" "$OUT/small_one.pcd" -threads 2 >/dev/null 2>&1
echo "halo $halo m"
echo
echo "| stream | measure | near a seam | interior | ratio |"
echo "|---|---|---|---|---|"
seams=(-tile_size "$small_tile" -halo "$halo" -extent "$small_extent" -seed 1 -error_tool "$BUILD/samples/ppss_error")
"$PY" "$ROOT/bench/survey_seams.py" "$OUT/small_tiled.pcd" "$small" "$OUT/survey_$SMALL.ply" "${seams[@]}" \
  -label tiled | tee "$OUT/seams_tiled.txt" | grep '^|'
"$PY" "$ROOT/bench/survey_seams.py" "$OUT/small_one.pcd" "$small" "$OUT/survey_$SMALL.ply" "${seams[@]}" \
  -label "one stream" | tee "$OUT/seams_one.txt" | grep '^|'
grep -h '^label' "$OUT/seams_tiled.txt" "$OUT/seams_one.txt"

echo
echo "### Tiling cost: tiles against one stream"
echo
echo "| cloud | points | tile budget | tiles | bytes | one stream bytes | ratio |"
echo "|---|---|---|---|---|---|---|"
for cloud in "$ROOT/data/terrain_fsite8.pcd" "$ROOT/data/horse.pcd"; do
  "$BUILD/samples/ppss_encode" "$cloud" "$OUT/one.ppss" -threads 2 >"$OUT/one.txt" 2>/dev/null
  one=$(value bytes "$OUT/one.txt")
  n=$(value input_points "$OUT/one.txt")
  for split in 2 4 8; do
    budget=$(((n * 101 / 100 + split - 1) / split)) # 1% above 1/split: the median splits are not exact
    "$BUILD/samples/ppss_tile_encode" "$cloud" "$OUT/cost.ppsst" -tile_points "$budget" -threads 2 >"$OUT/cost.txt" 2>/dev/null
    bytes=$(value bytes "$OUT/cost.txt")
    printf '| %s | %d | %d | %s | %s | %s | %.3f |\n' "$(basename "$cloud" .pcd)" "$n" "$budget" \
      "$(value tiles "$OUT/cost.txt")" "$bytes" "$one" "$("$PY" -c "print($bytes / $one)")"
  done
done
echo
echo "Load $(cut -d' ' -f1-3 /proc/loadavg) at the end."
