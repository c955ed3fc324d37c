#!/bin/bash
# SPDX-License-Identifier: BSD-3-Clause
# Command-line behaviour of the codec tools: ppss_encode IN OUT.ppss [-error e] [-base_error e]
# [-levels L] [-base_width h] [-rho r] [-order m] [-contexts neighbourhood|level] [-threads n],
# ppss_decode IN.ppss OUT [-level k] [-threads n] and ppss_info IN.ppss.
# The binary PCD outputs and the .ppss streams are read (and cut or damaged) with Debian's python3
# (struct only). Layout of a stream: a header (its size a little-endian u32 at byte 8, its last
# 4 bytes a CRC-32), then chunks of tag (1 byte: 'B' for the base set, 'L' for a level), payload
# length (u32), CRC-32 (u32) and payload.
# Usage: ppss_codec_cases.sh CASE PPSS_ENCODE PPSS_DECODE PPSS_INFO DATA_DIR
CASE=$1
ENCODE=$2
DECODE=$3
INFO=$4
DATA=$5
source "$(dirname "$0")/tool_test_lib.sh"

PYTHON=/usr/bin/python3
[ -x "$PYTHON" ] || fail "$PYTHON is missing (Debian package python3)"
PY_HELPER="$WORK/codec.py"

# Each command prints one line of key=value pairs (see value); a few write a file.
cat >"$WORK/codec.py" <<'EOF'
import math, os, struct, sys

sys.path.insert(0, os.environ['PCD_TOOL_DIR'])  # tests/tools: pcd_tool.py
from pcd_tool import die, emit, load_pcd, column, xyz_prefix

def pcd(path, step='0'):
    """Summary of a decoded cloud; with STEP > 0, whether every displacement is a multiple of it."""
    names, records = load_pcd(path)
    out = [('points', len(records)), ('fields', ','.join(names))]
    if 'level' in names and 'displacement' in names:
        levels = column(names, records, 'level')
        shifts = column(names, records, 'displacement')
        integral = all(l == int(l) and l >= 0 for l in levels)
        out.append(('levels_integral', int(integral)))
        out.append(('levels_ordered', int(bool(levels) and levels[0] == 0 and
                                          all(a <= b for a, b in zip(levels, levels[1:])))))
        if integral and levels:
            top = int(max(levels))
            out.append(('max_level', top))
            out.append(('level_counts', ','.join(str(levels.count(k)) for k in range(top + 1))))
        out.append(('base_displacement_nonzero', sum(1 for l, d in zip(levels, shifts) if l == 0 and d != 0)))
        out.append(('displacement_nonzero', sum(1 for d in shifts if d != 0)))
        step = float(step)
        if step > 0:
            off = max((abs(d / step - round(d / step)) for d in shifts), default=0.0)
            out.append(('displacement_quantized', int(off < 1e-3)))
    if 'curvature' in names:
        out.append(('curvature_nonzero', sum(1 for c in column(names, records, 'curvature') if c != 0)))
    if all(n in names for n in ('normal_x', 'normal_y', 'normal_z')):
        normals = zip(*(column(names, records, n) for n in ('normal_x', 'normal_y', 'normal_z')))
        out.append(('normals_unit', int(all(abs(math.sqrt(x * x + y * y + z * z) - 1) < 1e-4 for x, y, z in normals))))
    out.append(('finite', int(all(math.isfinite(v) for r in records for v in r))))
    emit(out)

def diagonal(path):
    """Diagonal of the bounding box of the finite points, from float32 corners as the tools do."""
    names, records = load_pcd(path)
    xyz = [p for p in zip(*(column(names, records, c) for c in 'xyz')) if all(map(math.isfinite, p))]
    lo = [min(p[k] for p in xyz) for k in range(3)]
    hi = [max(p[k] for p in xyz) for k in range(3)]
    emit([('points', len(xyz)), ('diagonal', '%.17g' % math.sqrt(sum((h - l) ** 2 for l, h in zip(lo, hi))))])

def base_distance(decoded, reference):
    """Largest distance from a level-0 point of DECODED to the nearest point of REFERENCE."""
    nd, rd = load_pcd(decoded)
    nr, rr = load_pcd(reference)
    levels = column(nd, rd, 'level')
    base = [p for p, l in zip(zip(*(column(nd, rd, c) for c in 'xyz')), levels) if l == 0]
    ref = [p for p in zip(*(column(nr, rr, c) for c in 'xyz')) if all(map(math.isfinite, p))]
    worst = 0.0
    for b in base:
        worst = max(worst, min((b[0] - r[0]) ** 2 + (b[1] - r[1]) ** 2 + (b[2] - r[2]) ** 2 for r in ref))
    emit([('base', len(base)), ('max_distance', '%.9g' % math.sqrt(worst))])

def layout(path):
    """Offsets of a stream's parts: header size, then each chunk's start, payload start and end."""
    blob = open(path, 'rb').read()
    if blob[:4] != b'PPSS' or len(blob) < 12:
        die(path + ' is not a ppss stream')
    header = struct.unpack_from('<I', blob, 8)[0]
    out, pos, levels = [('size', len(blob)), ('header', header)], header, []
    while pos + 9 <= len(blob):
        tag, length = blob[pos:pos + 1].decode('latin-1'), struct.unpack_from('<I', blob, pos + 1)[0]
        if tag == 'B':
            out += [('base_start', pos), ('base_payload', pos + 9), ('base_end', pos + 9 + length)]
        elif tag == 'S':
            out += [('spacing_start', pos), ('spacing_end', pos + 9 + length)]
        elif tag == 'L':
            levels.append((pos, pos + 9 + length))
        else:
            die('unknown chunk tag at %d' % pos)
        pos += 9 + length
    if pos != len(blob):
        die('%s: the chunks end at %d of %d bytes' % (path, pos, len(blob)))
    out.append(('levels', len(levels)))
    out.append(('level_starts', ','.join(str(s) for s, _ in levels) or '-'))
    out.append(('level_ends', ','.join(str(e) for _, e in levels) or '-'))
    emit(out)

def xor_byte(src, dst, offset, mask):
    """DST: SRC with its byte at OFFSET xor MASK."""
    blob = bytearray(open(src, 'rb').read())
    offset, mask = int(offset), int(mask, 0)
    before = blob[offset]
    blob[offset] ^= mask
    open(dst, 'wb').write(bytes(blob))
    emit([('offset', offset), ('before', before), ('after', blob[offset])])

