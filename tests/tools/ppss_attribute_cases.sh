#!/bin/bash
# SPDX-License-Identifier: BSD-3-Clause
# Colour and intensity through the codec tools: ppss_encode IN OUT.ppss [-color_error y[,c]]
# [-intensity_error e] [-geometry_only], ppss_decode IN.ppss OUT [-geometry_only] and ppss_info.
# The fixtures are small jittered paraboloids with a colour (or intensity) ramp, written by Debian's
# python3 (struct only); decoded colours are checked against the colour of the nearest input point,
# which is what the encoder codes for each decoded point (docs/FORMAT.md, "Attribute chunk").
# Usage: ppss_attribute_cases.sh CASE PPSS_ENCODE PPSS_DECODE PPSS_INFO
CASE=$1
ENCODE=$2
DECODE=$3
INFO=$4
source "$(dirname "$0")/tool_test_lib.sh"

PYTHON=/usr/bin/python3
[ -x "$PYTHON" ] || fail "$PYTHON is missing (Debian package python3)"
PY_HELPER="$WORK/attr.py"

cat >"$WORK/attr.py" <<'EOF'
import math, os, random, struct, sys

sys.path.insert(0, os.environ['PCD_TOOL_DIR'])  # tests/tools: pcd_tool.py
from pcd_tool import die, emit, load_pcd, column

N = 40  # an N x N jittered grid on z = 0.3 (x^2 + y^2)

def grid():
    rng = random.Random(7)
    for j in range(N):
        for i in range(N):
            x = -1 + 2 * (i + rng.uniform(-0.3, 0.3)) / (N - 1)
            y = -1 + 2 * (j + rng.uniform(-0.3, 0.3)) / (N - 1)
            yield x, y, 0.3 * (x * x + y * y)

def write_pcd(path, fields, types, rows):
    sizes = ' '.join('4' for _ in fields)
    head = ('# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS %s\nSIZE %s\nTYPE %s\nCOUNT %s\n'
            'WIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA binary\n'
            % (' '.join(fields), sizes, ' '.join(types), ' '.join('1' for _ in fields), len(rows), len(rows)))
    fmt = '<' + ''.join({'F': 'f', 'U': 'I'}[t] for t in types)
    with open(path, 'wb') as f:
        f.write(head.encode('ascii'))
        for r in rows:
            f.write(struct.pack(fmt, *r))

def ramp(x, y):
    return int(round(127.5 * (x + 1))) & 0xff, int(round(127.5 * (y + 1))) & 0xff, 100

def color_cloud(path, alpha='255'):
    """x y z rgba intensity label: colour ramps in x (red) and y (green), an intensity and a label."""
    rows = []
    for k, (x, y, z) in enumerate(grid()):
        r, g, b = ramp(x, y)
        a = int(alpha) if k % 2 else 255
        rows.append((x, y, z, (a << 24) | (r << 16) | (g << 8) | b, 10.0 * z, k % 7))
    write_pcd(path, ['x', 'y', 'z', 'rgba', 'intensity', 'label'], ['F', 'F', 'F', 'U', 'F', 'U'], rows)

def intensity_cloud(path):
    """x y z intensity: a ramp 0..400 over x, plus the height."""
    rows = [(x, y, z, 200.0 * (x + 1) + 50.0 * z) for x, y, z in grid()]
    write_pcd(path, ['x', 'y', 'z', 'intensity'], ['F', 'F', 'F', 'F'], rows)

def color_ply(path):
    """An ascii PLY with uchar red green blue."""
    pts = list(grid())
    with open(path, 'w') as f:
        f.write('ply\nformat ascii 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n'
                'property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n' % len(pts))
        for x, y, z in pts:
            f.write('%.7f %.7f %.7f %d %d %d\n' % ((x, y, z) + ramp(x, y)))

