#!/bin/bash
# SPDX-License-Identifier: BSD-3-Clause
# The tiled container tools: ppss_tile_encode IN... OUT.ppsst [-tile_size s | -tile_points n]
# [-halo w] [-error e] [-levels L] [-jobs n], ppss_tile_decode IN.ppsst OUT [-level k] [-roi ...]
# [-view_point ...] and ppss_info on a container. The fixture is a jittered wavy plane written by
# Debian's python3; the directory and entries are read back with struct (docs/FORMAT.md, "Tiled
# container"), and the bytes a region needs are counted by the format's rule.
# Usage: ppss_tile_cases.sh CASE PPSS_TILE_ENCODE PPSS_TILE_DECODE PPSS_INFO [PPSS_ENCODE]
CASE=$1
ENCODE=$2
DECODE=$3
INFO=$4
PPSS_ENCODE=${5:-}
source "$(dirname "$0")/tool_test_lib.sh"

PYTHON=/usr/bin/python3
[ -x "$PYTHON" ] || fail "$PYTHON is missing (Debian package python3)"
PY_HELPER="$WORK/tiles.py"

cat >"$WORK/tiles.py" <<'EOF2'
import math, os, random, struct, sys

sys.path.insert(0, os.environ['PCD_TOOL_DIR'])  # tests/tools: pcd_tool.py
from pcd_tool import emit, load_pcd, column

def write_pcd(path, rows):
    head = ('# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n'
            'COUNT 1 1 1\nWIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA binary\n' % (len(rows), len(rows)))
    with open(path, 'wb') as f:
        f.write(head.encode('ascii'))
        for r in rows:
            f.write(struct.pack('<fff', *r))

def plane():
    """A jittered 120 x 120 grid of spacing 0.05 on a wave, offset like a UTM tile."""
    rng = random.Random(5)
    rows = []
    for j in range(120):
        for i in range(120):
            x = 0.05 * (i + rng.uniform(-0.3, 0.3))
            y = 0.05 * (j + rng.uniform(-0.3, 0.3))
            rows.append((1000.0 + x, 2000.0 + y, 10.0 + 0.3 * math.sin(2 * x)))
    return rows

def cloud(path):
    write_pcd(path, plane())