def max_norm_cover(decoded, reference, bound):
    """Whether every point of REFERENCE has a point of DECODED within BOUND in every coordinate (a hash
    of DECODED's points in cells of 2 BOUND, the 27 around each point searched); the worst such
    distance over BOUND, and the decoded points' distinct levels."""
    bound = float(bound)
    names, records = load_pcd(decoded)
    xyz = [r[:3] for r in records]
    cells = {}
    for p in xyz:
        cells.setdefault(tuple(int(math.floor(c / (2 * bound))) for c in p), []).append(p)
    worst = 0.0
    for r in load_pcd(reference)[1]:
        key = [int(math.floor(c / (2 * bound))) for c in r[:3]]
        best = math.inf
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    for p in cells.get((key[0] + dx, key[1] + dy, key[2] + dz), ()):
                        best = min(best, max(abs(a - b) for a, b in zip(p, r[:3])))
        worst = max(worst, best)
    levels = sorted(set(column(names, records, 'level'))) if 'level' in names else []
    emit([('worst_over_bound', '%.6f' % (worst / bound)), ('levels', ','.join('%g' % l for l in levels) or '-')])

def set_u16(src, dst, offset, number):
    """DST: SRC with the little-endian u16 at OFFSET set to NUMBER."""
    blob = bytearray(open(src, 'rb').read())
    struct.pack_into('<H', blob, int(offset), int(number))
    open(dst, 'wb').write(bytes(blob))
    emit([('offset', offset), ('value', number)])

if __name__ == '__main__':
    commands = {'pcd': pcd, 'xyz_prefix': xyz_prefix, 'diagonal': diagonal, 'base_distance': base_distance,
                'layout': layout, 'xor_byte': xor_byte, 'set_u16': set_u16, 'max_norm_cover': max_norm_cover}
    commands[sys.argv[1]](*sys.argv[2:])
EOF

# same_number A B [TOLERANCE]: |A - B| <= TOLERANCE x max(|A|, |B|) (default 1e-6).
same_number ()
{
  awk -v a="$1" -v b="$2" -v t="${3:-1e-6}" 'BEGIN {
    d = a - b; if (d < 0) d = -d; m = (a < 0 ? -a : a); if ((b < 0 ? -b : b) > m) m = (b < 0 ? -b : b)
    exit !(d <= t * m)
  }'
}

# sum_list "a,b,c" [N]: the sum of the first N entries (all by default).
sum_list ()
{
  printf '%s\n' "$1" | tr ',' '\n' | awk -v n="${2:--1}" 'n < 0 || NR <= n { s += $1 } END { print s + 0 }'
}

# The message lines of a run: stdout and stderr without the "tool: NN%" progress lines and the
# "Loaded IN: ..." line of ppss_encode's report (a step that succeeded).
messages ()
{
  cat "$LOG/stdout" "$LOG/stderr" | grep -v -E '^ppss_(encode|decode): +[0-9]+%$|^Loaded ' | grep .
}