def rgb_of(names, records):
    field = 'rgb' if 'rgb' in names else 'rgba'
    packed = column(names, records, field)
    out = []
    for v in packed:
        u = struct.unpack('<I', struct.pack('<f', v))[0] if isinstance(v, float) else int(v)
        out.append(((u >> 16) & 0xff, (u >> 8) & 0xff, u & 0xff))
    return out

def nearest(src_xyz, dst_xyz):
    """For each point of DST, the index of the nearest point of SRC (brute force)."""
    out = []
    for p in dst_xyz:
        best, at = float('inf'), -1
        for k, q in enumerate(src_xyz):
            d = (p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 + (p[2] - q[2]) ** 2
            if d < best:
                best, at = d, k
        out.append(at)
    return out

def compare(input_path, decoded_path, kind):
    """Worst and mean |decoded - nearest input| of the colour channels (or the intensity)."""
    ni, ri = load_pcd(input_path)
    nd, rd = load_pcd(decoded_path)
    xyz_i = list(zip(*(column(ni, ri, c) for c in 'xyz')))
    xyz_d = list(zip(*(column(nd, rd, c) for c in 'xyz')))
    match = nearest(xyz_i, xyz_d)
    if kind == 'color':
        a, b = rgb_of(ni, ri), rgb_of(nd, rd)
        diffs = [max(abs(u - v) for u, v in zip(b[k], a[m])) for k, m in enumerate(match)]
    else:
        a, b = column(ni, ri, 'intensity'), column(nd, rd, 'intensity')
        diffs = [abs(b[k] - a[m]) for k, m in enumerate(match)]
    exact = sum(1 for d in diffs if d == 0)
    emit([('points', len(diffs)), ('worst', max(diffs)), ('mean', sum(diffs) / len(diffs)),
          ('exact_fraction', exact / len(diffs))])

def same_xyz(a, b):
    na, ra = load_pcd(a)
    nb, rb = load_pcd(b)
    xa = list(zip(*(column(na, ra, c) for c in 'xyz')))
    xb = list(zip(*(column(nb, rb, c) for c in 'xyz')))
    emit([('same', int(xa == xb)), ('points', len(xa)), ('fields', ','.join(nb))])

def fields(path):
    names, records = load_pcd(path)
    emit([('fields', ','.join(names)), ('points', len(records))])

def chunks(path):
    """Tags and byte ranges of a stream's chunks (header size: u32 at byte 8)."""
    blob = open(path, 'rb').read()
    pos = struct.unpack_from('<I', blob, 8)[0]
    tags, starts, ends = [], [], []
    while pos + 9 <= len(blob):
        tag = chr(blob[pos])
        length = struct.unpack_from('<I', blob, pos + 1)[0]
        tags.append(tag)
        starts.append(pos)
        pos += 9 + length
        ends.append(pos)
    emit([('tags', ''.join(tags)), ('starts', ','.join(map(str, starts))), ('ends', ','.join(map(str, ends))),
          ('size', len(blob))])

def cut(src, dst, size):
    open(dst, 'wb').write(open(src, 'rb').read()[:int(size)])

def flip(src, dst, offset):
    blob = bytearray(open(src, 'rb').read())
    blob[int(offset)] ^= 0x5a
    open(dst, 'wb').write(bytes(blob))

globals()[sys.argv[1]](*sys.argv[2:])
EOF

# at_most A B: A <= B (numbers).
at_most () { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a <= b) }'; }

# The one stderr line of the fields a stream loses: it names exactly $1 (comma-separated).
expect_dropped ()
{
  local lines
  lines=$(grep -c 'fields not coded' "$LOG/stderr")
  [ "$lines" -eq 1 ] || fail "expected one 'fields not coded' line, got $lines"
  grep -q "fields not coded, dropped from the stream: $1\.\$" "$LOG/stderr" ||
    fail "the dropped fields are not '$1': $(grep 'fields not coded' "$LOG/stderr")"
}

