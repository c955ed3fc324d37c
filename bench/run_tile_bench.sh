#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
#
# Tiled containers against one stream, on a synthetic height field of N points (make_height_field:
# a seeded jittered grid over [0,1]^2): wall time and peak memory (GNU time's maximum resident set)
# of ppss_encode (one stream), ppss_tile_encode in memory and out of core (-tile_size, 1 and 2
# jobs), and the bytes ppss_tile_decode reads for a small region against the whole container.
#
#   bash bench/run_tile_bench.sh [-points N] [-tile_size s] [-build DIR] [-out DIR]
#
# Defaults: N = 2,000,000, s = 0.25 (16 tiles), build/, out/tile_bench/. Prints a Markdown table.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
POINTS=2000000
TILE=0.25
BUILD="$ROOT/build"
OUT="$ROOT/out/tile_bench"
while [[ $# -gt 0 ]]; do
  case "$1" in
    -points) POINTS=$2; shift 2 ;;
    -tile_size) TILE=$2; shift 2 ;;
    -build) BUILD=$2; shift 2 ;;
    -out) OUT=$2; shift 2 ;;
    *) echo "run_tile_bench: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ -x /usr/bin/time ]] || { echo "run_tile_bench: needs GNU time (/usr/bin/time, Debian package time)" >&2; exit 2; }
mkdir -p "$OUT"
cloud="$OUT/height_$POINTS.pcd"
[[ -s "$cloud" ]] || "$BUILD/bench/make_height_field" "$cloud" -points "$POINTS" >/dev/null

# measure NAME COMMAND...: one table row (wall s, peak MB) and the command's key=value line.
measure () {
  local name=$1
  shift
  /usr/bin/time -f "%e %M" -o "$OUT/time" "$@" >"$OUT/stdout" 2>"$OUT/stderr" ||
    { echo "run_tile_bench: $name failed:" >&2; tail -n 5 "$OUT/stderr" >&2; exit 1; }
  read -r wall kb <"$OUT/time"
  local bytes
  bytes=$(grep -o -E '(^| )bytes(_read)?=[0-9]+' "$OUT/stdout" | tail -n 1 | cut -d= -f2)
  printf '| %s | %s | %d | %s |\n' "$name" "$wall" $((kb / 1024)) "${bytes:--}"
}

echo "Height field of $POINTS points, tiles of $TILE (of a unit square); $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)."
echo
echo "| run | wall s | peak MB | bytes |"
echo "|---|---|---|---|"
measure "ppss_encode (one stream, 2 threads)" "$BUILD/samples/ppss_encode" "$cloud" "$OUT/one.ppss" -threads 2
measure "ppss_tile_encode -in_memory, 1 job" "$BUILD/samples/ppss_tile_encode" "$cloud" "$OUT/mem.ppsst" -tile_size "$TILE" -in_memory -threads 1
measure "ppss_tile_encode out of core, 1 job" "$BUILD/samples/ppss_tile_encode" "$cloud" "$OUT/ooc1.ppsst" -tile_size "$TILE" -threads 1
measure "ppss_tile_encode out of core, 2 jobs" "$BUILD/samples/ppss_tile_encode" "$cloud" "$OUT/ooc2.ppsst" -tile_size "$TILE" -jobs 2
cmp -s "$OUT/mem.ppsst" "$OUT/ooc1.ppsst" && cmp -s "$OUT/ooc1.ppsst" "$OUT/ooc2.ppsst" ||
  { echo "run_tile_bench: the containers differ" >&2; exit 1; }
measure "ppss_tile_decode, all" "$BUILD/samples/ppss_tile_decode" "$OUT/ooc1.ppsst" "$OUT/all.pcd" -threads 2
measure "ppss_tile_decode -roi (a 0.1 x 0.1 corner)" "$BUILD/samples/ppss_tile_decode" "$OUT/ooc1.ppsst" "$OUT/roi.pcd" \
  -roi 0,0,-1,0.1,0.1,1 -threads 2
echo
echo "The three containers are identical (cmp)."