# expect_failure [REGEX]: a non-zero status that is not a crash, one message on stderr (see
# messages) matching the extended regex REGEX (case-insensitive), nothing on stdout and nothing
# left in out/.
expect_failure ()
{
  [ "$RC" -ne 0 ] || fail "expected a non-zero exit status, got 0"
  [ "$RC" -lt 128 ] || fail "the tool crashed (exit status $RC)"
  [ ! -s "$LOG/stdout" ] || fail "expected nothing on stdout"
  local lines
  lines=$(messages | grep -c .)
  [ "$lines" -eq 1 ] || fail "expected one message, got $lines lines of output"
  if [ $# -gt 0 ]; then
    grep -q -i -E -- "$1" "$LOG/stderr" || fail "the message does not match '$1'"
  fi
  local left
  left=$(LC_ALL=C ls -A "$OUT")
  [ -z "$left" ] || fail "output left behind after a failure: $left"
  echo "ok, rc=$RC: $(messages)" >&2
}

# expect_usage TOOL: the usage text (on stdout or stderr) names the tool and says "Usage".
expect_usage ()
{
  cat "$LOG/stdout" "$LOG/stderr" >"$LOG/all"
  grep -q 'Usage' "$LOG/all" || fail "no usage text"
  grep -q -- "$1" "$LOG/all" || fail "the usage text does not name $1"
}

# A small stream of bunny_small for the option cases, in in/ (outputs go to out/).
make_small_stream ()
{
  run "$ENCODE" "$DATA/bunny_small.pcd" "$IN/small.ppss" -levels 1
  expect_success
}

FIELDS='x,y,z,normal_x,normal_y,normal_z,curvature,level,displacement'

case "$CASE" in
  help)
    for tool in "$ENCODE" "$DECODE" "$INFO"; do
      name=$(basename "$tool")
      for flag in -h --help; do
        run "$tool" $flag
        expect_success
        expect_usage "$name"
      done
      case "$name" in
        ppss_encode) options="-error -base_error -levels -base_width -rho -order -contexts -threads" ;;
        ppss_decode) options="-level -threads" ;;
        *) options="IN.ppss" ;;
      esac
      for option in $options; do
        grep -q -- "$option" "$LOG/all" || fail "the help of $name does not mention $option"
      done
      # Without arguments: the usage, and a failure.
      run "$tool"
      [ "$RC" -eq 1 ] || fail "$name without arguments: expected exit status 1, got $RC"
      expect_usage "$name"
    done
    ;;
  missing_input)
    run "$ENCODE" "$IN/does_not_exist.pcd" "$OUT/out.ppss"
    expect_failure 'does_not_exist\.pcd'
    run "$DECODE" "$IN/does_not_exist.ppss" "$OUT/out.pcd"
    expect_failure 'does_not_exist\.ppss'
    run "$INFO" "$IN/does_not_exist.ppss"
    expect_failure 'does_not_exist\.ppss'
    # IN without OUT.
    run "$ENCODE" "$DATA/bunny_small.pcd"
    expect_failure 'output'
    make_small_stream
    run "$DECODE" "$IN/small.ppss"
    expect_failure 'output'
    ;;
  garbage_input)
    make_garbage "$IN/garbage.pcd"
    run "$ENCODE" "$IN/garbage.pcd" "$OUT/out.ppss"
    expect_failure 'garbage\.pcd'
    make_garbage "$IN/garbage.ply"
    run "$ENCODE" "$IN/garbage.ply" "$OUT/out.ppss"
    expect_failure 'garbage\.ply'
    # A file that is not a stream: a text file, a point cloud, an empty file.
    make_garbage "$IN/garbage.ppss"
    for file in "$IN/garbage.ppss" "$DATA/bunny_small.pcd"; do
      run "$DECODE" "$file" "$OUT/out.pcd"
      expect_failure 'not a ppss stream'
      run "$INFO" "$file"
      expect_failure 'not a ppss stream'
    done
    : >"$IN/empty.ppss"
    run "$DECODE" "$IN/empty.ppss" "$OUT/out.pcd"
    expect_failure 'truncated|not a ppss stream'
    run "$INFO" "$IN/empty.ppss"
    expect_failure 'truncated|not a ppss stream'
    ;;
  bad_output_extension)
    for name in out.pcd out.ply out.ppss.pcd out; do
      run "$ENCODE" "$DATA/bunny_small.pcd" "$OUT/$name"
      expect_failure '\.ppss'
    done
    make_small_stream
    for name in out.ppss out.xyz out; do
      run "$DECODE" "$IN/small.ppss" "$OUT/$name"
      expect_failure '\.pcd'
    done
    ;;
  bad_options)
    # Each of these would encode bunny_small if the value were accepted.
    for option in "-error 0" "-error abc" "-error -1e-4" "-levels -1" "-levels 17" "-levels 1.5" "-base_error -0.1" \
                  "-order 5" "-base_width 0" "-threads -1" "-contexts foo"; do
      flag=${option%% *}
      run "$ENCODE" "$DATA/bunny_small.pcd" "$OUT/out.ppss" $option
      expect_failure "(^| )$flag[ :]"
    done
    make_small_stream
    for option in "-level -2" "-level abc" "-level 17" "-threads x"; do
      flag=${option%% *}
      run "$DECODE" "$IN/small.ppss" "$OUT/out.pcd" $option
      expect_failure "(^| )$flag[ :]"
    done
    ;;
  missing_value)
    # A value option at the end of the line, without its value, is an error, not silently ignored.
    for flag in -error -base_error -levels -base_width -rho -order -threads; do
      run "$ENCODE" "$DATA/bunny_small.pcd" "$OUT/out.ppss" "$flag"
      expect_failure "(^| )$flag"
    done
    make_small_stream
    for flag in -level -threads; do
      run "$DECODE" "$IN/small.ppss" "$OUT/out.pcd" "$flag"
      expect_failure "(^| )$flag"
    done
    ;;
  missing_value_contexts)
    # The same for -contexts (a known bug, see CMakeLists.txt: it encodes with the default instead).
    run "$ENCODE" "$DATA/bunny_small.pcd" "$OUT/out.ppss" -contexts
    expect_failure '(^| )-contexts'
    ;;
  unknown_option)
    run "$ENCODE" "$DATA/bunny_small.pcd" "$OUT/out.ppss" -foo
    expect_failure 'unknown option -foo'
    # -level is ppss_decode's, -levels ppss_encode's.
    run "$ENCODE" "$DATA/bunny_small.pcd" "$OUT/out.ppss" -level 2
    expect_failure 'unknown option -level'
    make_small_stream
    run "$DECODE" "$IN/small.ppss" "$OUT/out.pcd" -levels 2
    expect_failure 'unknown option -levels'
    run "$DECODE" "$IN/small.ppss" "$OUT/out.pcd" -error 1e-3
    expect_failure 'unknown option -error'
    run "$INFO" "$IN/small.ppss" -foo
    [ "$RC" -eq 1 ] || fail "ppss_info with an extra argument: expected exit status 1, got $RC"
    expect_usage ppss_info
    ;;
  renamed_flags)
    expect_renamed ppss_encode -radius -base_width 0.03 "$ENCODE" "$DATA/bunny_small.pcd" "$OUT/b.ppss"
    ;;
  points_bound)
    # -bound points: format 7, every input point within e D of a decoded point in max norm (plus a
    # float's rounding), the decoded points at level levels + 1; -surface and a cut before the points
    # chunk decode the surface.
    encode "$DATA/fandisk.pcd" "$OUT/f.ppss" -bound points -error 1e-3
    e="$OUT/f.ppss.out"
    [ "$(key bound "$e")" = points ] || fail "bound=$(key bound "$e")"
    count=$(key points_count "$e")
    levels=$(key levels "$e")
    [ "$count" -gt 1000 ] && [ "$count" -le 6475 ] || fail "implausible points_count $count"
    run "$INFO" "$OUT/f.ppss"
    expect_success
    grep -q "format version 8" "$LOG/stdout" || fail "ppss_info does not say format version 8"
    grep -q -E "^  points +$count +$(key points_bytes "$e") " "$LOG/stdout" || fail "ppss_info's points row"
    grep -q -E "^  off the surface +$(key off_surface_points "$e") of IN's points" "$LOG/stdout" ||
      fail "ppss_info's off-surface line"
    decode "$OUT/f.ppss" "$OUT/f.pcd"
    d="$OUT/f.pcd.out"
    [ "$(key points_layer "$d")" = 1 ] || fail "the points were not decoded"
    [ "$(key points "$d")" = "$count" ] || fail "decoded $(key points "$d") points, ppss_encode said $count"
    py diagonal "$DATA/fandisk.pcd"
    bound=$(awk -v d="$(info diagonal)" 'BEGIN { printf "%.12g", 1e-3 * d }')
    py max_norm_cover "$OUT/f.pcd" "$DATA/fandisk.pcd" "$bound"
    awk -v w="$(info worst_over_bound)" 'BEGIN { exit !(w <= 1.0001) }' ||
      fail "an input point is $(info worst_over_bound) x e D from every decoded point"
    [ "$(info levels)" = "$((levels + 1))" ] || fail "the points' level field is $(info levels), not $((levels + 1))"
    decode "$OUT/f.ppss" "$OUT/s.pcd" -surface
    [ "$(key points_layer "$OUT/s.pcd.out")" = 0 ] || fail "-surface decoded the points"
    [ "$(key points "$OUT/s.pcd.out")" = "$(key output_points "$e")" ] || fail "-surface is not the surface"
    size=$(stat -c %s "$OUT/f.ppss")
    head -c $((size - $(key points_bytes "$e"))) "$OUT/f.ppss" >"$OUT/cut.ppss"
    decode "$OUT/cut.ppss" "$OUT/cut.pcd"
    [ "$(key truncated "$OUT/cut.pcd.out")" = 1 ] && [ "$(key points_layer "$OUT/cut.pcd.out")" = 0 ] ||
      fail "a stream cut before its points chunk should decode its surface, reported as cut short"
    mv "$OUT/f.ppss" "$WORK/f.ppss"
    rm -f "$OUT"/*
    run "$DECODE" "$WORK/f.ppss" "$OUT/g.pcd" -gains 1,0
    expect_failure 'level gains'
    run "$ENCODE" "$DATA/fandisk.pcd" "$OUT/bad.ppss" -bound nearest
    expect_failure '-bound'
    ;;
  depth_image)
    # An organized RGB-D frame with -bound points is coded as its depth image (ppss_encode and
    # ppss_info say so) and decodes to the points it announces; the bound itself is checked on every
    # point by tests/codec/test_points_stream.cpp (this file's reader has no binary_compressed PCD).
    encode "$DATA/rgbd_learn10.pcd" "$OUT/r.ppss" -bound points -error 3e-4 -geometry_only
    e="$OUT/r.ppss.out"
    [ "$(key points_coding "$e")" = image ] || fail "points_coding=$(key points_coding "$e"), not image"
    run "$INFO" "$OUT/r.ppss"
    expect_success
    grep -q "as its depth image" "$LOG/stdout" || fail "ppss_info does not say the points are a depth image"
    decode "$OUT/r.ppss" "$OUT/r.pcd"
    [ "$(key points "$OUT/r.pcd.out")" = "$(key points_count "$e")" ] || fail "decoded points != points_count"
    [ "$(key points_count "$e")" = 208763 ] || fail "the frame's 208763 finite points are all coded at 3e-4"
    ;;
  roundtrip)
    encode "$DATA/fandisk.pcd" "$OUT/f.ppss" -schedule uniform # the layout of format 2: header, base, levels
    e="$OUT/f.ppss.out"
    levels=$(key levels "$e")
    [ "$levels" = 3 ] || fail "-schedule uniform has 3 levels by default, the encoder reports $levels"
    size=$(stat -c %s "$OUT/f.ppss")
    [ "$(key bytes "$e")" = "$size" ] || fail "bytes=$(key bytes "$e"), the file has $size"
    [ "$(key input_points "$e")" = 6475 ] || fail "input_points should be fandisk's 6475"
    grep -q 'Loaded .*fandisk.pcd: 6475 points' "$LOG/stderr" || fail "the report does not say what was loaded"
    total=$(key output_points "$e")
    base=$(key base_points "$e")
    level_points=$(key level_points "$e")
    [ "$(sum_list "$level_points")" -eq $((total - base)) ] ||
      fail "level_points $level_points do not add up to output_points - base_points = $((total - base))"
    [ "$(( $(key header_bytes "$e") + $(key base_bytes "$e") + $(sum_list "$(key level_bytes "$e")") ))" = "$size" ] ||
      fail "header_bytes + base_bytes + level_bytes is not the file size $size"
    [ "$base" -gt 16 ] && [ "$base" -lt 6475 ] || fail "implausible base set of $base points"

    py layout "$OUT/f.ppss"
    [ "$(info header)" = "$(key header_bytes "$e")" ] || fail "the header size field disagrees with header_bytes"
    [ "$(info levels)" = "$levels" ] || fail "the stream holds $(info levels) level chunks, not $levels"

    run "$INFO" "$OUT/f.ppss"
    expect_success
    cp "$LOG/stdout" "$WORK/info.txt"
    grep -q -E "ppss stream, format version 2, $size bytes" "$WORK/info.txt" || fail "ppss_info's first line"
    grep -q -E "^  total: $total points in $size bytes" "$WORK/info.txt" ||
      fail "ppss_info's total line disagrees with the file ($size bytes) or ppss_encode ($total points)"
    grep -q -E "^  input points +6475$" "$WORK/info.txt" || fail "ppss_info's input points"
    grep -q -E "^  0 +$base +$(key base_bytes "$e") " "$WORK/info.txt" || fail "ppss_info's level 0 row"
    for k in $(seq 1 "$levels"); do
      n=$(printf '%s\n' "$level_points" | cut -d, -f"$k")
      grep -q -E "^  $k +$n +$(key level_bytes "$e" | cut -d, -f"$k") " "$WORK/info.txt" ||
        fail "ppss_info's row of level $k disagrees with ppss_encode"
    done
    grep -q 'cut short' "$WORK/info.txt" && fail "ppss_info calls a complete stream cut short"

    decode "$OUT/f.ppss" "$OUT/f.pcd"
    d="$OUT/f.pcd.out"
    [ "$(key levels_decoded "$d")" = "$levels" ] || fail "levels_decoded should be $levels"
    [ "$(key levels_in_stream "$d")" = "$levels" ] || fail "levels_in_stream should be $levels"
    [ "$(key truncated "$d")" = 0 ] || fail "a complete stream decoded as truncated"
    [ "$(key points "$d")" = "$total" ] || fail "points=$(key points "$d"), ppss_encode said $total"
    [ "$(key bytes_read "$d")" = "$size" ] || fail "bytes_read should be the file size $size"
    grep -q -i 'cut short' "$LOG/stderr" && fail "a complete stream reported as cut short"
    fields=$(head -c 2000 "$OUT/f.pcd" | grep -a '^FIELDS ' | tr ' ' '\n' | grep -v -x -e FIELDS -e _ | paste -s -d,)
    [ "$fields" = "$FIELDS" ] || fail "the PCD fields are $fields (padding aside), not $FIELDS"
    step=$(awk -v e="$(key error_bound_abs "$e")" 'BEGIN { printf "%.12g", 2 * e }')
    py pcd "$OUT/f.pcd" "$step"
    [ "$(info points)" = "$total" ] || fail "the PCD holds $(info points) points, ppss_encode said $total"
    [ "$(info fields)" = "$FIELDS" ] || fail "fields $(info fields)"
    [ "$(info finite)" = 1 ] || fail "non-finite values in the decoded cloud"
    [ "$(info levels_integral)" = 1 ] || fail "the levels are not whole numbers"
    [ "$(info levels_ordered)" = 1 ] || fail "the levels are not non-decreasing from level 0"
    [ "$(info max_level)" = "$levels" ] || fail "expected levels 0..$levels, the last is $(info max_level)"
    [ "$(info level_counts)" = "$base,$level_points" ] ||
      fail "per-level counts $(info level_counts), ppss_encode said $base,$level_points"
    [ "$(info base_displacement_nonzero)" = 0 ] || fail "base points with a displacement"
    [ "$(info displacement_nonzero)" -gt 0 ] || fail "no inserted point is displaced"
    [ "$(info displacement_quantized)" = 1 ] || fail "displacements that are not multiples of the step $step"
    left=$(LC_ALL=C ls -A "$OUT" | tr '\n' ' ')
    [ "$left" = "f.pcd f.pcd.out f.ppss f.ppss.out " ] || fail "stray files beside the outputs: $left"

    # The same as PLY.
    decode "$OUT/f.ppss" "$OUT/f.ply"
    head -c 2000 "$OUT/f.ply" | grep -a -q "^element vertex $total" || fail "the PLY does not hold $total vertices"
    for field in x y z nx ny nz curvature level displacement; do
      head -c 2000 "$OUT/f.ply" | grep -a -q "^property float $field" || fail "the PLY has no $field"
    done
    ;;
  deterministic)
    for threads in 1 2; do
      encode "$DATA/fandisk.pcd" "$OUT/t$threads.ppss" -threads "$threads"
    done
    cmp "$OUT/t1.ppss" "$OUT/t2.ppss" >&2 || fail "-threads 1 and -threads 2 encode different streams"
    for threads in 1 2; do
      decode "$OUT/t1.ppss" "$OUT/t$threads.pcd" -threads "$threads"
    done
    cmp "$OUT/t1.pcd" "$OUT/t2.pcd" >&2 || fail "-threads 1 and -threads 2 decode different clouds"
    py pcd "$OUT/t1.pcd"
    [ "$(info points)" = "$(key output_points "$OUT/t1.ppss.out")" ] || fail "the decoded count is not output_points"
    ;;
  level_prefix)
    encode "$DATA/fandisk.pcd" "$OUT/f.ppss" -schedule uniform
    e="$OUT/f.ppss.out"
    base=$(key base_points "$e")
    level_points=$(key level_points "$e")
    decode "$OUT/f.ppss" "$OUT/all.pcd"
    for k in 0 1; do
      decode "$OUT/f.ppss" "$OUT/l$k.pcd" -level "$k"
      n=$((base + $(sum_list "$level_points" "$k")))
      [ "$(key levels_decoded "$OUT/l$k.pcd.out")" = "$k" ] || fail "-level $k: levels_decoded is not $k"
      [ "$(key truncated "$OUT/l$k.pcd.out")" = 0 ] || fail "-level $k is not a truncated stream"
      [ "$(key points "$OUT/l$k.pcd.out")" = "$n" ] || fail "-level $k: points is not $n"
      py pcd "$OUT/l$k.pcd"
      [ "$(info points)" = "$n" ] || fail "-level $k: the PCD holds $(info points) points, not $n"
      [ "$(info max_level)" = "$k" ] || fail "-level $k: the last level is $(info max_level)"
      py xyz_prefix "$OUT/all.pcd" "$OUT/l$k.pcd"
      [ "$(info prefix)" = 1 ] || fail "the points of -level $k are not the first $n of the full decode"
    done
    # A -level beyond the stream's levels decodes all of them.
    decode "$OUT/f.ppss" "$OUT/l16.pcd" -level 16
    [ "$(key levels_decoded "$OUT/l16.pcd.out")" = 3 ] || fail "-level 16: levels_decoded is not 3"
    [ "$(key truncated "$OUT/l16.pcd.out")" = 0 ] || fail "-level 16 is not a truncated stream"
    cmp "$OUT/all.pcd" "$OUT/l16.pcd" >&2 || fail "-level 16 and the default differ"
    ;;
  plane_normals)
    # -plane_normals skips the final pass: the same points, the insertion planes' unit normals, no curvature.
    encode "$DATA/fandisk.pcd" "$OUT/f.ppss"
    decode "$OUT/f.ppss" "$OUT/full.pcd"
    decode "$OUT/f.ppss" "$OUT/plane.pcd" -plane_normals
    n=$(key points "$OUT/full.pcd.out")
    [ "$(key points "$OUT/plane.pcd.out")" = "$n" ] || fail "-plane_normals decodes another point count"
    py xyz_prefix "$OUT/full.pcd" "$OUT/plane.pcd"
    [ "$(info prefix)" = 1 ] || fail "-plane_normals moved the points"
    py pcd "$OUT/full.pcd"
    [ "$(info curvature_nonzero)" -gt 0 ] || fail "the full decode has no curvature"
    [ "$(info normals_unit)" = 1 ] || fail "the full decode's normals are not unit vectors"
    py pcd "$OUT/plane.pcd"
    [ "$(info curvature_nonzero)" = 0 ] || fail "-plane_normals wrote a curvature"
    [ "$(info normals_unit)" = 1 ] || fail "-plane_normals' normals are not unit vectors"
    cmp -s "$OUT/full.pcd" "$OUT/plane.pcd" && fail "-plane_normals wrote the full decode's normals"
    ;;
  truncated)
    # bunny_small: a small stream (its first level holds only a couple of points) that decodes fast.
    encode "$DATA/bunny_small.pcd" "$OUT/f.ppss" -levels 3 -schedule uniform
    mv "$OUT/f.ppss" "$OUT/f.ppss.out" "$IN/"
    e="$IN/f.ppss.out"
    base=$(key base_points "$e")
    level_points=$(key level_points "$e")
    py layout "$IN/f.ppss"
    header=$(info header)
    base_payload=$(info base_payload)
    base_end=$(info base_end)
    last_start=$(info level_starts | cut -d, -f3)
    second_end=$(info level_ends | cut -d, -f2)
    size=$(info size)
    [ "$second_end" = "$last_start" ] || fail "the level chunks are not contiguous"
    # cut_at BYTES: IN/f.ppss cut after BYTES bytes, as IN/cut_BYTES.ppss.
    cut_at () { head -c "$1" "$IN/f.ppss" >"$IN/cut_$1.ppss"; }

    # Inside the header (its signature, its fixed fields, one byte short of its end), right after
    # it, inside the base chunk's payload, one byte short of its end: an error (ppss_info's too).
    for bytes in 2 20 $((header - 1)) "$header" $((base_payload + 10)) $((base_end - 1)); do
      cut_at "$bytes"
      run "$DECODE" "$IN/cut_$bytes.ppss" "$OUT/out.pcd"
      expect_failure 'truncated'
    done
    for bytes in 20 $((base_end - 1)); do
      run "$INFO" "$IN/cut_$bytes.ppss"
      expect_failure 'truncated'
    done
    # Just after the base chunk, or inside the first level: the base set, with a warning.
    for bytes in "$base_end" $((base_end + 20)); do
      cut_at "$bytes"
      decode "$IN/cut_$bytes.ppss" "$OUT/b_$bytes.pcd"
      o="$OUT/b_$bytes.pcd.out"
      [ "$(key truncated "$o")" = 1 ] || fail "cut at $bytes: truncated is not 1"
      [ "$(key levels_decoded "$o")" = 0 ] || fail "cut at $bytes: levels_decoded is not 0"
      [ "$(key levels_in_stream "$o")" = 3 ] || fail "cut at $bytes: levels_in_stream is not 3"
      [ "$(key points "$o")" = "$base" ] || fail "cut at $bytes: points is not the $base base points"
      [ "$(key bytes_read "$o")" = "$base_end" ] || fail "cut at $bytes: bytes_read is not $base_end"
      grep -q -i 'cut short' "$LOG/stderr" || fail "cut at $bytes: no warning on stderr"
      py pcd "$OUT/b_$bytes.pcd"
      [ "$(info points)" = "$base" ] && [ "$(info max_level)" = 0 ] || fail "cut at $bytes: not the base set"
      run "$INFO" "$IN/cut_$bytes.ppss"
      expect_success
      grep -q 'cut short: 0 of its 3 levels are complete' "$LOG/stdout" || fail "ppss_info: cut at $bytes not reported"
      grep -q -E "^  total: $base points in $base_end bytes" "$LOG/stdout" || fail "ppss_info: cut at $bytes, total line"
    done
    # Inside the last level: levels 0..2.
    n=$((base + $(sum_list "$level_points" 2)))
    for bytes in $((last_start + 9 + 8)) $((size - 1)); do
      cut_at "$bytes"
      decode "$IN/cut_$bytes.ppss" "$OUT/l_$bytes.pcd"
      o="$OUT/l_$bytes.pcd.out"
      [ "$(key truncated "$o")" = 1 ] || fail "cut at $bytes: truncated is not 1"
      [ "$(key levels_decoded "$o")" = 2 ] || fail "cut at $bytes: levels_decoded is not 2"
      [ "$(key points "$o")" = "$n" ] || fail "cut at $bytes: points is not $n"
      [ "$(key bytes_read "$o")" = "$last_start" ] || fail "cut at $bytes: bytes_read is not $last_start"
      grep -q -i 'cut short' "$LOG/stderr" || fail "cut at $bytes: no warning on stderr"
      run "$INFO" "$IN/cut_$bytes.ppss"
      expect_success
      grep -q 'cut short: 2 of its 3 levels are complete' "$LOG/stdout" || fail "ppss_info: cut at $bytes not reported"
      grep -q -E "^  total: $n points in $last_start bytes" "$LOG/stdout" || fail "ppss_info: cut at $bytes, total line"
    done
    # What a cut stream decodes to is what -level asks of the whole one.
    decode "$IN/f.ppss" "$OUT/level2.pcd" -level 2
    cmp "$OUT/level2.pcd" "$OUT/l_$((size - 1)).pcd" >&2 || fail "the stream cut in level 3 and -level 2 differ"
    ;;
  corrupt)
    # bunny_small: a small stream (its first level holds only a couple of points) that decodes fast.
    encode "$DATA/bunny_small.pcd" "$OUT/f.ppss" -levels 3 -schedule uniform
    mv "$OUT/f.ppss" "$OUT/f.ppss.out" "$IN/"
    py layout "$IN/f.ppss"
    base_payload=$(info base_payload)
    base_end=$(info base_end)
    level2_start=$(info level_starts | cut -d, -f2)
    size=$(info size)
    header=$(info header)
    # A byte of the base payload (first, last), of a level's counts and of the last level's coded bytes.
    for offset in "$base_payload" $((base_end - 1)) $((level2_start + 9 + 2)) $((size - 1)); do
      py xor_byte "$IN/f.ppss" "$IN/bad_$offset.ppss" "$offset" 0x10
      run "$DECODE" "$IN/bad_$offset.ppss" "$OUT/out.pcd"
      expect_failure 'CRC'
    done
    for offset in "$base_payload" $((size - 1)); do
      run "$INFO" "$IN/bad_$offset.ppss"
      expect_failure 'CRC'
    done
    # A chunk's stored CRC itself.
    py xor_byte "$IN/f.ppss" "$IN/bad_crc.ppss" $((level2_start + 5)) 0x01
    run "$DECODE" "$IN/bad_crc.ppss" "$OUT/out.pcd"
    expect_failure 'CRC'
    # The header's fields (the point count, the schedule) and its CRC.
    for offset in 12 $((header - 12)) $((header - 1)); do
      py xor_byte "$IN/f.ppss" "$IN/hdr_$offset.ppss" "$offset" 0x04
      run "$DECODE" "$IN/hdr_$offset.ppss" "$OUT/out.pcd"
      expect_failure 'header'
    done
    run "$INFO" "$IN/hdr_12.ppss"
    expect_failure 'header'
    # The signature.
    py xor_byte "$IN/f.ppss" "$IN/magic.ppss" 1 0x20
    run "$DECODE" "$IN/magic.ppss" "$OUT/out.pcd"
    expect_failure 'not a ppss stream'
    # The format version, bytes 4-5.
    py set_u16 "$IN/f.ppss" "$IN/v8.ppss" 4 9
    run "$DECODE" "$IN/v8.ppss" "$OUT/out.pcd"
    expect_failure 'version 9'
    run "$INFO" "$IN/v8.ppss"
    expect_failure 'version 9'
    # A chunk tag.
    py xor_byte "$IN/f.ppss" "$IN/tag.ppss" "$level2_start" 0x01
    run "$DECODE" "$IN/tag.ppss" "$OUT/out.pcd"
    expect_failure 'level 2'
    # The untouched stream still decodes (the damage above was what failed).
    decode "$IN/f.ppss" "$OUT/good.pcd"
    ;;
  error_bound)
    encode "$DATA/fandisk.pcd" "$OUT/e4.ppss" -error 1e-4
    encode "$DATA/fandisk.pcd" "$OUT/e3.ppss" -error 1e-3
    fine=$(key bytes "$OUT/e4.ppss.out")
    coarse=$(key bytes "$OUT/e3.ppss.out")
    less_than "$coarse" "$fine" || fail "-error 1e-3 gives $coarse bytes, not fewer than the $fine of -error 1e-4"
    less_than "$(key mean_bits_per_displacement "$OUT/e3.ppss.out")" "$(key mean_bits_per_displacement "$OUT/e4.ppss.out")" ||
      fail "-error 1e-3 does not take fewer bits per displacement than -error 1e-4"
    py diagonal "$DATA/fandisk.pcd"
    diag=$(info diagonal)
    for e in 1e-3 1e-4; do
      o="$OUT/e${e#1e-}.ppss.out"
      expected=$(awk -v e="$e" -v d="$diag" 'BEGIN { printf "%.12g", e * d }')
      same_number "$(key error_bound "$o")" "$e" || fail "-error $e: error_bound=$(key error_bound "$o")"
      same_number "$(key error_bound_abs "$o")" "$expected" ||
        fail "-error $e: error_bound_abs=$(key error_bound_abs "$o"), $e x D = $expected (D = $diag)"
      # Without -base_error the base set has the same bound.
      same_number "$(key base_error_abs "$o")" "$expected" ||
        fail "-error $e: base_error_abs=$(key base_error_abs "$o"), expected $expected"
    done
    run "$INFO" "$OUT/e3.ppss"
    expect_success
    shown=$(grep -o 'diagonal D = [^ ]*' "$LOG/stdout" | awk '{ print $4 }')
    [ -n "$shown" ] && same_number "$shown" "$diag" 1e-5 || fail "ppss_info's diagonal '$shown' is not D = $diag"
    grep -q -E 'error bound +0\.001 x D' "$LOG/stdout" || fail "ppss_info does not show the error bound 0.001"
    # -base_error on its own: a coarser base set, its bound in base_error_abs; every decoded base
    # point within it of an input point (the base set is a quantized subset of the input).
    encode "$DATA/fandisk.pcd" "$OUT/b2.ppss" -error 1e-3 -base_error 1e-2 -levels 0
    o="$OUT/b2.ppss.out"
    expected=$(awk -v d="$diag" 'BEGIN { printf "%.12g", 1e-2 * d }')
    same_number "$(key base_error_abs "$o")" "$expected" || fail "-base_error 1e-2: base_error_abs is not $expected"
    same_number "$(key error_bound_abs "$o")" "$(key error_bound_abs "$OUT/e3.ppss.out")" ||
      fail "-base_error changed error_bound_abs"
    less_than "$(key base_bytes "$o")" "$(key base_bytes "$OUT/e3.ppss.out")" ||
      fail "-base_error 1e-2 does not code the base set in fewer bytes than 1e-3"
    [ "$(key levels "$o")" = 0 ] && [ "$(key output_points "$o")" = "$(key base_points "$o")" ] ||
      fail "-levels 0 should give the base set only"
    decode "$OUT/b2.ppss" "$OUT/b2.pcd"
    py base_distance "$OUT/b2.pcd" "$DATA/fandisk.pcd"
    [ "$(info base)" = "$(key base_points "$o")" ] || fail "the decoded base set is not base_points"
    limit=$(awk -v b="$(key base_error_abs "$o")" -v d="$diag" 'BEGIN { printf "%.12g", b + 1e-6 * d }')
    less_than "$(info max_distance)" "$limit" ||
      fail "a decoded base point is $(info max_distance) from the input, more than base_error_abs $(key base_error_abs "$o")"
    ;;
  atomic_output)
    mkdir -p "$WORK/keep"
    make_garbage "$IN/garbage.pcd"
    printf 'nan nan nan\n' | write_pcd "$IN/all_nan.pcd"
    # No such directory: nothing created.
    run "$ENCODE" "$DATA/bunny_small.pcd" "$OUT/no_such_dir/out.ppss"
    expect_failure 'no_such_dir/out\.ppss'
    make_small_stream
    run "$DECODE" "$IN/small.ppss" "$OUT/no_such_dir/out.pcd"
    expect_failure 'no_such_dir/out\.pcd'
    # OUT is a directory: the temporary file is written, the rename fails; it must not be left.
    mkdir "$WORK/keep/dir.ppss" "$WORK/keep/dir.pcd"
    run "$ENCODE" "$DATA/bunny_small.pcd" "$WORK/keep/dir.ppss"
    [ "$RC" -eq 1 ] || fail "encoding onto a directory: expected exit status 1, got $RC"
    grep -q 'dir\.ppss' "$LOG/stderr" || fail "the message does not name the output"
    run "$DECODE" "$IN/small.ppss" "$WORK/keep/dir.pcd"
    [ "$RC" -eq 1 ] || fail "decoding onto a directory: expected exit status 1, got $RC"
    left=$(LC_ALL=C ls -A "$WORK/keep" | tr '\n' ' ')
    [ "$left" = "dir.pcd dir.ppss " ] || fail "temporary files left behind: $left"
    [ -z "$(ls -A "$WORK/keep/dir.ppss" "$WORK/keep/dir.pcd" | grep -v ':$' | grep .)" ] ||
      fail "files written into the output directories"
    rmdir "$WORK/keep/dir.ppss" "$WORK/keep/dir.pcd"
    # An existing OUT survives a failed run untouched: bad input, bad option, damaged stream.
    printf 'precious %s\n' "$(date +%s%N)" >"$WORK/keep/out.ppss"
    cp "$WORK/keep/out.ppss" "$WORK/original"
    for input in "$IN/garbage.pcd" "$IN/does_not_exist.pcd" "$IN/all_nan.pcd"; do
      run "$ENCODE" "$input" "$WORK/keep/out.ppss"
      [ "$RC" -eq 1 ] || fail "expected exit status 1, got $RC"
      cmp "$WORK/keep/out.ppss" "$WORK/original" >&2 || fail "a failed ppss_encode changed the existing output"
    done
    cp "$WORK/original" "$WORK/keep/out.pcd"
    head -c 250 "$IN/small.ppss" >"$IN/cut.ppss"
    py xor_byte "$IN/small.ppss" "$IN/bad.ppss" 200 0x01
    for input in "$IN/cut.ppss" "$IN/bad.ppss" "$IN/garbage.pcd"; do
      run "$DECODE" "$input" "$WORK/keep/out.pcd"
      [ "$RC" -eq 1 ] || fail "expected exit status 1, got $RC"
      cmp "$WORK/keep/out.pcd" "$WORK/original" >&2 || fail "a failed ppss_decode changed the existing output"
    done
    left=$(LC_ALL=C ls -A "$WORK/keep" | tr '\n' ' ')
    [ "$left" = "out.pcd out.ppss " ] || fail "temporary files left behind: $left"
    # A read-only directory (not for root, who may write anyway).
    if [ "$(id -u)" -ne 0 ]; then
      chmod a-w "$WORK/keep"
      run "$ENCODE" "$DATA/bunny_small.pcd" "$WORK/keep/out.ppss"
      status=$RC
      chmod u+w "$WORK/keep"
      [ "$status" -eq 1 ] || fail "encoding into a read-only directory: expected exit status 1, got $status"
      cmp "$WORK/keep/out.ppss" "$WORK/original" >&2 || fail "the existing output in a read-only directory changed"
      left=$(LC_ALL=C ls -A "$WORK/keep" | tr '\n' ' ')
      [ "$left" = "out.pcd out.ppss " ] || fail "files left in the read-only directory: $left"
    else
      echo "(running as root: the read-only directory check is skipped)" >&2
    fi
    # A successful run replaces OUT, and leaves nothing else.
    encode "$DATA/bunny_small.pcd" "$WORK/keep/out.ppss" -levels 1
    cmp -s "$WORK/keep/out.ppss" "$IN/small.ppss" || fail "the replaced output is not the stream"
    decode "$IN/small.ppss" "$WORK/keep/out.pcd"
    rm -f "$WORK/keep/out.ppss.out" "$WORK/keep/out.pcd.out"
    left=$(LC_ALL=C ls -A "$WORK/keep" | tr '\n' ' ')
    [ "$left" = "out.pcd out.ppss " ] || fail "temporary files left behind a successful run: $left"
    head -c 100 "$WORK/keep/out.pcd" | grep -a -q 'PCD' || fail "the existing out.pcd was not replaced"
    ;;
  nan_points)
    make_nan_cloud "$IN/nan.pcd"
    encode "$IN/nan.pcd" "$OUT/nan.ppss" -levels 2
    grep -iE 'non-finite' "$LOG/stdout" "$LOG/stderr" | grep -qE '(^|[^0-9.])3([^0-9.]|$)' ||
      fail "the 3 skipped non-finite points are not reported"
    [ "$(key input_points "$OUT/nan.ppss.out")" = 900 ] || fail "input_points should be the 900 finite points"
    decode "$OUT/nan.ppss" "$OUT/nan.pcd"
    py pcd "$OUT/nan.pcd"
    [ "$(info points)" = "$(key output_points "$OUT/nan.ppss.out")" ] || fail "the decoded count is not output_points"
    [ "$(info finite)" = 1 ] || fail "non-finite values in the decoded cloud"
    # The same cloud without the NaN points: the same stream.
    grid_points 30 | write_pcd "$IN/grid.pcd"
    encode "$IN/grid.pcd" "$OUT/grid.ppss" -levels 2
    cmp "$OUT/nan.ppss" "$OUT/grid.ppss" >&2 || fail "the NaN points changed the stream"
    # Only NaN points: an error.
    printf 'nan nan nan\n1 nan 2\n' | write_pcd "$IN/all_nan.pcd"
    rm -f "$OUT"/*
    run "$ENCODE" "$IN/all_nan.pcd" "$OUT/out.ppss"
    expect_failure 'finite'
    ;;
  contexts_level)
    encode "$DATA/bunny_small.pcd" "$OUT/level.ppss" -schedule uniform -contexts level
    encode "$DATA/bunny_small.pcd" "$OUT/nbhd.ppss" -schedule uniform -contexts neighbourhood
    encode "$DATA/bunny_small.pcd" "$OUT/default.ppss" -schedule uniform
    cmp "$OUT/nbhd.ppss" "$OUT/default.ppss" >&2 || fail "-contexts neighbourhood is not the default"
    cmp -s "$OUT/level.ppss" "$OUT/nbhd.ppss" && fail "-contexts level and neighbourhood give the same stream"
    run "$INFO" "$OUT/level.ppss"
    expect_success
    grep -q 'contexts: one model per level' "$LOG/stdout" || fail "ppss_info does not show one model per level"
    grep -q -E "^  total: $(key output_points "$OUT/level.ppss.out") points in $(stat -c %s "$OUT/level.ppss") bytes" \
      "$LOG/stdout" || fail "ppss_info's total line"
    run "$INFO" "$OUT/nbhd.ppss"
    expect_success
    grep -q 'contexts: neighbourhood' "$LOG/stdout" || fail "ppss_info does not show the neighbourhood contexts"
    decode "$OUT/level.ppss" "$OUT/level.pcd"
    [ "$(key points "$OUT/level.pcd.out")" = "$(key output_points "$OUT/level.ppss.out")" ] ||
      fail "-contexts level: the decoded count is not output_points"
    [ "$(key levels_decoded "$OUT/level.pcd.out")" = 3 ] || fail "-contexts level: not all levels decoded"
    # The contexts change the entropy coding only: the same quantized displacements, the same cloud.
    decode "$OUT/nbhd.ppss" "$OUT/nbhd.pcd"
    cmp "$OUT/level.pcd" "$OUT/nbhd.pcd" >&2 || fail "-contexts level and neighbourhood decode different clouds"
    [ "$(key level_points "$OUT/level.ppss.out")" = "$(key level_points "$OUT/nbhd.ppss.out")" ] ||
      fail "the contexts changed the level point counts"
    ;;
  local_schedule)
    # The default (format 3): a spacing chunk between the base and the levels; the levels derived.
    encode "$DATA/fandisk.pcd" "$WORK/l.ppss"
    e="$WORK/l.ppss.out"
    [ "$(key schedule "$e")" = local ] || fail "the default schedule is not local"
    [ "$(key spacing_bytes "$e")" -gt 9 ] || fail "no spacing chunk"
    levels=$(key levels "$e")
    py layout "$WORK/l.ppss"
    [ "$(info spacing_start)" = "$(info base_end)" ] || fail "the spacing chunk does not follow the base chunk"
    [ "$(info levels)" = "$levels" ] || fail "the stream holds $(info levels) level chunks, not $levels"
    spacing_end=$(info spacing_end)
    run "$INFO" "$WORK/l.ppss"
    expect_success
    grep -q "spacing chunk of $(key spacing_bytes "$e") bytes" "$LOG/stdout" || fail "ppss_info does not show the spacing chunk"
    decode "$WORK/l.ppss" "$WORK/l.pcd"
    [ "$(key points "$WORK/l.pcd.out")" = "$(key output_points "$e")" ] || fail "decoded count is not output_points"
    [ "$(key levels_decoded "$WORK/l.pcd.out")" = "$levels" ] || fail "not all $levels levels decoded"
    # R's density at the end: fandisk's 6,475 points within 85-115%.
    n=$(key output_points "$e")
    [ "$n" -ge 5504 ] && [ "$n" -le 7446 ] || fail "the local schedule ended at $n points, not about 6475"
    # Cut inside the spacing chunk: refused as truncated, like a cut base set.
    head -c $((spacing_end - 3)) "$WORK/l.ppss" >"$IN/cut.ppss"
    run "$DECODE" "$IN/cut.ppss" "$OUT/cut.pcd"
    expect_failure 'truncated'
    # A flipped byte in it: refused by its CRC.
    py xor_byte "$WORK/l.ppss" "$IN/flip.ppss" $((spacing_end - 2)) 0x20
    run "$DECODE" "$IN/flip.ppss" "$OUT/flip.pcd"
    expect_failure 'spacing chunk'
    # The uniform schedule and the Gaussian kernel write no spacing chunk; -schedule local with it is refused.
    encode "$DATA/fandisk.pcd" "$WORK/u.ppss" -schedule uniform
    [ "$(key spacing_bytes "$WORK/u.ppss.out")" = 0 ] && [ "$(key levels "$WORK/u.ppss.out")" = 3 ] ||
      fail "-schedule uniform: a spacing chunk or not 3 levels"
    run "$ENCODE" "$DATA/fandisk.pcd" "$OUT/g.ppss" -kernel gaussian -schedule local
    expect_failure 'needs -kernel compact'
    run "$ENCODE" "$DATA/fandisk.pcd" "$OUT/g.ppss" -reference_width -1
    expect_failure 'must be > 0'
    ;;
  *)
    fail "unknown case $CASE"
    ;;
esac
echo "PASS: ppss_codec $CASE" >&2
