#!/bin/bash
# SPDX-License-Identifier: BSD-3-Clause
# Command-line behaviour of ppss_view IN [IN2 ...] [-color MODE] [-screenshot OUT.png] [-size WxH]
# [-camera ...] [-point_size n]. The pictures are checked by decoding the PNG with Debian's python3.
# Usage: ppss_view_cases.sh CASE PPSS_VIEW DATA_DIR
CASE=$1
VIEW=$2
DATA=$3
source "$(dirname "$0")/tool_test_lib.sh"

PYTHON=/usr/bin/python3
[ -x "$PYTHON" ] || fail "$PYTHON is missing (Debian package python3)"

# run_display TOOL ARGS...: like run, on the current X display, or under xvfb-run when there is none.
run_display ()
{
  if [ -n "${DISPLAY:-}" ]; then
    run "$@"
  else
    command -v xvfb-run >/dev/null 2>&1 || fail "no DISPLAY and no xvfb-run (Debian packages xvfb, xauth)"
    # -a picks a free server number; starting at a random one keeps parallel runs apart.
    run xvfb-run -a -n $((100 + RANDOM % 800)) -s "-screen 0 1280x1024x24" "$@"
  fi
}

# png_stats FILE [key=value ...]: decode an 8-bit RGB/RGBA PNG and print key=value statistics.
# The background is the most frequent colour; "coloured" pixels differ from it and are saturated
# (max - min channel > 60), which leaves out the white labels. Cloud statistics cover the top
# (1 - bottom) of the picture, above the colour-scale strip; legend_* cover the bottom strip;
# left/right/centre count coloured cloud pixels in the halves and in the middle tenth of the width.
png_stats ()
{
  "$PYTHON" - "$@" <<'EOF'
import struct, sys, zlib
from collections import Counter
path = sys.argv[1]
opts = dict(a.split("=", 1) for a in sys.argv[2:])
bottom = float(opts.get("bottom", "0.2"))
data = open(path, "rb").read()
if data[:8] != b"\x89PNG\r\n\x1a\n":
    sys.exit("not a PNG")
pos, idat = 8, b""
while pos < len(data):
    length, kind = struct.unpack(">I4s", data[pos:pos + 8])
    chunk = data[pos + 8:pos + 8 + length]
    if kind == b"IHDR":
        width, height, depth, ctype = struct.unpack(">IIBB", chunk[:10])
    elif kind == b"IDAT":
        idat += chunk
    pos += 12 + length
print("width=%d height=%d" % (width, height))
if depth != 8 or ctype not in (2, 6):
    sys.exit("unsupported PNG (depth %d, colour type %d)" % (depth, ctype))
bpp = 3 if ctype == 2 else 4
raw, stride = zlib.decompress(idat), width * bpp
rows, prev, at = [], bytearray(stride), 0
for y in range(height):
    f, line = raw[at], bytearray(raw[at + 1:at + 1 + stride])
    at += 1 + stride
    for i in range(stride):
        a = line[i - bpp] if i >= bpp else 0
        b = prev[i]
        c = prev[i - bpp] if i >= bpp else 0
        if f == 1: line[i] = (line[i] + a) & 255
        elif f == 2: line[i] = (line[i] + b) & 255
        elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - c
            pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    rows.append(bytes(line))
    prev = line
pixels = lambda y: [tuple(rows[y][x * bpp:x * bpp + 3]) for x in range(width)]
counts = Counter()
for y in range(height):
    counts.update(pixels(y))
bg = counts.most_common(1)[0][0]
s = dict(background_fraction=counts[bg] / float(width * height), foreground=0, left=0, right=0, centre=0, blue=0, red=0,
         blue_x=0.0, red_x=0.0, legend=0, legend_blue_x=0.0, legend_red_x=0.0, legend_blue=0, legend_red=0)
colours = Counter()
cloud_rows = int(round(height * (1 - bottom)))
for y in range(height):
    for x, p in enumerate(pixels(y)):
        if max(abs(p[k] - bg[k]) for k in range(3)) <= 30:
            continue
        coloured = max(p) - min(p) > 60
        prefix = "" if y < cloud_rows else "legend_"
        if y < cloud_rows:
            s["foreground"] += 1
            if coloured:
                s["left" if x < width / 2 else "right"] += 1
                if 0.45 * width <= x < 0.55 * width:
                    s["centre"] += 1
                colours[(p[0] // 32, p[1] // 32, p[2] // 32)] += 1
        elif coloured:
            s["legend"] += 1
        if coloured and p[2] > p[0] + 60:
            s[prefix + "blue"] += 1
            s[prefix + "blue_x"] += x
        if coloured and p[0] > p[2] + 60:
            s[prefix + "red"] += 1
            s[prefix + "red_x"] += x
for prefix in ("", "legend_"):
    for hue in ("blue", "red"):
        n = s[prefix + hue]
        s[prefix + hue + "_x"] = s[prefix + hue + "_x"] / n if n else -1
# Distinct colours: coarse colour bins holding at least 1% of the coloured cloud pixels.
total = sum(colours.values())
s["colours"] = sum(1 for c in colours.values() if total and c >= 0.01 * total)
print(" ".join("%s=%s" % (k, ("%.4f" % v) if isinstance(v, float) else v) for k, v in s.items()))
EOF
}

# expect_picture FILE W H: the PNG exists, alone in out/, is W x H, has a background and a cloud.
expect_picture ()
{
  [ -s "$1" ] || fail "no picture written"
  local left
  left=$(ls -A "$OUT")
  [ "$left" = "$(basename "$1")" ] || fail "stray files beside the picture (no atomic write?): $left"
  file "$1" | grep -q "PNG image data, $2 x $3," || fail "not a $2 x $3 PNG: $(file "$1")"
  png_stats "$1" >"$OUT/stats" || fail "cannot decode $1"
  cat "$OUT/stats" >&2
  [ "$(value width "$OUT/stats")" = "$2" ] && [ "$(value height "$OUT/stats")" = "$3" ] ||
    fail "the PNG header does not say $2 x $3"
  local bg fg
  bg=$(value background_fraction "$OUT/stats")
  fg=$(value foreground "$OUT/stats")
  less_than 0.3 "$bg" || fail "hardly any background ($bg of the pixels)"
  less_than 2000 "$fg" || fail "blank picture: only $fg foreground pixels"
}

# A PCD with fields x y z level (level as uint32): a 60 x 60 grid over [-1, 1]^2 in the plane z = 0,
# level 0 for x < -1/3, 1 in the middle, 2 for x > 1/3.
make_level_grid ()
{
  awk 'BEGIN {
    n = 60
    printf "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z level\nSIZE 4 4 4 4\n"
    printf "TYPE F F F U\nCOUNT 1 1 1 1\nWIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA ascii\n", n * n, n * n
    for (j = 0; j < n; ++j)
      for (i = 0; i < n; ++i) {
        x = -1 + 2 * i / (n - 1); y = -1 + 2 * j / (n - 1)
        printf "%.6f %.6f 0 %d\n", x, y, (x < -1 / 3) ? 0 : (x > 1 / 3) ? 2 : 1
      }
  }' >"$1"
}

# make_big_cloud FILE N: an ASCII PCD of N points (x y z, level as uint32) on a wavy sphere.
make_big_cloud ()
{
  awk -v n="$2" 'BEGIN {
    printf "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z level\nSIZE 4 4 4 4\n"
    printf "TYPE F F F U\nCOUNT 1 1 1 1\nWIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA ascii\n", n, n
    golden = 3.14159265358979 * (3 - sqrt(5))
    for (i = 0; i < n; ++i) {
      z = 1 - 2 * (i + 0.5) / n; r = sqrt(1 - z * z); t = golden * i
      s = 1 + 0.05 * sin(7 * t) * r
      printf "%.5f %.5f %.5f %d\n", s * r * cos(t), s * r * sin(t), s * z, (i % 16 == 0) ? 0 : (i % 4 == 0) ? 1 : 2
    }
  }' >"$1"
}

