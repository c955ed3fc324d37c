#!/bin/bash
# SPDX-License-Identifier: BSD-3-Clause
# Hostile inputs to every tool: each is answered by a clean failure (exit 1, one line on stderr that
# names the problem, nothing written) or by the right result; never a signal, a hang, a blown memory
# budget, a replaced input or a cut-off file reported as written. One CASE per class, several runs
# each. Every run has a time limit (timeout 60: a hang fails the case).
# Usage: hostile_cases.sh CASE BIN_DIR DATA_DIR   (BIN_DIR holds the tools; ppss_view is optional)
CASE=$1
BIN=$2
DATA=$3
source "$(dirname "$0")/tool_test_lib.sh"
export PCD_TOOL_DIR=$(cd "$(dirname "$0")" && pwd)

SMOOTH=$BIN/ppss_smooth
ERROR=$BIN/ppss_error
BASE=$BIN/ppss_base
REFINE=$BIN/ppss_refine
ENCODE=$BIN/ppss_encode
DECODE=$BIN/ppss_decode
INFO=$BIN/ppss_info
STREAM_DEMO=$BIN/ppss_stream_demo
FILTER=$BIN/ppss_filter
PIPELINE=$BIN/pipeline_example
VIEW=$BIN/ppss_view
PYTHON=/usr/bin/python3
[ -x "$PYTHON" ] || fail "$PYTHON is missing (Debian package python3)"

# run_limited TOOL ARGS...: run with a time limit; a hang fails the case.
run_limited ()
{
  run timeout 60 "$@"
  [ "$RC" -ne 124 ] || fail "the tool did not finish in 60 s: $*"
}

# refused PATTERN TOOL ARGS...: a clean failure whose message matches PATTERN (grep -E, case-insensitive).
refused ()
{
  local pattern=$1
  shift
  run_limited "$@"
  expect_clean_failure
  grep -qiE -- "$pattern" "$LOG/stderr" || fail "the message does not match '$pattern'"
}

# refused_late PATTERN TOOL ARGS...: refused once the work has begun: the tool's report of what it
# loaded ("Loaded ...") and its progress lines come before the one error line.
refused_late ()
{
  local pattern=$1
  shift
  run_limited "$@"
  grep -vE '^(Loaded |[a-z_]+: [0-9]+% after)' "$LOG/stderr" >"$LOG/stderr.error"
  mv "$LOG/stderr.error" "$LOG/stderr"
  grep -vE '^(Loaded |[a-z_]+: [0-9]+% after)' "$LOG/stdout" >"$LOG/stdout.error"
  mv "$LOG/stdout.error" "$LOG/stdout"
  expect_clean_failure
  grep -qiE -- "$pattern" "$LOG/stderr" || fail "the message does not match '$pattern'"
}

# The fixtures: a small cloud (in/c.pcd) and its stream (in/s.ppss).
make_grid_cloud "$IN/c.pcd"
make_stream ()
{
  run_limited "$ENCODE" "$IN/c.pcd" "$IN/s.ppss"
  expect_success
}

