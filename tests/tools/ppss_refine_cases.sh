#!/bin/bash
# SPDX-License-Identifier: BSD-3-Clause
# Command-line behaviour of ppss_refine IN OUT [-reference REF] [-levels L] [-rho r] [-width h]
# [-reference_width h] [-order m] [-threads n] [-save_levels P] [-displacement_colors F.ply].
# The binary PCD and PLY outputs are decoded with Debian's python3 (struct only).
# Usage: ppss_refine_cases.sh CASE PPSS_REFINE PPSS_BASE DATA_DIR
CASE=$1
REFINE=$2
BASE=$3
DATA=$4
source "$(dirname "$0")/tool_test_lib.sh"

PYTHON=/usr/bin/python3
[ -x "$PYTHON" ] || fail "$PYTHON is missing (Debian package python3)"

make_grid_cloud "$IN/grid.pcd"

# Decoders of the tools' binary outputs; each prints one line of key=value pairs (see value).
cat >"$WORK/clouds.py" <<'EOF'
import struct, sys

PCD_CODES = {('F', 4): 'f', ('F', 8): 'd', ('U', 1): 'B', ('U', 2): 'H', ('U', 4): 'I',
             ('I', 1): 'b', ('I', 2): 'h', ('I', 4): 'i'}

def die(msg):
    print('error=' + msg.replace(' ', '_'))
    sys.exit(1)

def read_pcd(path):
    """(names, records, raw records): one tuple of values per point, '_' padding dropped."""
    blob = open(path, 'rb').read()
    header, pos = {}, 0
    while True:
        end = blob.find(b'\n', pos)
        if end < 0:
            die(path + ' has no DATA line')
        line = blob[pos:end].decode('ascii').strip()
        pos = end + 1
        if not line or line.startswith('#'):
            continue
        key, _, rest = line.partition(' ')
        header[key] = rest.split()
        if key == 'DATA':
            break
    if header['DATA'] != ['binary']:
        die(path + ' is not a binary PCD')
    names, sizes, types = header['FIELDS'], [int(s) for s in header['SIZE']], header['TYPE']
    counts = [int(c) for c in header.get('COUNT', ['1'] * len(names))]
    if not (len(names) == len(sizes) == len(types) == len(counts)):
        die(path + ' FIELDS SIZE TYPE COUNT disagree')
    fmt, keep, column = '<', [], 0
    for name, size, kind, count in zip(names, sizes, types, counts):
        fmt += PCD_CODES[(kind, size)] * count
        if name != '_':
            if count != 1:
                die(path + ' field ' + name + ' has COUNT ' + str(count))
            keep.append((name, column))
        column += count
    points = int(header['POINTS'][0])
    step = struct.calcsize(fmt)
    data = blob[pos:]
    # PCL 1.13's PCDWriter::writeBinary (pcl::PCLPointCloud2) sizes the file as one page plus the
    # data, so a header shorter than a page leaves zero bytes after the records: allowed, if zero.
    if len(data) < points * step or data[points * step:].strip(b'\0'):
        die('%s has %d data bytes for %d points of %d bytes' % (path, len(data), points, step))
    raw = [data[i * step:(i + 1) * step] for i in range(points)]
    records = []
    for chunk in raw:
        values = struct.unpack(fmt, chunk)
        records.append(tuple(values[c] for _, c in keep))
    return [n for n, _ in keep], records, raw