def halves(a, b):
    rows = plane()
    write_pcd(a, rows[:len(rows) // 2])
    write_pcd(b, rows[len(rows) // 2:])

def varint(blob, pos):
    """The unsigned LEB128 varint at pos, and the position after it."""
    value = shift = 0
    while True:
        byte = blob[pos]
        pos += 1
        value |= (byte & 0x7f) << shift
        shift += 7
        if byte < 0x80:
            return value, pos

def varints(blob, pos, count):
    values = []
    for _ in range(count):
        value, pos = varint(blob, pos)
        values.append(value)
    return values, pos

def index(path):
    """Tiles of a version-3 container (docs/FORMAT.md): box and z range, stream offset and size, every
    level's (prefix bytes, own points, spacing), the bytes of its entry, and its own and halo points;
    the directory's bytes; the halo."""
    blob = open(path, 'rb').read()
    assert blob[:4] == b'PPST' and struct.unpack_from('<H', blob, 4)[0] == 3
    tiles, directory_bytes = struct.unpack_from('<IQ', blob, 8)
    halo = struct.unpack_from('<d', blob, 44)[0]
    (nx, ny), pos = varints(blob, 104, 2)
    xs = struct.unpack_from('<%dd' % nx, blob, pos)
    ys = struct.unpack_from('<%dd' % ny, blob, pos + 8 * nx)
    pos += 8 * (nx + ny)
    directory = []
    for _ in range(tiles):
        (i0, j0, di, dj, entry), pos = varints(blob, pos, 5)
        directory.append(((xs[i0], ys[j0], xs[i0 + di], ys[j0 + dj]), entry))
    assert pos + 4 == 104 + directory_bytes
    pos += 4
    streams = pos + sum(entry for _, entry in directory)
    out = []
    for box, entry in directory:
        zmin, zmax = struct.unpack_from('<2f', blob, pos)
        (own, halo_points, offset, count), p = varints(blob, pos + 8, 4)
        levels, prefix, points = [], 0, 0
        for _ in range(count):
            (level_bytes, level_points), p = varints(blob, p, 2)
            prefix, points = prefix + level_bytes, points + level_points
            levels.append((prefix, points, struct.unpack_from('<f', blob, p)[0]))
            p += 4
        trailing, p = varint(blob, p)
        assert p + 4 == pos + entry
        out.append((box + (zmin, zmax), streams + offset, prefix + trailing, levels, entry, (own, halo_points)))
        pos += entry
    return out, directory_bytes, halo

def extract(path, tile, out):
    """Tile tile's stream of a container, as a .ppss file."""
    tiles = index(path)[0]
    _, offset, size, _, _, _ = tiles[int(tile)]
    open(out, 'wb').write(open(path, 'rb').read()[offset:offset + size])

def version_one(src, dst):
    """The container src rewritten as version 1 (docs/FORMAT.md): one index of whole entries (the
    box first, the level count before the levels, no entry CRC) under one CRC, the streams after it."""
    import zlib
    blob = open(src, 'rb').read()
    tiles = index(src)[0]
    body = 4 + sum(81 + 24 * len(levels) for _, _, _, levels, _, _ in tiles)
    shift = 104 + body - tiles[0][1]
    entries = b''
    for box, offset, size, levels, _, (own, halo_points) in tiles:
        entries += struct.pack('<6d4QB', *box, own, halo_points, offset + shift, size, len(levels))
        for level in levels:
            entries += struct.pack('<QQd', *level)
    entries += struct.pack('<I', zlib.crc32(entries))
    header = bytearray(blob[:104])
    struct.pack_into('<HHIQ', header, 4, 1, 0, len(tiles), len(entries))
    struct.pack_into('<I', header, 100, zlib.crc32(bytes(header[:100])))
    open(dst, 'wb').write(bytes(header) + entries + blob[tiles[0][1]:])

def owns_part(boxes, halo, t, x0, y0, x1, y1):
    """docs/FORMAT.md, "Reading": whether tile t owns a place of the region within its halo. The
    boxes' edges cut the region into parts that lie inside or outside each box; a place stands for
    each, and the lowest index of the boxes that hold it owns it (the nearest box, where none does)."""
    bx0, by0, bx1, by1 = boxes[t]
    a = (max(x0, bx0 - halo), max(y0, by0 - halo))
    b = (min(x1, bx1 + halo), min(y1, by1 + halo))
    if a[0] > b[0] or a[1] > b[1]:
        return False
    def places(lo, hi, k):
        cuts = sorted(set([lo, hi] + [box[j] for box in boxes for j in (k, k + 2) if lo <= box[j] <= hi]))
        return cuts + [(p + q) / 2 for p, q in zip(cuts, cuts[1:])]
    for x in places(a[0], b[0], 0):
        for y in places(a[1], b[1], 1):
            holders = [n for n, (p0, q0, p1, q1) in enumerate(boxes) if p0 <= x <= p1 and q0 <= y <= q1]
            if not holders or min(holders) == t:
                return True
    return False

def roi_bytes(path, x0, y0, z0, x1, y1, z1):
    """Bytes a reader of the box needs: header and directory, the entry of every tile that owns part
    of it in x and y, and the whole stream of those whose z range, grown by the halo, meets it."""
    tiles, directory_bytes, halo = index(path)
    x0, y0, z0, x1, y1, z1 = map(float, (x0, y0, z0, x1, y1, z1))
    boxes = [box[:4] for box, _, _, _, _, _ in tiles]
    total, reached = 104 + directory_bytes, 0
    for t, (box, offset, size, levels, entry, _) in enumerate(tiles):
        if owns_part(boxes, halo, t, x0, y0, x1, y1):
            total += entry
            if box[5] + halo >= z0 and box[4] - halo <= z1:
                total += levels[-1][0]
                reached += 1
    emit([('bytes', total), ('tiles', reached), ('all', len(tiles))])

def inside(path, x0, y0, z0, x1, y1, z1):
    names, records = load_pcd(path)
    pts = list(zip(*(column(names, records, c) for c in 'xyz')))
    ok = all(float(x0) <= x <= float(x1) and float(y0) <= y <= float(y1) and float(z0) <= z <= float(z1)
             for x, y, z in pts)
    emit([('points', len(pts)), ('inside', int(ok))])

def summary(path):
    names, records = load_pcd(path)
    levels = column(names, records, 'level')
    tiles = column(names, records, 'tile')
    emit([('points', len(records)), ('fields', ','.join(names)), ('max_level', int(max(levels))),
          ('tiles', len(set(tiles)))])

def ascii_pcd(path):
    rows = plane()
    with open(path, 'w') as f:
        f.write('# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH %d\nHEIGHT 1\n'
                'VIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA ascii\n' % (len(rows), len(rows)))
        for r in rows:
            f.write('%r %r %r\n' % tuple(struct.unpack('<fff', struct.pack('<fff', *r))))

def binary_ply(path):
    """A binary little-endian PLY: an intensity before x, y, z as doubles, colour after, then faces."""
    rows = plane()
    with open(path, 'wb') as f:
        f.write(('ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float intensity\n'
                 'property double x\nproperty double y\nproperty double z\nproperty uchar red\n'
                 'property uchar green\nproperty uchar blue\nelement face 0\nproperty list uchar int vertex_indices\n'
                 'end_header\n' % len(rows)).encode('ascii'))
        for x, y, z in rows:
            x, y, z = struct.unpack('<fff', struct.pack('<fff', x, y, z))
            f.write(struct.pack('<fdddBBB', 1.0, x, y, z, 10, 20, 30))

def flat(path, n):
    """n uniform random points of the unit square at z = 0 (a flat cloud)."""
    rng = random.Random(1)
    write_pcd(path, [(rng.uniform(0, 1), rng.uniform(0, 1), 0.0) for _ in range(int(n))])

def island(path):
    """flat's 5,000 points and 5 more far from them (a tile of their own, too few for a surface)."""
    rng = random.Random(1)
    rows = [(rng.uniform(0, 1), rng.uniform(0, 1), 0.0) for _ in range(5000)]
    write_pcd(path, rows + [(5.0 + 0.01 * k, 5.0, 0.0) for k in range(5)])

def same(path, n):
    write_pcd(path, [(1.0, 2.0, 3.0)] * int(n))

def parse(path):
    """A version-3 container's parts (docs/FORMAT.md): header bytes, coordinate tables, per tile its
    box numbers and entry fields, and the streams' bytes."""
    blob = open(path, 'rb').read()
    tiles = struct.unpack_from('<I', blob, 8)[0]
    (nx, ny), pos = varints(blob, 104, 2)
    tables = blob[pos:pos + 8 * (nx + ny)]
    pos += 8 * (nx + ny)
    boxes = []
    for _ in range(tiles):
        fields, pos = varints(blob, pos, 5)
        boxes.append(fields)
    pos += 4
    entries = []
    for fields in boxes:
        z = struct.unpack_from('<2f', blob, pos)
        (own, halo_points, offset, count), p = varints(blob, pos + 8, 4)
        levels = []
        for _ in range(count):
            (level_bytes, level_points), p = varints(blob, p, 2)
            levels.append([level_bytes, level_points, struct.unpack_from('<f', blob, p)[0]])
            p += 4
        trailing, p = varint(blob, p)
        entries.append(dict(z=list(z), own=own, halo=halo_points, offset=offset, levels=levels, trailing=trailing))
        pos += fields[4]
    return dict(header=bytearray(blob[:104]), nx=nx, ny=ny, tables=tables, boxes=[b[:4] for b in boxes],
                entries=entries, streams=bytearray(blob[pos:]))

def put_varint(value):
    out = b''
    while True:
        byte = value & 0x7f
        value >>= 7
        if value:
            out += bytes([byte | 0x80])
        else:
            return out + bytes([byte])

def assemble(c, dst):
    """The container of the parts c (parse), every CRC and size made right again."""
    import zlib
    entries = []
    for e in c['entries']:
        body = struct.pack('<2f', *e['z']) + b''.join(put_varint(v) for v in (e['own'], e['halo'], e['offset'],
                                                                               len(e['levels'])))
        for level_bytes, level_points, spacing in e['levels']:
            body += put_varint(level_bytes) + put_varint(level_points) + struct.pack('<f', spacing)
        body += put_varint(e['trailing'])
        entries.append(body + struct.pack('<I', zlib.crc32(body)))
    directory = put_varint(c['nx']) + put_varint(c['ny']) + c['tables']
    for box, entry in zip(c['boxes'], entries):
        directory += b''.join(put_varint(v) for v in list(box) + [len(entry)])
    directory += struct.pack('<I', zlib.crc32(directory))
    header = c['header']
    struct.pack_into('<IQ', header, 8, len(c['boxes']), len(directory))
    struct.pack_into('<I', header, 100, zlib.crc32(bytes(header[:100])))
    open(dst, 'wb').write(bytes(header) + directory + b''.join(entries) + bytes(c['streams']))

def forge(src, dst, what):
    """src with one impossible value, its CRCs right: a header field, a tile's box or entry field."""
    c = parse(src)
    h, e0, e1 = c['header'], c['entries'][0], c['entries'][1]
    if what == 'level_size':  # tile 0's last level a byte shorter, the byte moved to its trailing bytes
        e0['levels'][-1][0] -= 1
        e0['trailing'] += 1
    elif what == 'fewer_levels':  # tile 0's last level left out of its entry, its bytes moved to the trailing ones
        e0['trailing'] += e0['levels'].pop()[0]
    elif what == 'no_levels':
        e1['trailing'] += sum(l[0] for l in e1['levels'])
        e1['levels'] = []
    elif what == 'nan_error':
        struct.pack_into('<d', h, 28, float('nan'))
    elif what == 'negative_error':
        struct.pack_into('<d', h, 28, -1e-4)
    elif what == 'nan_diagonal':
        struct.pack_into('<d', h, 36, float('nan'))
    elif what == 'negative_diagonal':
        struct.pack_into('<d', h, 36, -struct.unpack_from('<d', h, 36)[0])
    elif what == 'inverted_box':
        lo, hi = struct.unpack_from('<d', h, 52)[0], struct.unpack_from('<d', h, 76)[0]
        struct.pack_into('<d', h, 52, hi)
        struct.pack_into('<d', h, 76, lo)
    elif what == 'nan_box':
        struct.pack_into('<d', h, 60, float('nan'))
    elif what == 'flags':
        struct.pack_into('<H', h, 6, 4)
    elif what == 'zero_width':
        c['boxes'][0][2] = 0
    elif what == 'duplicate':
        c['boxes'][1] = list(c['boxes'][0])
    elif what == 'overlap':  # tile 0's box one coordinate wider, over tile 1's
        c['boxes'][0][2] += 1
    elif what == 'backwards':
        e1['offset'] -= 1
    elif what == 'z_range':
        e0['z'] = [e0['z'][1], e0['z'][0] - 1.0]
    else:
        raise SystemExit('unknown forgery ' + what)
    assemble(c, dst)

def chunk_length(src, dst):
    """src with the length of tile 0's last level chunk grown by 4096 (its payload's CRC still right)."""
    blob = bytearray(open(src, 'rb').read())
    _, start, size, _, _, _ = index(src)[0][0]
    pos, last = start + struct.unpack_from('<I', blob, start + 8)[0], None
    while pos < start + size:
        if blob[pos] == ord('L'):
            last = pos
        pos += 9 + struct.unpack_from('<I', blob, pos + 1)[0]
    struct.pack_into('<I', blob, last + 1, struct.unpack_from('<I', blob, last + 1)[0] + 4096)
    open(dst, 'wb').write(bytes(blob))

def level_byte(path, tile):
    """A byte 20 bytes into the first level chunk of the tile's stream (in its coded bytes)."""
    _, start, _, levels, _, _ = index(path)[0][int(tile)]
    emit([('offset', start + levels[0][0] + 20)])

def flip(src, dst, offset):
    blob = bytearray(open(src, 'rb').read())
    blob[int(offset)] ^= 0x40
    open(dst, 'wb').write(bytes(blob))

def cut(src, dst, size):
    open(dst, 'wb').write(open(src, 'rb').read()[:int(size)])

globals()[sys.argv[1]](*sys.argv[2:])
EOF2

# tool TOOL ARGS...: runs it, expects success and one stdout line, kept in OUT/last.out.
tool ()
{
  run "$@"
  expect_success
  [ "$(grep -c . "$LOG/stdout")" -eq 1 ] || fail "expected one line on stdout"
  cp "$LOG/stdout" "$WORK/last.out"
}
last () { key "$1" "$WORK/last.out"; }

py cloud "$IN/plane.pcd"
case "$CASE" in
  help)
    run "$ENCODE" -h
    expect_success
    grep -q -- '-tile_points' "$LOG/stdout" "$LOG/stderr" || fail "help does not mention -tile_points"
    run "$DECODE" --help
    expect_success
    grep -q -- '-view_point' "$LOG/stdout" "$LOG/stderr" || fail "help does not mention -view_point"
    ;;
  roundtrip)
    tool "$ENCODE" "$IN/plane.pcd" "$OUT/p.ppsst" -tile_size 2
    [ "$(last tiles)" = 9 ] || fail "a 6 x 6 plane in tiles of 2 is not 9 tiles"
    [ "$(last input_points)" = 14400 ] || fail "input_points is not 14400"
    tool "$DECODE" "$OUT/p.ppsst" "$OUT/all.pcd"
    [ "$(last tiles_read)" = 9 ] || fail "a full decode did not read every tile"
    [ "$(last bytes_read)" = "$(last container_bytes)" ] || fail "a full decode did not read every byte"
    py summary "$OUT/all.pcd"
    [ "$(info tiles)" = 9 ] || fail "the decoded points come from $(info tiles) tiles"
    n=$(info points)
    [ "$n" -gt 12960 ] && [ "$n" -lt 16560 ] || fail "$n decoded points for 14400 input points"
    run "$INFO" "$OUT/p.ppsst"
    expect_success
    grep -q 'tiled ppss container, version 3' "$LOG/stdout" || fail "ppss_info does not describe the container"
    [ "$(grep -c '^  [0-9]' "$LOG/stdout")" = 9 ] || fail "ppss_info does not list 9 tiles"
    # A tile's stream refines only near its own box (the refine region of formats 5 and 6), and ppss_info says so.
    py extract "$OUT/p.ppsst" 4 "$OUT/t4.ppss"
    run "$INFO" "$OUT/t4.ppss"
    expect_success
    grep -q 'format version 8' "$LOG/stdout" || fail "a tile's stream is not format 8"
    grep -q 'refine region .* within 1.5 rho' "$LOG/stdout" || fail "ppss_info does not show the tile's refine region"
    # A version-1 container (the same tiles, one index of whole entries) decodes to the same points.
    py version_one "$OUT/p.ppsst" "$OUT/v1.ppsst"
    tool "$DECODE" "$OUT/v1.ppsst" "$OUT/v1.pcd"
    cmp "$OUT/v1.pcd" "$OUT/all.pcd" >&2 || fail "the version-1 container decodes to other points"
    run "$INFO" "$OUT/v1.ppsst"
    expect_success
    grep -q 'tiled ppss container, version 1' "$LOG/stdout" || fail "ppss_info does not read version 1"
    tool "$DECODE" "$OUT/p.ppsst" "$OUT/l0.pcd" -level 0
    py summary "$OUT/l0.pcd"
    [ "$(info max_level)" = 0 ] || fail "-level 0 decoded level $(info max_level)"
    [ "$(last bytes_read)" -lt "$(last container_bytes)" ] || fail "-level 0 read the whole container"
    ;;
  deterministic)
    tool "$ENCODE" "$IN/plane.pcd" "$OUT/a.ppsst" -tile_points 3000 -jobs 1
    tool "$ENCODE" "$IN/plane.pcd" "$OUT/b.ppsst" -tile_points 3000 -jobs 3
    cmp "$OUT/a.ppsst" "$OUT/b.ppsst" >&2 || fail "-jobs 3 wrote another container"
    py halves "$IN/h1.pcd" "$IN/h2.pcd"
    tool "$ENCODE" "$IN/h1.pcd" "$IN/h2.pcd" "$OUT/c.ppsst" -tile_points 3000
    cmp "$OUT/a.ppsst" "$OUT/c.ppsst" >&2 || fail "two files of one cloud wrote another container"
    ;;
  out_of_core)
    # -tile_size reads the inputs in chunks into scratch files: the container is the in-memory one.
    py ascii_pcd "$IN/ascii.pcd"
    py binary_ply "$IN/plane.ply"
    for input in plane.pcd ascii.pcd plane.ply; do
      tool "$ENCODE" "$IN/$input" "$OUT/chunked.ppsst" -tile_size 2
      [ "$(last out_of_core)" = 1 ] || fail "$input: -tile_size did not bin out of core"
      tool "$ENCODE" "$IN/$input" "$OUT/memory.ppsst" -tile_size 2 -in_memory
      [ "$(last out_of_core)" = 0 ] || fail "$input: -in_memory binned out of core"
      cmp "$OUT/chunked.ppsst" "$OUT/memory.ppsst" >&2 || fail "$input: out of core and in memory differ"
      [ "$(ls -A "$OUT" | grep -c scratch)" = 0 ] || fail "$input: a scratch directory is left in out/"
      mv "$OUT/chunked.ppsst" "$IN/$input.ppsst"
      rm -f "$OUT/memory.ppsst"
    done
    cmp "$IN/plane.pcd.ppsst" "$IN/plane.ply.ppsst" >&2 || fail "the PLY and the PCD of one cloud differ"
    cmp "$IN/plane.pcd.ppsst" "$IN/ascii.pcd.ppsst" >&2 || fail "the ascii and the binary PCD of one cloud differ"
    # Several files are one cloud out of core too (every file read, in order).
    py halves "$IN/h1.pcd" "$IN/h2.pcd"
    tool "$ENCODE" "$IN/h1.pcd" "$IN/h2.pcd" "$OUT/halves.ppsst" -tile_size 2
    cmp "$OUT/halves.ppsst" "$IN/plane.pcd.ppsst" >&2 || fail "two files of one cloud out of core wrote another container"
    rm -f "$OUT/halves.ppsst"
    mkdir "$WORK/scratch"
    tool "$ENCODE" "$IN/plane.pcd" "$OUT/s.ppsst" -tile_size 2 -scratch "$WORK/scratch"
    cmp "$OUT/s.ppsst" "$IN/plane.pcd.ppsst" >&2 || fail "-scratch changed the container"
    [ -d "$WORK/scratch" ] && [ -z "$(ls -A "$WORK/scratch")" ] || fail "-scratch DIR is not left empty"
    ;;
  region)
    tool "$ENCODE" "$IN/plane.pcd" "$OUT/p.ppsst" -tile_size 2
    roi="1000,2000,0,1001.5,2001.5,100"
    tool "$DECODE" "$OUT/p.ppsst" "$OUT/roi.pcd" -roi "$roi"
    py roi_bytes "$OUT/p.ppsst" ${roi//,/ }
    [ "$(last bytes_read)" = "$(info bytes)" ] || fail "read $(last bytes_read) bytes, the region needs $(info bytes)"
    [ "$(last tiles_read)" = "$(info tiles)" ] || fail "read $(last tiles_read) tiles, the region reaches $(info tiles)"
    [ "$(info tiles)" -lt "$(info all)" ] || fail "the region reaches every tile"
    py inside "$OUT/roi.pcd" ${roi//,/ }
    [ "$(info inside)" = 1 ] || fail "a decoded point is outside the region"
    [ "$(info points)" -gt 800 ] || fail "only $(info points) points in a quarter of the plane"
    # A view from far away reads coarser levels than a full decode.
    tool "$DECODE" "$OUT/p.ppsst" "$OUT/far.pcd" -view_point 1003,2003,500 -view_angle 0.0005
    far=$(last bytes_read)
    tool "$DECODE" "$OUT/p.ppsst" "$OUT/near.pcd" -view_point 1003,2003,10.5 -view_angle 0.0005
    near=$(last bytes_read)
    [ "$far" -lt "$near" ] || fail "a far view read $far bytes, a near one $near"
    ;;
  bad_input)
    run "$ENCODE" "$IN/plane.pcd" "$OUT/p.ppsst"
    expect_clean_failure
    run "$ENCODE" "$IN/plane.pcd" "$OUT/p.ppsst" -tile_size 2 -tile_points 3000
    expect_clean_failure
    run "$ENCODE" "$IN/plane.pcd" "$OUT/p.ppss" -tile_size 2
    expect_clean_failure
    run "$ENCODE" "$IN/plane.pcd" "$IN/missing.pcd" "$OUT/p.ppsst" -tile_size 2
    expect_clean_failure
    tool "$ENCODE" "$IN/plane.pcd" "$IN/p.ppsst" -tile_size 2
    py flip "$IN/p.ppsst" "$IN/bad_header.ppsst" 30
    run "$DECODE" "$IN/bad_header.ppsst" "$OUT/x.pcd"
    expect_clean_failure
    grep -q 'corrupt' "$LOG/stderr" || fail "a damaged header is not called corrupt"
    py flip "$IN/p.ppsst" "$IN/bad_index.ppsst" 150
    run "$DECODE" "$IN/bad_index.ppsst" "$OUT/x.pcd"
    expect_clean_failure
    run "$INFO" "$IN/bad_index.ppsst"
    expect_clean_failure
    py cut "$IN/p.ppsst" "$IN/cut.ppsst" 3000
    run "$DECODE" "$IN/cut.ppsst" "$OUT/x.pcd"
    expect_clean_failure
    py cut "$IN/p.ppsst" "$IN/cut_index.ppsst" 120
    run "$DECODE" "$IN/cut_index.ppsst" "$OUT/x.pcd"
    expect_clean_failure
    run "$DECODE" "$IN/plane.pcd" "$OUT/x.pcd"
    expect_clean_failure
    grep -q 'not a ppss container' "$LOG/stderr" || fail "a PCD is not refused as not a container"
    run "$DECODE" "$IN/p.ppsst" "$OUT/x.pcd" -roi 1,2,3
    expect_clean_failure
    run "$DECODE" "$IN/p.ppsst" "$OUT/x.pcd" -level 1 -view_point 0,0,0
    expect_clean_failure
    ;;
  forged_index)
    # Impossible index values with every CRC right: refused by name, never decoded (docs/FORMAT.md, "Checks").
    tool "$ENCODE" "$IN/plane.pcd" "$IN/p.ppsst" -tile_size 2
    # Each forgery and a word its refusal names.
    for forgery in level_size:level fewer_levels:levels no_levels:levels nan_error:'error bound' negative_error:'error bound' \
                   nan_diagonal:diagonal negative_diagonal:diagonal inverted_box:box nan_box:box flags:flags \
                   zero_width:'wider than 0' duplicate:'not after' overlap:overlap backwards:stream z_range:'z range'; do
      what=${forgery%%:*}
      word=${forgery#*:}
      py forge "$IN/p.ppsst" "$IN/$what.ppsst" "$what"
      run "$DECODE" "$IN/$what.ppsst" "$OUT/x.pcd"
      expect_clean_failure
      grep -q "$word" "$LOG/stderr" || fail "$what: the refusal does not name the $word"
      run "$INFO" "$IN/$what.ppsst"
      expect_clean_failure
      grep -q "$word" "$LOG/stderr" || fail "$what: ppss_info's refusal does not name the $word"
    done
    ;;
  corrupt_tile)
    # A level chunk's length grown (its payload's CRC right) reads as a cut stream: an error, not fewer
    # points; ppss_info reads every tile's stream and says so too.
    tool "$ENCODE" "$IN/plane.pcd" "$IN/p.ppsst" -tile_size 2
    py chunk_length "$IN/p.ppsst" "$IN/long.ppsst"
    run "$DECODE" "$IN/long.ppsst" "$OUT/x.pcd"
    expect_clean_failure
    grep -q 'tile 0' "$LOG/stderr" || fail "the corrupt tile is not named"
    run "$INFO" "$IN/long.ppsst"
    expect_clean_failure
    grep -q 'tile 0' "$LOG/stderr" || fail "ppss_info does not name the corrupt tile"
    # A flip inside a tile's stream (past the index): ppss_info checks the chunk's CRC.
    py level_byte "$IN/p.ppsst" 4
    py flip "$IN/p.ppsst" "$IN/flipped.ppsst" "$(info offset)"
    run "$INFO" "$IN/flipped.ppsst"
    expect_clean_failure
    grep -q 'corrupt' "$LOG/stderr" || fail "a flipped stream byte is not called corrupt by ppss_info"
    ;;
  degenerate)
    # A flat cloud in small tiles: the corner tiles' base sets are sparse, coded at a finer base.
    py flat "$IN/flat.pcd" 5000
    tool "$ENCODE" "$IN/flat.pcd" "$OUT/f.ppsst" -tile_size 0.3
    [ "$(last tiles)" = 16 ] || fail "a unit square in tiles of 0.3 is not 16 tiles"
    tool "$DECODE" "$OUT/f.ppsst" "$OUT/f.pcd"
    [ "$(last tiles_read)" = 16 ] || fail "not every tile decoded"
    py summary "$OUT/f.pcd"
    [ "$(info tiles)" = 16 ] || fail "the decoded points come from $(info tiles) tiles"
    n=$(info points)
    [ "$n" -gt 3500 ] && [ "$n" -lt 6500 ] || fail "$n decoded points for 5000 input points"
    # A tile of 5 points far from the rest cannot be coded at any base: the remedy is this tool's.
    rm -rf "${OUT:?}"/*
    py island "$IN/island.pcd"
    run "$ENCODE" "$IN/island.pcd" "$OUT/i.ppsst" -tile_size 0.3
    [ "$RC" -ne 0 ] && [ "$RC" -lt 128 ] || fail "a 5-point tile: expected a clean failure, got $RC"
    [ -z "$(ls -A "$OUT")" ] || fail "a 5-point tile: output left behind"
    grep -q 'tile 16 (5 own' "$LOG/stderr" || fail "the tile that cannot be coded is not named"
    grep -q -- '-tile_size' "$LOG/stderr" || fail "the remedy does not name -tile_size"
    ! grep -q -- 'ppss_encode\|-rho\|-base_width' "$LOG/stderr" || fail "the remedy names another tool's options"
    # One point repeated has no extent: said so, by both encoders.
    py same "$IN/same.pcd" 5000
    for options in "-tile_size 1" "-tile_points 1000"; do
      run "$ENCODE" "$IN/same.pcd" "$OUT/s.ppsst" $options
      [ "$RC" -ne 0 ] && [ "$RC" -lt 128 ] || fail "$options: expected a clean failure, got $RC"
      grep -q 'no extent' "$LOG/stderr" || fail "$options: identical points are not said to have no extent"
      ! grep -q 'error bound' "$LOG/stderr" || fail "$options: identical points blamed on the error bound"
      [ -z "$(ls -A "$OUT")" ] || fail "$options: output left behind"
    done
    run "$PPSS_ENCODE" "$IN/same.pcd" "$OUT/s.ppss"
    [ "$RC" -ne 0 ] && [ "$RC" -lt 128 ] || fail "ppss_encode: expected a clean failure, got $RC"
    grep -q 'no extent' "$LOG/stderr" || fail "ppss_encode does not say that identical points have no extent"
    ;;
  bad_lists)
    tool "$ENCODE" "$IN/plane.pcd" "$IN/p.ppsst" -tile_size 2
    run "$DECODE" "$IN/p.ppsst" "$OUT/x.pcd" -view_angle 0.01
    expect_clean_failure
    grep -q -- '-view_point' "$LOG/stderr" || fail "-view_angle alone does not ask for -view_point"
    for roi in 1000,2000,0,1001,2001,100, ,1000,2000,0,1001,2001,100 1000,2000,,0,1001,2001; do
      run "$DECODE" "$IN/p.ppsst" "$OUT/x.pcd" -roi "$roi"
      expect_clean_failure
    done
    run "$DECODE" "$IN/p.ppsst" "$OUT/x.pcd" -view_point 1003,2003,500,
    expect_clean_failure
    run "$PPSS_ENCODE" "$IN/plane.pcd" "$OUT/x.ppss" -color_error 3,
    expect_clean_failure
    # The library's thread limit (max_threads), as every other tool takes it.
    run "$ENCODE" "$IN/plane.pcd" "$OUT/t.ppsst" -tile_size 2 -threads 1000
    expect_clean_failure
    grep -q 'thread count in \[0, 256\]' "$LOG/stderr" || fail "ppss_tile_encode -threads 1000: $(cat "$LOG/stderr")"
    run "$DECODE" "$IN/p.ppsst" "$OUT/x.pcd" -threads 1000
    expect_clean_failure
    grep -q 'thread count in \[0, 256\]' "$LOG/stderr" || fail "ppss_tile_decode -threads 1000: $(cat "$LOG/stderr")"
    ;;
  *)
    fail "unknown case $CASE"
    ;;
esac
echo "PASS: $CASE"