case "$CASE" in
  not_regular)
    # A directory (named like a file of each kind) as the input of every tool.
    mkdir -p "$IN/d.ppss" "$IN/d.pcd" "$IN/d.ply"
    refused "directory" "$DECODE" "$IN/d.ppss" "$OUT/o.pcd"
    refused "directory" "$INFO" "$IN/d.ppss"
    refused "directory" "$INFO" /tmp
    refused "directory" "$STREAM_DEMO" "$IN/d.ppss"
    refused "directory" "$FILTER" "$IN/d.ppss" "$OUT/o.pcd" -gains 1
    refused "directory" "$ENCODE" "$IN/d.pcd" "$OUT/o.ppss"
    refused "directory" "$SMOOTH" "$IN/d.ply" "$OUT/o.pcd"
    refused "directory" "$BASE" "$IN/d.pcd" "$OUT/o.pcd"
    refused "directory" "$REFINE" "$IN/d.pcd" "$OUT/o.pcd"
    refused "directory" "$REFINE" "$IN/c.pcd" "$OUT/o.pcd" -reference "$IN/d.pcd"
    refused "directory" "$ERROR" "$IN/d.pcd" "$IN/c.pcd"
    refused "directory" "$PIPELINE" "$IN/d.pcd" "$OUT/o.pcd"
    if [ -x "$VIEW" ]; then
      refused "directory" "$VIEW" "$IN/d.ppss"
      refused "directory" "$VIEW" "$IN/d.pcd"
    fi
    # A directory as the output.
    mkdir -p "$WORK/dirs/o.pcd"
    refused "directory" "$SMOOTH" "$IN/c.pcd" "$WORK/dirs/o.pcd"
    ;;
  special_files)
    # Endless and blocking files: a device and a FIFO, named as inputs; refused, never read.
    ln -s /dev/zero "$IN/zero.ppss"
    ln -s /dev/zero "$IN/zero.pcd"
    mkfifo "$IN/fifo.ppss" "$IN/fifo.ply"
    refused "not a regular file" "$DECODE" /dev/zero "$OUT/o.pcd"
    refused "not a regular file" "$DECODE" "$IN/zero.ppss" "$OUT/o.pcd"
    refused "not a regular file" "$INFO" "$IN/zero.ppss"
    refused "not a regular file" "$INFO" "$IN/fifo.ppss"
    refused "not a regular file" "$STREAM_DEMO" "$IN/zero.ppss"
    refused "not a regular file" "$STREAM_DEMO" "$IN/fifo.ppss"
    refused "not a regular file" "$DECODE" "$IN/fifo.ppss" "$OUT/o.pcd"
    refused "not a regular file" "$SMOOTH" "$IN/zero.pcd" "$OUT/o.pcd"
    refused "not a regular file" "$ENCODE" "$IN/fifo.ply" "$OUT/o.ppss"
    refused "not a regular file" "$PIPELINE" "$IN/zero.pcd" "$OUT/o.pcd"
    # Empty files and a stream cut inside its header.
    : >"$IN/empty.ppss"
    : >"$IN/empty.pcd"
    : >"$IN/empty.ply"
    make_stream
    head -c 20 "$IN/s.ppss" >"$IN/cut.ppss"
    refused "." "$INFO" "$IN/empty.ppss"
    refused "." "$DECODE" "$IN/empty.ppss" "$OUT/o.pcd"
    refused "." "$DECODE" "$IN/cut.ppss" "$OUT/o.pcd"
    refused "." "$INFO" "$IN/cut.ppss"
    refused "." "$STREAM_DEMO" "$IN/empty.ppss"
    refused "." "$STREAM_DEMO" "$IN/cut.ppss"
    refused "no PCD header" "$SMOOTH" "$IN/empty.pcd" "$OUT/o.pcd"
    refused "no PLY header" "$SMOOTH" "$IN/empty.ply" "$OUT/o.pcd"
    ;;
  header_promises)
    # Headers that declare far more points than the file holds, under a 4 GB address-space limit.
    "$PYTHON" - "$IN" <<'EOF'
import struct, sys
d = sys.argv[1]
rows = ''.join('%g %g %g\n' % (i, i * 0.5, 1) for i in range(50))
open(d + '/big_ascii.ply', 'w').write('ply\nformat ascii 1.0\nelement vertex 2000000000\nproperty float x\n'
                                      'property float y\nproperty float z\nend_header\n' + rows)
open(d + '/big_binary.ply', 'wb').write(b'ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\n'
    b'property float x\nproperty float y\nproperty float z\nend_header\n' + struct.pack('<150f', *range(150)))