def pcd(path):
    names, records, _ = read_pcd(path)
    out = {'points': len(records), 'fields': ','.join(names)}
    if 'level' in names and 'displacement' in names:
        li, di = names.index('level'), names.index('displacement')
        levels = [r[li] for r in records]
        shifts = [r[di] for r in records]
        integral = all(l == int(l) and l >= 0 for l in levels)
        out['levels_integral'] = int(integral)
        out['levels_ordered'] = int(bool(levels) and levels[0] == 0 and
                                    all(a <= b for a, b in zip(levels, levels[1:])))
        if integral and levels:
            top = int(max(levels))
            out['level_counts'] = ','.join(str(levels.count(k)) for k in range(top + 1))
            out['max_level'] = top
        out['displacement_nonzero'] = sum(1 for d in shifts if d != 0)
        out['base_displacement_nonzero'] = sum(1 for l, d in zip(levels, shifts) if l == 0 and d != 0)
        out['displacement_finite'] = int(all(d == d and abs(d) != float('inf') for d in shifts))
    print(' '.join('%s=%s' % kv for kv in out.items()))

def prefix(whole, part):
    """Is PART's data the first records of WHOLE's, with the same fields?"""
    names_w, _, raw_w = read_pcd(whole)
    names_p, _, raw_p = read_pcd(part)
    same = names_w == names_p and len(raw_p) <= len(raw_w) and raw_p == raw_w[:len(raw_p)]
    print('points=%d prefix=%d' % (len(raw_p), int(same)))

PLY_CODES = {'char': 'b', 'int8': 'b', 'uchar': 'B', 'uint8': 'B', 'short': 'h', 'int16': 'h',
             'ushort': 'H', 'uint16': 'H', 'int': 'i', 'int32': 'i', 'uint': 'I', 'uint32': 'I',
             'float': 'f', 'float32': 'f', 'double': 'd', 'float64': 'd'}

def colours(ply_path, pcd_path):
    blob = open(ply_path, 'rb').read()
    end = blob.find(b'end_header\n')
    if not blob.startswith(b'ply\n') or end < 0:
        die(ply_path + ' is not a PLY file')
    elements, fmt_line = [], None
    for line in blob[:end].decode('ascii').splitlines():
        words = line.split()
        if words[0] == 'format':
            fmt_line = words[1]
        elif words[0] == 'element':
            elements.append((words[1], int(words[2]), []))
        elif words[0] == 'property':
            if words[1] == 'list':
                die(ply_path + ' has a list property')
            elements[-1][2].append((words[2], words[1]))
    if fmt_line != 'binary_little_endian':
        die(ply_path + ' is not binary_little_endian')
    if not elements or elements[0][0] != 'vertex':
        die(ply_path + ' does not start with the vertices')
    _, count, props = elements[0]
    names = [n for n, _ in props]
    fmt = '<' + ''.join(PLY_CODES[t] for _, t in props)
    step = struct.calcsize(fmt)
    data = blob[end + len('end_header\n'):]
    if len(data) < count * step:
        die(ply_path + ' is truncated')
    vertices = [struct.unpack(fmt, data[i * step:(i + 1) * step]) for i in range(count)]
    out = {'vertices': count}
    rgb = all(c in names and dict(props)[c] in ('uchar', 'uint8') for c in ('red', 'green', 'blue'))
    out['rgb'] = int(rgb)
    if rgb:
        pnames, records, _ = read_pcd(pcd_path)
        xi, di = [names.index(c) for c in 'xyz'], [pnames.index(c) for c in 'xyz']
        ci = [names.index(c) for c in ('red', 'green', 'blue')]
        disp = pnames.index('displacement')
        same = len(records) == count and all(
            tuple(v[i] for i in xi) == tuple(r[j] for j in di) for v, r in zip(vertices, records))
        out['xyz_match'] = int(same)
        if same:
            colour = [tuple(v[i] for i in ci) for v in vertices]
            base = [c for c, r in zip(colour, records) if r[disp] == 0]
            moved = [c for c, r in zip(colour, records) if r[disp] != 0]
            out['zero_displacement'] = len(base)
            out['zero_not_blue'] = sum(1 for c in base if c != (0, 0, 255))
            out['displaced'] = len(moved)
            out['displaced_not_blue'] = sum(1 for c in moved if c != (0, 0, 255))
            out['red'] = sum(1 for c in colour if c == (255, 0, 0))
    print(' '.join('%s=%s' % kv for kv in out.items()))