case "$CASE" in
  help)
    run "$VIEW" -h
    expect_success
    cat "$LOG/stdout" "$LOG/stderr" >"$LOG/all"
    for word in ppss_view -color -screenshot -size -camera -point_size level displacement xvfb-run; do
      grep -q -- "$word" "$LOG/all" || fail "help does not mention $word"
    done
    run "$VIEW" --help
    expect_success
    ;;
  missing_input)
    run "$VIEW" "$IN/does_not_exist.pcd" -screenshot "$OUT/shot.png"
    expect_clean_failure
    grep -q "does_not_exist.pcd" "$LOG/stderr" || fail "the error does not name the file"
    ;;
  garbage_input)
    make_garbage "$IN/garbage.pcd"
    run "$VIEW" "$IN/garbage.pcd" -screenshot "$OUT/shot.png"
    expect_clean_failure
    ;;
  ppss_corrupt)
    # A stream cut inside its header, and a bad level suffix: clean failures naming the problem.
    printf 'PPSS\001' >"$IN/model.ppss"
    run "$VIEW" "$IN/model.ppss" -screenshot "$OUT/shot.png"
    expect_clean_failure
    grep -q "truncated" "$LOG/stderr" || fail "no 'truncated' message"
    run "$VIEW" "$IN/model.ppss@x" -screenshot "$OUT/shot.png"
    expect_clean_failure
    grep -q "STREAM.ppss@LEVEL" "$LOG/stderr" || fail "the bad level suffix is not explained"
    ;;
  ppss_levels)
    # Levels 0 and 3 of one stream side by side, coloured by level: the right viewport (all levels)
    # shows more colours than the left (the base set only, one colour).
    ENCODE=$4
    [ -x "$ENCODE" ] || fail "ppss_encode not given"
    run "$ENCODE" "$DATA/fandisk.pcd" "$IN/fandisk.ppss" -error 1e-3 -levels 3
    expect_success
    run_display "$VIEW" "$IN/fandisk.ppss@0" "$IN/fandisk.ppss" -color level -screenshot "$OUT/levels.png" \
      -size 800x400 -point_size 2
    expect_success
    grep -q "range \[0, 3\]" "$LOG/stdout" || fail "the level range is not [0, 3]"
    expect_picture "$OUT/levels.png" 800 400
    less_than 300 "$(value left "$OUT/stats")" || fail "no cloud in the left viewport"
    less_than "$(value left "$OUT/stats")" "$(value right "$OUT/stats")" || fail "level 0 is not sparser than all levels"
    ;;
  unknown_color)
    run "$VIEW" "$DATA/bunny.pcd" -color purple -screenshot "$OUT/shot.png"
    expect_clean_failure
    grep -q "purple" "$LOG/stderr" || fail "the error does not name the bad mode"
    ;;
  missing_field)
    # The second input lacks the field: the error names that file and lists the fields it has.
    make_level_grid "$IN/grid.pcd"
    run "$VIEW" "$IN/grid.pcd" "$DATA/bunny_small.pcd" -color level -screenshot "$OUT/shot.png"
    expect_clean_failure
    grep "bunny_small.pcd" "$LOG/stderr" | grep -q "level" || fail "the error does not name the file and field"
    grep -q "fields: x y z" "$LOG/stderr" || fail "the error does not list the fields the file has"
    run "$VIEW" "$IN/grid.pcd" -color displacement -screenshot "$OUT/shot.png"
    expect_clean_failure
    grep -q "fields: x y z level" "$LOG/stderr" || fail "the error does not list the fields the file has"
    ;;
  bad_options)
    for args in "-size 100" "-size 0x100" "-size 10x10x10" "-point_size 0" "-camera 10" "-camera a,b" \
                "-camera 1,2/3" "-screenshot $OUT/shot.jpg" "-color" "-range 1" "-range 2,1" "-range 0,nan" \
                "-color normal -range 0,1"; do
      # shellcheck disable=SC2086
      run "$VIEW" "$DATA/bunny_small.pcd" $args
      expect_clean_failure
    done
    ;;
  no_display)
    # Without an X display: one clear message pointing at xvfb-run, not VTK's abort.
    run env -u DISPLAY "$VIEW" "$DATA/bunny_small.pcd" -screenshot "$OUT/shot.png"
    expect_clean_failure
    grep -q "xvfb-run" "$LOG/stderr" || fail "the error does not suggest xvfb-run"
    ;;
  bunny_screenshot)
    run_display "$VIEW" "$DATA/bunny.pcd" -screenshot "$OUT/bunny.png" -size 640x480
    expect_success
    expect_picture "$OUT/bunny.png" 640 480
    # Default colouring of a plain xyz cloud is height: a colour scale is drawn below the cloud.
    less_than 200 "$(value legend "$OUT/stats")" || fail "no colour scale in the bottom strip"
    ;;
  two_inputs)
    run_display "$VIEW" "$DATA/bunny.pcd" "$DATA/bunny_small.pcd" -screenshot "$OUT/two.png" -size 800x400 \
      -camera 30,20
    expect_success
    expect_picture "$OUT/two.png" 800 400
    less_than 2000 "$(value left "$OUT/stats")" || fail "no cloud in the left viewport"
    less_than 300 "$(value right "$OUT/stats")" || fail "no cloud in the right viewport"
    # Two viewports, each cloud centred in its own half: the middle of the window stays empty.
    less_than "$(value centre "$OUT/stats")" 200 || fail "coloured pixels in the middle: not two side-by-side viewports"
    ;;
  level_colors)
    make_level_grid "$IN/grid.pcd"
    run_display "$VIEW" "$IN/grid.pcd" -screenshot "$OUT/level.png" -size 600x450 -point_size 3
    expect_success
    grep -q "range \[0, 2\]" "$LOG/stdout" || fail "the level range is not [0, 2]"
    expect_picture "$OUT/level.png" 600 450
    colours=$(value colours "$OUT/stats")
    [ "$colours" -ge 2 ] || fail "only $colours distinct foreground colour(s)"
    blue=$(value blue "$OUT/stats"); red=$(value red "$OUT/stats")
    less_than 1000 "$blue" && less_than 1000 "$red" || fail "expected blue and red regions (blue=$blue red=$red)"
    # Level 0 (x < -1/3, left from the default camera) is the low, blue end; level 2 the red end.
    less_than "$(value blue_x "$OUT/stats")" "$(value red_x "$OUT/stats")" || fail "blue (low) is not left of red (high)"
    # The scale below runs the same way: blue at its left, red at its right.
    less_than "$(value legend_blue_x "$OUT/stats")" "$(value legend_red_x "$OUT/stats")" ||
      fail "the colour scale does not run from blue (low) to red (high)"
    ;;
  big_cloud)
    make_big_cloud "$IN/big.pcd" 500000
    start=$(date +%s.%N)
    run_display "$VIEW" "$IN/big.pcd" -screenshot "$OUT/big.png"
    seconds=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }')
    expect_success
    echo "500000-point screenshot: $seconds s (target < 10 s, asserted < 30 s)" >&2
    expect_picture "$OUT/big.png" 1024 768
    less_than "$seconds" 30 || fail "the 500000-point screenshot took $seconds s"
    ;;
  interactive_starts)
    # Without -screenshot the window opens and waits for the user: still running after 5 s.
    if [ -n "${DISPLAY:-}" ]; then
      run timeout 5 "$VIEW" "$DATA/bunny_small.pcd"
    else
      command -v xvfb-run >/dev/null 2>&1 || fail "no DISPLAY and no xvfb-run (Debian packages xvfb, xauth)"
      run xvfb-run -a -n $((100 + RANDOM % 800)) -s "-screen 0 1280x1024x24" timeout 5 "$VIEW" "$DATA/bunny_small.pcd"
    fi
    [ "$RC" -eq 124 ] || fail "expected the viewer to be still running after 5 s (timeout status 124), got $RC"
    ;;
  *)
    fail "unknown case $CASE"
    ;;
esac
echo "PASS: ppss_view $CASE" >&2