open(d + '/faces.ply', 'wb').write(b'ply\nformat binary_little_endian 1.0\nelement vertex 50\n'
    b'property float x\nproperty float y\nproperty float z\nelement face 900000000\n'
    b'property list uchar int vertex_indices\nend_header\n' + struct.pack('<150f', *range(150)))
head = 'VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA %s\n'
open(d + '/big_ascii.pcd', 'w').write(head % (2000000000, 2000000000, 'ascii') + rows)
open(d + '/big_binary.pcd', 'wb').write((head % (2000000000, 2000000000, 'binary')).encode() + struct.pack('<150f', *range(150)))
open(d + '/big_compressed.pcd', 'wb').write((head % (2000000000, 2000000000, 'binary_compressed')).encode() +
                                            struct.pack('<II', 100, 24000000000 % 2**32) + b'\0' * 100)
open(d + '/wide.pcd', 'wb').write((head % (100000, 100000, 'binary')).replace('WIDTH 100000\nHEIGHT 1', 'WIDTH 100000\nHEIGHT 100000').encode() + b'\0' * 600)
EOF
    # The limit: ulimit -v for plain tools. An AddressSanitizer build's tool (scripts/run_sanitizers.sh)
    # cannot start under one (its shadow memory alone reserves terabytes of address space): there
    # ASan's own limit on any one allocation, past which the tool aborts, which fails the case.
    if ldd "$SMOOTH" 2>/dev/null | grep -q libasan; then
      export ASAN_OPTIONS="${ASAN_OPTIONS:+${ASAN_OPTIONS}:}max_allocation_size_mb=4000"
    else
      ulimit -v 4000000
    fi
    for f in big_ascii.ply big_binary.ply faces.ply big_ascii.pcd big_binary.pcd big_compressed.pcd wide.pcd; do
      refused "declares|cut short" "$SMOOTH" "$IN/$f" "$OUT/o.pcd"
    done
    refused "declares" "$ENCODE" "$IN/big_ascii.ply" "$OUT/o.ppss"
    refused "declares" "$ERROR" "$IN/big_binary.pcd" "$IN/c.pcd"
    refused "declares" "$ERROR" "$IN/c.pcd" "$IN/c.pcd" -mesh "$IN/faces.ply"
    refused "declares" "$PIPELINE" "$IN/big_binary.pcd" "$OUT/o.pcd"
    if [ -x "$VIEW" ]; then refused "declares" "$VIEW" "$IN/big_ascii.ply"; fi
    ;;
  gains_overflow)
    make_stream
    for g in 1e39 1e38 -1e4 1001; do
      refused "gains.*limit" "$DECODE" "$IN/s.ppss" "$OUT/o.pcd" -gains "1,$g"
      refused "gains.*limit" "$FILTER" "$IN/s.ppss" "$OUT/o.pcd" -gains "$g"
      refused "gains.*limit" "$REFINE" "$IN/c.pcd" "$OUT/o.pcd" -gains "$g"
    done
    refused "finite" "$DECODE" "$IN/s.ppss" "$OUT/o.pcd" -gains "1,inf"
    # The largest gain allowed gives finite points.
    run_limited "$DECODE" "$IN/s.ppss" "$OUT/o.pcd" -gains 1000,1000,1000
    expect_success
    ;;
  levels_budget)
    # Options in range whose output cannot fit: refused before the work, with the largest that fits.
    refused "-levels 16: about .* points.*-levels [0-9]+ or fewer" "$ENCODE" "$DATA/fandisk.pcd" "$OUT/o.ppss" -levels 16 -schedule uniform
    refused "-levels 16: .*or fewer" "$ENCODE" "$DATA/fandisk.pcd" "$OUT/o.ppss" -levels 16 -kernel gaussian
    refused "-levels 12: .*or fewer" "$REFINE" "$DATA/bunny_small.pcd" "$OUT/o.pcd" -levels 12
    # A -rho below the default makes every level denser: counted in the same estimate (the library's).
    refused "-levels 3 with -rho 1e-07: about .* points.*or a larger -rho" "$REFINE" "$DATA/bunny_small.pcd" "$OUT/o.pcd" -rho 1e-7
    refused "-levels 12: .*or fewer" "$FILTER" "$DATA/fandisk.pcd" "$OUT/o.pcd" -levels 12 -gains 1
    grid_points 60 | write_pcd "$IN/g60.pcd"
    run_limited "$ENCODE" "$IN/g60.pcd" "$IN/g60.ppss"
    expect_success
    refused "-adaptive 8: .*-adaptive [0-9] or fewer" "$DECODE" "$IN/g60.ppss" "$OUT/o.pcd" -adaptive 8
    # The local schedule stops at the cloud's own density: -levels 16 is only a cap, and fits.
    run_limited "$ENCODE" "$IN/c.pcd" "$OUT/o.ppss" -levels 16
    expect_success
    ;;
  same_file)
    # An output that is an input (by name, by another name, by a hard link) is refused; the input stays.
    cp "$IN/c.pcd" "$WORK/keep.pcd"
    ln "$IN/c.pcd" "$IN/hard.ppss"
    ln "$IN/c.pcd" "$IN/hard.pcd"
    refused "is also the input" "$SMOOTH" "$IN/c.pcd" "$IN/c.pcd"
    refused "is also the input" "$SMOOTH" "$IN/c.pcd" "$IN/../in/c.pcd"
    refused "is also the input" "$BASE" "$IN/c.pcd" "$IN/hard.pcd"
    refused "is also the input" "$REFINE" "$IN/c.pcd" "$IN/c.pcd"
    refused "is also the input" "$REFINE" "$DATA/bunny_small.pcd" "$IN/c.pcd" -reference "$IN/c.pcd"
    refused "is also the input" "$ENCODE" "$IN/c.pcd" "$IN/hard.ppss"
    refused "is also the input" "$FILTER" "$IN/c.pcd" "$IN/c.pcd" -gains 1
    refused "is also the input" "$PIPELINE" "$IN/c.pcd" "$IN/c.pcd"
    refused "two outputs" "$REFINE" "$IN/c.pcd" "$OUT/o.ply" -displacement_colors "$OUT/o.ply"
    cmp "$IN/c.pcd" "$WORK/keep.pcd" || fail "an input was changed"
    ;;
  full_disk)
    # Writes past a file-size limit (ulimit -f, SIGXFSZ ignored: write() fails with EFBIG, as on a
    # full disk): exit 1, the old output kept, no temporary left, nothing reported as written.
    mkdir -p "$WORK/keep"
    for ext in pcd ply; do
      echo "old" >"$WORK/keep/o.$ext"
      ( trap '' XFSZ; ulimit -f 20; run_limited "$SMOOTH" "$DATA/bunny.pcd" "$WORK/keep/o.$ext"; echo "$RC" >"$WORK/rc" )
      [ "$(cat "$WORK/rc")" -eq 1 ] || fail "expected exit status 1 on a full disk (.$ext), got $(cat "$WORK/rc")"
      grep -q "cannot write" "$LOG/stderr" || fail "no clear message on a full disk (.$ext)"
      grep -q "Wrote" "$LOG/stderr" && fail "reported as written on a full disk (.$ext)"
      [ "$(cat "$WORK/keep/o.$ext")" = "old" ] || fail "the old .$ext output was replaced"
    done
    echo "old" >"$WORK/keep/o.ppss"
    ( trap '' XFSZ; ulimit -f 2; run_limited "$ENCODE" "$DATA/bunny.pcd" "$WORK/keep/o.ppss"; echo "$RC" >"$WORK/rc" )
    [ "$(cat "$WORK/rc")" -eq 1 ] || fail "expected exit status 1 on a full disk (.ppss)"
    [ "$(cat "$WORK/keep/o.ppss")" = "old" ] || fail "the old .ppss output was replaced"
    left=$(ls -A "$WORK/keep" | grep -v '^o\.' || true)
    [ -z "$left" ] || fail "temporary files left behind: $left"
    ;;
  double_fields)
    # x y z stored as double (PCD binary, PCD ascii, PLY binary) read as the float cloud is: the same
    # result as from the float file (values exactly representable in float).
    "$PYTHON" - "$IN" <<'EOF'