case "$CASE" in
  color_roundtrip)
    py color_cloud "$IN/c.pcd"
    # Colour is coded; intensity (colour wins) and label are dropped, each named.
    encode "$IN/c.pcd" "$OUT/d.ppss"
    # The default bounds are chosen per cloud from the ladder (codec::color_bound_ladder).
    [[ " 8,16 6,12 4,12 4,8 3,8 3,6 2,6 2,4 " == *" $(key color_error "$OUT/d.ppss.out") "* ]] ||
      fail "the default colour bounds $(key color_error "$OUT/d.ppss.out") are not on the ladder"
    encode "$IN/c.pcd" "$OUT/e.ppss" -color_error 3,8
    [ "$(key color_error "$OUT/e.ppss.out")" = 3,8 ] || fail "-color_error 3,8 did not give 3,8"
    encode "$IN/c.pcd" "$OUT/c.ppss" -color_error 2,4
    expect_dropped 'intensity, label'
    grep -q 'alpha' "$LOG/stderr" && fail "an opaque cloud got an alpha note"
    [ "$(key attribute "$OUT/c.ppss.out")" = color ] || fail "attribute is not color"
    [ "$(key attribute_bytes "$OUT/c.ppss.out")" -gt 0 ] || fail "no attribute bytes"
    decode "$OUT/c.ppss" "$OUT/c.pcd"
    [ "$(key attribute "$OUT/c.pcd.out")" = color ] || fail "ppss_decode: attribute is not color"
    py fields "$OUT/c.pcd"
    [[ ",$(info fields)," == *,rgb,* ]] || fail "the decoded cloud has no rgb field"
    # YCoCg-R with |dY| <= 2, |dCo|, |dCg| <= 4: every channel within 2 + 2 x 4 + 1 of its target.
    py compare "$IN/c.pcd" "$OUT/c.pcd" color
    at_most "$(info worst)" 11 || fail "a decoded colour is $(info worst) levels off its input point's"
    at_most "$(info mean)" 4 || fail "decoded colours are $(info mean) levels off on average"
    # Lossless: the nearest input point's colour, exactly.
    encode "$IN/c.pcd" "$OUT/l.ppss" -color_error 0,0
    [ "$(key color_error "$OUT/l.ppss.out")" = 0,0 ] || fail "color_error is not 0,0"
    decode "$OUT/l.ppss" "$OUT/l.pcd"
    py compare "$IN/c.pcd" "$OUT/l.pcd" color
    at_most 0.99 "$(info exact_fraction)" || fail "lossless colour: only $(info exact_fraction) exact"
    [ "$(key attribute_bytes "$OUT/l.ppss.out")" -gt "$(key attribute_bytes "$OUT/c.ppss.out")" ] ||
      fail "lossless colour is not larger than bounds 2,4"
    [ "$(key attribute_bytes "$OUT/c.ppss.out")" -gt "$(key attribute_bytes "$OUT/e.ppss.out")" ] ||
      fail "bounds 2,4 are not larger than 3,8"
    # Output to PLY keeps the colour as uchar red, green, blue.
    decode "$OUT/c.ppss" "$OUT/c.ply"
    grep -a -q 'property uchar red' "$OUT/c.ply" || fail "the decoded PLY has no red property"
    ;;
  translucent)
    py color_cloud "$IN/t.pcd" 128
    encode "$IN/t.pcd" "$OUT/t.ppss"
    [ "$(grep -c 'alpha is not coded' "$LOG/stderr")" -eq 1 ] || fail "no one-line alpha note"
    ;;
  ply_color)
    py color_ply "$IN/p.ply"
    encode "$IN/p.ply" "$OUT/p.ppss" -color_error 1
    grep -q 'fields not coded' "$LOG/stderr" && fail "a PLY of x y z and colour lost a field"
    [ "$(key attribute "$OUT/p.ppss.out")" = color ] || fail "the PLY's colour is not coded"
    [ "$(key color_error "$OUT/p.ppss.out")" = 1,2 ] || fail "-color_error 1 is not 1,2"
    decode "$OUT/p.ppss" "$OUT/p.pcd"
    # The same points and colours as a PCD (its positions differ in the last digits only).
    py color_cloud "$IN/c.pcd"
    py compare "$IN/c.pcd" "$OUT/p.pcd" color
    at_most "$(info worst)" 6 || fail "a decoded colour of the PLY is $(info worst) levels off"
    ;;
  intensity_roundtrip)
    py intensity_cloud "$IN/i.pcd"
    encode "$IN/i.pcd" "$OUT/i.ppss" -intensity_error 0.25
    grep -q 'fields not coded' "$LOG/stderr" && fail "x y z intensity lost a field"
    [ "$(key attribute "$OUT/i.ppss.out")" = intensity ] || fail "attribute is not intensity"
    [ "$(key intensity_error "$OUT/i.ppss.out")" = 0.25 ] || fail "intensity_error is not 0.25"
    decode "$OUT/i.ppss" "$OUT/i.pcd"
    py compare "$IN/i.pcd" "$OUT/i.pcd" intensity
    at_most "$(info worst)" 0.2501 || fail "a decoded intensity is $(info worst) off its input point's"
    # The default bound: 1/1000 of the range (about 460 here), printed.
    encode "$IN/i.pcd" "$OUT/d.ppss"
    d=$(key intensity_error "$OUT/d.ppss.out")
    at_most 0.3 "$d" && at_most "$d" 0.6 || fail "the default intensity bound $d is not 1/1000 of the range"
    ;;
  geometry_only)
    py color_cloud "$IN/c.pcd"
    encode "$IN/c.pcd" "$OUT/g.ppss" -geometry_only
    expect_dropped 'rgba, intensity, label'
    [ "$(key attribute "$OUT/g.ppss.out")" = none ] || fail "-geometry_only coded an attribute"
    [ "$(key attribute_bytes "$OUT/g.ppss.out")" = 0 ] || fail "-geometry_only wrote attribute bytes"
    decode "$OUT/g.ppss" "$OUT/g.pcd"
    py fields "$OUT/g.pcd"
    [[ ",$(info fields)," == *,rgb,* ]] && fail "a geometry-only stream decoded an rgb field"
    # A colour stream decoded with -geometry_only: the same points, no rgb.
    encode "$IN/c.pcd" "$OUT/c.ppss"
    decode "$OUT/c.ppss" "$OUT/full.pcd"
    decode "$OUT/c.ppss" "$OUT/geo.pcd" -geometry_only
    [ "$(key attribute "$OUT/geo.pcd.out")" = none ] || fail "ppss_decode -geometry_only decoded the colour"
    py same_xyz "$OUT/full.pcd" "$OUT/geo.pcd"
    [ "$(info same)" = 1 ] || fail "-geometry_only changed the points"
    [[ ",$(info fields)," == *,rgb,* ]] && fail "-geometry_only wrote an rgb field"
    # The geometry-only encoding is the colour stream's geometry: the same decoded points.
    py same_xyz "$OUT/full.pcd" "$OUT/g.pcd"
    [ "$(info same)" = 1 ] || fail "coding the colour changed the geometry"
    ;;
  info)
    py color_cloud "$IN/c.pcd"
    encode "$IN/c.pcd" "$OUT/c.ppss" -color_error 3,5
    run "$INFO" "$OUT/c.ppss"
    expect_success
    grep -q '^  colour  *YCoCg-R, luma within 3, chroma within 5 levels' "$LOG/stdout" || fail "no colour line"
    grep -q 'attribute bytes$' "$LOG/stdout" || fail "no attribute bytes column"
    # The column adds up to the encoder's attribute_bytes.
    total=$(awk '/attribute bytes$/ { on = 1; next } on && NF == 0 { on = 0 } on { s += $NF } END { print s }' \
      "$LOG/stdout")
    [ "$total" = "$(key attribute_bytes "$OUT/c.ppss.out")" ] || fail "the column sums to $total"
    ;;
  cut_and_corrupt)
    py color_cloud "$IN/c.pcd"
    encode "$IN/c.pcd" "$OUT/c.ppss"
    mv "$OUT/c.ppss" "$OUT/c.ppss.out" "$IN/"
    levels=$(key levels "$IN/c.ppss.out")
    decode "$IN/c.ppss" "$OUT/full.pcd"
    py chunks "$IN/c.ppss"
    tags=$(info tags)
    [ "${tags: -1}" = A ] || fail "the stream does not end in an attribute chunk: $tags"
    last_start=$(info starts | tr ',' '\n' | tail -n 1)
    size=$(info size)
    # Cut inside the last attribute chunk: all levels' geometry, colour for the levels before.
    py cut "$IN/c.ppss" "$IN/cut.ppss" $(((last_start + size) / 2))
    decode "$IN/cut.ppss" "$OUT/cut.pcd"
    [ "$(key levels_decoded "$OUT/cut.pcd.out")" = "$levels" ] || fail "the cut stream lost a level's geometry"
    [ "$(key attribute_levels "$OUT/cut.pcd.out")" = $((levels - 1)) ] || fail "attribute_levels is not $((levels - 1))"
    grep -q 'cut inside an attribute chunk' "$LOG/stderr" || fail "no warning for the cut attribute chunk"
    py same_xyz "$OUT/full.pcd" "$OUT/cut.pcd"
    [ "$(info same)" = 1 ] || fail "the cut stream's points differ"
    [[ ",$(info fields)," == *,rgb,* ]] || fail "the cut stream lost its rgb field"
    # A flipped byte in that chunk's payload: refused when the colour is decoded, ignored without it.
    py flip "$IN/c.ppss" "$IN/bad.ppss" $((last_start + 12))
    mv "$OUT"/* "$IN/"
    run "$DECODE" "$IN/bad.ppss" "$OUT/bad.pcd"
    expect_clean_failure
    grep -q 'attributes: the chunk is corrupt' "$LOG/stderr" || fail "the corrupt attribute chunk is not named"
    decode "$IN/bad.ppss" "$OUT/geo.pcd" -geometry_only
    py same_xyz "$IN/full.pcd" "$OUT/geo.pcd"
    [ "$(info same)" = 1 ] || fail "a corrupt attribute chunk changed the geometry"
    ;;
  uniform_schedule)
    # Format 4 needs the local schedule: a uniform one codes xyz, and says so; explicit bounds refuse.
    py color_cloud "$IN/c.pcd"
    encode "$IN/c.pcd" "$OUT/u.ppss" -schedule uniform
    [ "$(key attribute "$OUT/u.ppss.out")" = none ] || fail "a uniform schedule coded the colour"
    grep -q 'color is coded with the local schedule and the compact kernel only: coding xyz' "$LOG/stderr" ||
      fail "no note that the colour is not coded"
    expect_dropped 'rgba, intensity, label'
    rm -f "$OUT"/*
    run "$ENCODE" "$IN/c.pcd" "$OUT/u.ppss" -schedule uniform -color_error 2
    expect_clean_failure
    ;;
  bad_attribute_options)
    py color_cloud "$IN/c.pcd"
    for bad in "-color_error 1.5" "-color_error 200" "-color_error 1,2,3" "-color_error -1" "-color_error x" \
               "-intensity_error 0" "-intensity_error -1" "-intensity_error x" "-color_loss -1" \
               "-color_loss 21" "-color_loss x"; do
      # shellcheck disable=SC2086
      run "$ENCODE" "$IN/c.pcd" "$OUT/c.ppss" $bad
      expect_clean_failure
    done
    run "$ENCODE" "$IN/c.pcd" "$OUT/c.ppss" -color_error 3,8 -color_loss 1
    expect_clean_failure
    grep -q 'give one of the two' "$LOG/stderr" || fail "-color_error with -color_loss: no clear refusal"
    ;;
  *)
    fail "unknown case $CASE"
    ;;
esac
echo "PASS: $CASE"