if __name__ == '__main__':
    command, args = sys.argv[1], sys.argv[2:]
    {'pcd': pcd, 'prefix': prefix, 'colours': colours}[command](*args)
EOF

# cloud_info COMMAND FILES...: the decoder's key=value line, in $WORK/info.
cloud_info ()
{
  "$PYTHON" "$WORK/clouds.py" "$@" >"$WORK/info" 2>"$WORK/info.err" ||
    fail "cannot decode $*: $(cat "$WORK/info" "$WORK/info.err")"
  echo "  $*: $(cat "$WORK/info")" >&2
}

# info KEY: a value of the last cloud_info.
info ()
{
  value "$1" "$WORK/info" || fail "the decoder gave no $1: $(cat "$WORK/info")"
}

# pcd_count FILE: the POINTS of a PCD header.
pcd_count ()
{
  head -c 2000 "$1" | grep -a '^POINTS ' | awk '{ print $2 }'
}

# The input was read ("Loaded ..." lines on stdout) but refining it failed: a non-zero status that
# is not a crash, one message on stderr (matching the extended regex $1), and nothing in out/.
expect_failure_after_load ()
{
  [ "$RC" -ne 0 ] || fail "expected a non-zero exit status, got 0"
  [ "$RC" -lt 128 ] || fail "the tool crashed (exit status $RC)"
  local lines
  lines=$(grep -v '^Loaded ' "$LOG/stdout" | grep -c .)
  [ "$lines" -eq 0 ] || fail "expected only the Loaded lines on stdout, got $lines more"
  lines=$(grep -v -E '^ppss_refine: +[0-9]+%$' "$LOG/stderr" | grep -c .)
  [ "$lines" -eq 1 ] || fail "expected one message on stderr, got $lines lines"
  grep -q -i -E "$1" "$LOG/stderr" || fail "the message does not match '$1'"
  local left
  left=$(ls -A "$OUT")
  [ -z "$left" ] || fail "output left behind after a failure: $left"
  echo "ok, rc=$RC: $(cat "$LOG/stderr")" >&2
}

# make_base FILE: ppss_base's base set of bunny_small.
make_base ()
{
  run "$BASE" "$DATA/bunny_small.pcd" "$1"
  expect_success
  [ -s "$1" ] || fail "ppss_base wrote no base set"
}