import struct, sys
d = sys.argv[1]
pts = []
for j in range(30):
    for i in range(30):
        x, y = -1 + 2 * i / 29, -1 + 2 * j / 29
        pts.append(tuple(struct.unpack('<3f', struct.pack('<3f', x, y, 0.3 * (x * x + y * y)))))
n = len(pts)
def pcd(size, typ, kind):
    return ('VERSION 0.7\nFIELDS x y z\nSIZE %d %d %d\nTYPE %s %s %s\nCOUNT 1 1 1\nWIDTH %d\nHEIGHT 1\n'
            'VIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA %s\n' % (size, size, size, typ, typ, typ, n, n, kind)).encode()
open(d + '/float.pcd', 'wb').write(pcd(4, 'F', 'binary') + b''.join(struct.pack('<3f', *p) for p in pts))
open(d + '/double.pcd', 'wb').write(pcd(8, 'F', 'binary') + b''.join(struct.pack('<3d', *p) for p in pts))
open(d + '/double_ascii.pcd', 'wb').write(pcd(8, 'F', 'ascii') + ''.join('%.17g %.17g %.17g\n' % p for p in pts).encode())
open(d + '/double.ply', 'wb').write(('ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty double x\n'
    'property double y\nproperty double z\nend_header\n' % n).encode() + b''.join(struct.pack('<3d', *p) for p in pts))
open(d + '/huge_double.pcd', 'wb').write(pcd(8, 'F', 'binary') + b''.join(struct.pack('<3d', p[0] * 1e300, p[1], p[2]) for p in pts))
EOF
    run_limited "$BASE" "$IN/float.pcd" "$OUT/float.pcd" -seed 1
    expect_success
    for f in double.pcd double_ascii.pcd double.ply; do
      run_limited "$BASE" "$IN/$f" "$OUT/$f.pcd" -seed 1
      expect_success
      cmp "$OUT/float.pcd" "$OUT/$f.pcd" || fail "$f: a different result from the float cloud"
    done
    rm -f "$OUT"/*
    refused "float range" "$SMOOTH" "$IN/huge_double.pcd" "$OUT/o.pcd"
    ;;
  huge_coordinates)
    # Coordinates near the float limit, and clouds without a usable point.
    grid_points 30 | awk '{ printf "%g %g %g\n", $1 * 1e37, $2 * 1e37, $3 * 1e37 }' | write_pcd "$IN/e37.pcd"
    grid_points 30 | awk '{ printf "%g %g %g\n", $1 + 1e16, $2, $3 }' | write_pcd "$IN/far.pcd"
    printf 'nan nan nan\nnan 1 2\ninf 0 0\n' | write_pcd "$IN/nan.pcd"
    refused "limit" "$ENCODE" "$IN/e37.pcd" "$OUT/o.ppss"
    refused "limit" "$SMOOTH" "$IN/e37.pcd" "$OUT/o.pcd"
    refused "limit" "$REFINE" "$IN/far.pcd" "$OUT/o.pcd"
    refused "limit" "$ERROR" "$IN/e37.pcd" "$IN/c.pcd"
    refused "no finite points" "$ENCODE" "$IN/nan.pcd" "$OUT/o.ppss"
    refused "no finite points" "$BASE" "$IN/nan.pcd" "$OUT/o.pcd"
    ;;
  unusual_cloud)
    # Two copies of a small model 1000 units apart: the default error bound (a fraction of the huge
    # diagonal) is coarser than the model. The base grid follows the parts (docs/DESIGN.md 5.1), so
    # it encodes with defaults, and the decode holds most of both copies' points.
    "$PYTHON" - "$DATA/bunny_small.pcd" "$IN/two.pcd" <<'EOF'
import os, sys
sys.path.insert(0, os.environ['PCD_TOOL_DIR'])
from pcd_tool import load_pcd
names, records = load_pcd(sys.argv[1])
pts = [r[:3] for r in records]
pts += [(x + 1000, y, z) for x, y, z in pts]
with open(sys.argv[2], 'w') as f:
    f.write('VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH %d\nHEIGHT 1\n'
            'VIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA ascii\n' % (len(pts), len(pts)))
    f.writelines('%.7g %.7g %.7g\n' % p for p in pts)
EOF
    run_limited "$ENCODE" "$IN/two.pcd" "$OUT/o.ppss"
    expect_success
    points=$(grep -oE "output_points=[0-9]+" "$LOG/stdout" | cut -d= -f2)
    [ -n "$points" ] && [ "$points" -ge 635 ] || fail "two far copies (794 points) decode to ${points:-no} points"
    ;;
  argument_mistakes)
    make_stream
    refused "-gains needs a value.*-level" "$DECODE" "$IN/s.ppss" "$OUT/o.pcd" -gains -level 2
    refused "-error is given twice" "$ENCODE" "$IN/c.pcd" "$OUT/o.ppss" -error 1e-3 -error 1e-4
    refused "-plane_normals is given twice" "$DECODE" "$IN/s.ppss" "$OUT/o.pcd" -plane_normals -plane_normals
    refused "-width needs a value" "$SMOOTH" "$IN/c.pcd" "$OUT/o.pcd" -width
    refused "-reference needs a value.*-levels" "$REFINE" "$IN/c.pcd" "$OUT/o.pcd" -reference -levels 2
    refused "Unknown option -frobnicate" "$BASE" "$IN/c.pcd" "$OUT/o.pcd" -frobnicate 3
    refused "-threads" "$SMOOTH" "$IN/c.pcd" "$OUT/o.pcd" -threads -1
    refused "-threads" "$SMOOTH" "$IN/c.pcd" "$OUT/o.pcd" -threads nan
    # One thread limit, the library's (pcl_ppss/common/thread_count.h), with one message: beyond it OpenMP's
    # thread creation fails (libgomp aborts the process).
    for t in 1000 257 1000000 99999999999999999999; do
      refused "^-threads: expected a thread count in \\[0, 256\\] \\(0: one per core\\), got |^-threads $t: expected an integer" \
        "$SMOOTH" "$IN/c.pcd" "$OUT/o.pcd" -threads "$t"
    done
    refused "^-threads: expected a thread count in \\[0, 256\\]" "$ENCODE" "$IN/c.pcd" "$OUT/o.ppss" -threads 1000
    refused "^-threads: expected a thread count in \\[0, 256\\]" "$DECODE" "$IN/s.ppss" "$OUT/o.pcd" -threads 1000
    refused "^-threads: expected a thread count in \\[0, 256\\]" "$REFINE" "$IN/c.pcd" "$OUT/o.pcd" -threads 1000
    refused "^-threads: expected a thread count in \\[0, 256\\]" "$BASE" "$IN/c.pcd" "$OUT/o.pcd" -threads 1000
    run_limited "$SMOOTH" "$IN/c.pcd" "$OUT/o.pcd" -threads 256
    expect_success
    rm -f "$OUT/o.pcd"
    refused "-error" "$ENCODE" "$IN/c.pcd" "$OUT/o.ppss" -error nan
    refused "-error" "$ENCODE" "$IN/c.pcd" "$OUT/o.ppss" -error -inf
    refused "-width" "$REFINE" "$IN/c.pcd" "$OUT/o.pcd" -width inf
    # One level limit, the stream format's, for -level and STREAM.ppss@k.
    refused "-level 99.*\\[0, 16\\]" "$DECODE" "$IN/s.ppss" "$OUT/o.pcd" -level 99
    refused "-level 17" "$FILTER" "$IN/s.ppss" "$OUT/o.pcd" -level 17 -gains 1
    if [ -x "$VIEW" ]; then
      refused "level 0\\.\\.16" "$VIEW" "$IN/s.ppss@99"
      refused "level 0\\.\\.16" "$VIEW" "$IN/s.ppss@17"
    fi
    ;;
  partial_results)
    # An output that cannot be written is refused before any work, and nothing else is written.
    touch "$WORK/plain"
    refused "not a directory" "$REFINE" "$IN/c.pcd" "$OUT/o.pcd" -save_levels /nonexistent/x
    refused "not a directory" "$REFINE" "$IN/c.pcd" "$OUT/o.pcd" -displacement_colors /nonexistent/c.ply
    refused "not a directory" "$SMOOTH" "$IN/c.pcd" "$WORK/plain/o.pcd"
    refused "not a directory" "$ENCODE" "$IN/c.pcd" /nonexistent/o.ppss
    refused "not a directory" "$DECODE" "$IN/c.pcd" /nonexistent/o.pcd
    refused "not a directory" "$PIPELINE" "$IN/c.pcd" /nonexistent/o.pcd
    if [ -x "$VIEW" ]; then refused "not a directory" "$VIEW" "$IN/c.pcd" -screenshot /nonexistent/v.png; fi
    if [ "$(id -u)" -ne 0 ]; then
      mkdir "$WORK/locked" && chmod 0555 "$WORK/locked"
      refused "not writable" "$SMOOTH" "$IN/c.pcd" "$WORK/locked/o.pcd"
    fi
    # All outputs or none: with every output writable, all are written.
    run_limited "$REFINE" "$IN/c.pcd" "$OUT/o.pcd" -levels 1 -save_levels "$OUT/x" -displacement_colors "$OUT/c.ply"
    expect_success
    for f in o.pcd x_level0.pcd x_level1.pcd c.ply; do [ -s "$OUT/$f" ] || fail "$f was not written"; done
    ;;
  pipeline_example)
    : >"$IN/zero.pcd"
    head -c 4096 /dev/urandom >"$IN/random.pcd"
    mkdir -p "$IN/dir.pcd"
    refused "no PCD header" "$PIPELINE" "$IN/zero.pcd" "$OUT/o.pcd"
    refused "no PCD header" "$PIPELINE" "$IN/random.pcd" "$OUT/o.pcd"
    refused "directory" "$PIPELINE" "$IN/dir.pcd" "$OUT/o.pcd"
    refused "voxel_size -1" "$PIPELINE" "$IN/c.pcd" "$OUT/o.pcd" -1
    refused "voxel_size abc" "$PIPELINE" "$IN/c.pcd" "$OUT/o.pcd" abc
    refused "voxel_size nan" "$PIPELINE" "$IN/c.pcd" "$OUT/o.pcd" nan
    ;;
  noise_progress)
    # A cloud of pure noise is slow to encode; the encoder says it is working at least every interval
    # (5 ms here, so that even a fast machine, 0.5 s for this cloud on 2 cores, prints many lines).
    awk 'BEGIN { srand(7); for (i = 0; i < 8000; ++i) printf "%.6f %.6f %.6f\n", rand(), rand(), rand() }' |
      write_pcd "$IN/noise.pcd"
    PCL_PPSS_PROGRESS_SECONDS=0.005 run_limited "$ENCODE" "$IN/noise.pcd" "$OUT/o.ppss"
    expect_success
    lines=$(grep -cE '^ppss_encode: [0-9]+% after [0-9]+ s$' "$LOG/stderr")
    [ "$lines" -ge 3 ] || fail "expected progress lines on stderr, got $lines"
    ;;
  *)
    fail "unknown case $CASE"
    ;;
esac
echo "PASS: $CASE"