case "$CASE" in
  help)
    run "$REFINE" -h
    expect_help ppss_refine
    for option in -reference -levels -rho -save_levels -displacement_colors; do
      grep -q -- "$option" "$LOG/all" || fail "help does not mention $option"
    done
    run "$REFINE" --help
    expect_help ppss_refine
    grep -q -- "-reference" "$LOG/all" || fail "help does not mention -reference"
    ;;
  missing_input)
    run "$REFINE" "$IN/does_not_exist.pcd" "$OUT/out.pcd"
    expect_clean_failure
    grep -q 'does_not_exist.pcd' "$LOG/stderr" || fail "the message does not name the missing file"
    run "$REFINE" "$IN/grid.pcd"
    expect_clean_failure
    # A missing reference is as fatal as a missing input.
    run "$REFINE" "$IN/grid.pcd" "$OUT/out.pcd" -reference "$IN/does_not_exist.ply"
    [ "$RC" -ne 0 ] && [ "$RC" -lt 128 ] || fail "a missing reference: expected a clean failure, got $RC"
    grep -q 'does_not_exist.ply' "$LOG/stderr" || fail "the message does not name the missing reference"
    [ -z "$(ls -A "$OUT")" ] || fail "output written without the reference"
    ;;
  missing_value)
    # An option without its value is an error, not silently ignored (-reference would turn the
    # refinement into a plain upsampling).
    for option in -reference -save_levels -displacement_colors -levels -rho; do
      run "$REFINE" "$IN/grid.pcd" "$OUT/out.pcd" "$option"
      expect_clean_failure
      grep -q -- "$option" "$LOG/stderr" || fail "the message does not name $option"
    done
    run "$REFINE" "$IN/grid.pcd" "$OUT/out.pcd" -reference ""
    expect_clean_failure
    ;;
  garbage_input)
    make_garbage "$IN/garbage.pcd"
    run "$REFINE" "$IN/garbage.pcd" "$OUT/out.pcd"
    expect_clean_failure
    make_garbage "$IN/garbage.ply"
    run "$REFINE" "$IN/garbage.ply" "$OUT/out.ply"
    expect_clean_failure
    ;;
  empty_cloud)
    make_empty_cloud "$IN/empty.pcd"
    run "$REFINE" "$IN/empty.pcd" "$OUT/out.pcd"
    expect_clean_failure
    grep -q -i 'empty' "$LOG/stderr" || fail "the message does not say the cloud is empty"
    ;;
  bad_levels_negative)
    run "$REFINE" "$IN/grid.pcd" "$OUT/out.pcd" -levels -1
    expect_clean_failure
    grep -q -- '-levels' "$LOG/stderr" || fail "the message does not name -levels"
    ;;
  bad_levels_text)
    for levels in abc 1.5 2x; do
      run "$REFINE" "$IN/grid.pcd" "$OUT/out.pcd" -levels "$levels"
      expect_clean_failure
      grep -q -- '-levels' "$LOG/stderr" || fail "the message does not name -levels"
    done
    ;;
  bad_rho_negative)
    for rho in -1 -0.001 0; do
      run "$REFINE" "$IN/grid.pcd" "$OUT/out.pcd" -rho "$rho"
      expect_clean_failure
      grep -q -- '-rho' "$LOG/stderr" || fail "the message does not name -rho"
    done
    ;;
  bad_rho_text)
    for rho in abc 0.1x nan inf; do
      run "$REFINE" "$IN/grid.pcd" "$OUT/out.pcd" -rho "$rho"
      expect_clean_failure
      grep -q -- '-rho' "$LOG/stderr" || fail "the message does not name -rho"
    done
    ;;
  bad_output_extension)
    run "$REFINE" "$IN/grid.pcd" "$OUT/out.xyz"
    expect_clean_failure
    run "$REFINE" "$IN/grid.pcd" "$OUT/out"
    expect_clean_failure
    ;;
  bad_colors_extension)
    for name in colours.pcd colours.txt colours; do
      run "$REFINE" "$IN/grid.pcd" "$OUT/out.pcd" -levels 1 -displacement_colors "$OUT/$name"
      expect_clean_failure
      grep -q -- '-displacement_colors' "$LOG/stderr" || fail "the message does not name -displacement_colors"
    done
    ;;
  too_few_points)
    printf '0 0 0\n1 0 0\n' | write_pcd "$IN/two.pcd"
    run "$REFINE" "$IN/two.pcd" "$OUT/out.pcd" -save_levels "$OUT/P" -displacement_colors "$OUT/c.ply"
    expect_failure_after_load 'at least|too few|not enough|fewer than'
    ;;
  collinear)
    awk 'BEGIN { for (i = 0; i < 50; ++i) printf "%.7f %.7f %.7f\n", 0.02 * i, 0.04 * i, -0.01 * i }' |
      write_pcd "$IN/line.pcd"
    run "$REFINE" "$IN/line.pcd" "$OUT/out.pcd" -save_levels "$OUT/P"
    expect_failure_after_load 'collinear'
    run "$REFINE" "$IN/line.pcd" "$OUT/out.pcd" -reference "$IN/grid.pcd" -levels 1
    expect_failure_after_load 'collinear'
    ;;
  nan_points)
    make_nan_cloud "$IN/nan.pcd"
    run "$REFINE" "$IN/nan.pcd" "$OUT/out.pcd" -levels 1
    expect_success
    grep -iE 'non-finite' "$LOG/stdout" "$LOG/stderr" | grep -qE '(^|[^0-9.])3([^0-9.]|$)' ||
      fail "the 3 skipped non-finite points are not reported"
    cloud_info pcd "$OUT/out.pcd"
    points=$(info points)
    [ "$points" -gt 900 ] || fail "expected more than the 900 finite points, got $points"
    [ "$(info level_counts | cut -d, -f1)" = 900 ] || fail "level 0 should be the 900 finite points"
    ;;
  renamed_flags)
    expect_renamed ppss_refine -radius -width 0.02 "$REFINE" "$DATA/bunny_small.pcd" "$OUT/out.pcd" -levels 1
    expect_renamed ppss_refine -reference_radius -reference_width 0.02 "$REFINE" "$DATA/bunny_small.pcd" \
      "$OUT/out.pcd" -levels 1 -reference "$DATA/bunny_small.pcd"
    ;;
  bunny_upsample)
    run "$REFINE" "$DATA/bunny_small.pcd" "$OUT/up.pcd" -levels 2
    expect_success
    [ "$(ls -A "$OUT")" = up.pcd ] || fail "stray files beside the output: $(ls -A "$OUT")"
    grep -q -i 'no reference' "$LOG/stdout" || fail "the plain upsampling is not reported"
    head -c 2000 "$OUT/up.pcd" | grep -a -q -E '^FIELDS .*normal_x normal_y normal_z.* level displacement$' ||
      fail "the PCD header lacks the normals or the level and displacement fields"
    cloud_info pcd "$OUT/up.pcd"
    points=$(info points)
    [ "$points" = "$(pcd_count "$OUT/up.pcd")" ] || fail "the header and the data disagree"
    [ "$points" -gt 397 ] || fail "no upsampling: $points points from 397"
    [ "$(info displacement_nonzero)" = 0 ] || fail "without -reference all displacements should be 0"
    [ "$(info levels_integral)" = 1 ] || fail "the levels are not whole numbers"
    [ "$(info levels_ordered)" = 1 ] || fail "the levels are not non-decreasing in file order from level 0"
    [ "$(info max_level)" = 2 ] || fail "expected levels 0..2, the last is $(info max_level)"
    counts=$(info level_counts)
    [ "${counts%%,*}" = 397 ] || fail "level 0 should be the 397 input points, the counts are $counts"
    for n in ${counts//,/ }; do
      [ "$n" -gt 0 ] || fail "an empty level: $counts"
    done
    ;;
  bunny_reference)
    make_base "$IN/base.pcd"
    base=$(pcd_count "$IN/base.pcd")
    run "$REFINE" "$IN/base.pcd" "$OUT/out.pcd" -reference "$DATA/bunny_small.pcd" -levels 2 -save_levels "$OUT/P"
    expect_success
    left=$(ls -A "$OUT" | tr '\n' ' ')
    [ "$left" = "P_level0.pcd P_level1.pcd P_level2.pcd out.pcd " ] || fail "expected out.pcd and P_level0..2, got $left"
    cloud_info pcd "$OUT/out.pcd"
    total=$(info points)
    [ "$total" -gt "$base" ] || fail "no refinement: $total points from $base"
    [ "$(info displacement_finite)" = 1 ] || fail "non-finite displacements"
    [ "$(info displacement_nonzero)" -gt 0 ] || fail "with -reference some displacements should be non-zero"
    [ "$(info base_displacement_nonzero)" = 0 ] || fail "base points (level 0) were displaced"
    [ "$(info levels_ordered)" = 1 ] || fail "the levels are not non-decreasing in file order from level 0"
    [ "$(info max_level)" = 2 ] || fail "expected levels 0..2"
    [ "$(info level_counts | cut -d, -f1)" = "$base" ] || fail "level 0 should be the $base base points"
    previous=0
    for k in 0 1 2; do
      cloud_info prefix "$OUT/out.pcd" "$OUT/P_level$k.pcd"
      n=$(info points)
      [ "$(info prefix)" = 1 ] || fail "P_level$k.pcd is not the first $n points of the output"
      [ "$n" -gt "$previous" ] || fail "P_level$k.pcd has $n points, not more than the $previous of the level before"
      cloud_info pcd "$OUT/P_level$k.pcd"
      [ "$(info max_level)" = "$k" ] || fail "P_level$k.pcd holds points of level $(info max_level)"
      previous=$n
    done
    [ "$previous" = "$total" ] || fail "P_level2.pcd has $previous points, the output $total"
    ;;
  deterministic)
    make_base "$IN/base.pcd"
    for run_ in a b; do
      run "$REFINE" "$IN/base.pcd" "$OUT/ref_$run_.pcd" -reference "$DATA/bunny_small.pcd" -levels 2
      expect_success
    done
    cmp -s "$OUT/ref_a.pcd" "$OUT/ref_b.pcd" || fail "two identical runs gave different outputs"
    run "$REFINE" "$IN/base.pcd" "$OUT/ref_1.pcd" -reference "$DATA/bunny_small.pcd" -levels 2 -threads 1
    expect_success
    run "$REFINE" "$IN/base.pcd" "$OUT/ref_2.pcd" -reference "$DATA/bunny_small.pcd" -levels 2 -threads 2
    expect_success
    cmp -s "$OUT/ref_1.pcd" "$OUT/ref_2.pcd" || fail "-threads 1 and -threads 2 differ (with -reference)"
    cmp -s "$OUT/ref_1.pcd" "$OUT/ref_a.pcd" || fail "-threads 1 and the default differ (with -reference)"
    run "$REFINE" "$DATA/bunny_small.pcd" "$OUT/up_1.pcd" -levels 2 -threads 1
    expect_success
    run "$REFINE" "$DATA/bunny_small.pcd" "$OUT/up_2.pcd" -levels 2 -threads 2
    expect_success
    cmp -s "$OUT/up_1.pcd" "$OUT/up_2.pcd" || fail "-threads 1 and -threads 2 differ (upsampling)"
    ;;
  displacement_colors)
    make_base "$IN/base.pcd"
    run "$REFINE" "$IN/base.pcd" "$OUT/out.pcd" -reference "$DATA/bunny_small.pcd" -levels 2 \
      -displacement_colors "$OUT/colours.ply"
    expect_success
    left=$(ls -A "$OUT" | tr '\n' ' ')
    [ "$left" = "colours.ply out.pcd " ] || fail "expected out.pcd and colours.ply, got $left"
    head -c 2000 "$OUT/colours.ply" | grep -a -q '^property uchar red' || fail "the PLY header has no red"
    total=$(pcd_count "$OUT/out.pcd")
    vertices=$(head -c 2000 "$OUT/colours.ply" | grep -a '^element vertex ' | awk '{ print $3 }')
    [ "$vertices" = "$total" ] || fail "the PLY has $vertices vertices, the output $total points"
    cloud_info colours "$OUT/colours.ply" "$OUT/out.pcd"
    [ "$(info rgb)" = 1 ] || fail "the PLY vertices lack uchar red, green, blue"
    [ "$(info xyz_match)" = 1 ] || fail "the PLY vertices are not the output's points in order"
    [ "$(info zero_displacement)" -gt 0 ] || fail "no base points in the output"
    [ "$(info zero_not_blue)" = 0 ] || fail "$(info zero_not_blue) points of displacement 0 are not blue (0,0,255)"
    [ "$(info displaced)" -gt 0 ] || fail "no displaced points"
    [ "$(info displaced_not_blue)" -gt 0 ] || fail "no displaced point is coloured"
    [ "$(info red)" -gt 0 ] || fail "no point is red (the 99th percentile of |delta| or more)"
    ;;
  *)
    fail "unknown case $CASE"
    ;;
esac
echo "PASS: ppss_refine $CASE" >&2
