#!/bin/bash
# SPDX-License-Identifier: BSD-3-Clause
# Helpers shared by the command-line tool tests (sourced, not run). Each test gets a fresh
# temporary directory: in/ for fixtures, out/ for what the tool writes, log/ for its stdout/stderr.

set -u

WORK=$(mktemp -d "${TMPDIR:-/tmp}/pcl_ppss_tool_test.XXXXXX") || { echo "FAIL: mktemp" >&2; exit 1; }
trap 'rm -rf "$WORK"' EXIT
IN="$WORK/in"
OUT="$WORK/out"
LOG="$WORK/log"
mkdir -p "$IN" "$OUT" "$LOG"
RC=0

fail ()
{
  echo "FAIL: $*" >&2
  for stream in stdout stderr; do
    if [ -s "$LOG/$stream" ]; then
      echo "---- tool $stream:" >&2
      head -n 40 "$LOG/$stream" >&2
    fi
  done
  exit 1
}

# run TOOL ARGS...: runs it with stdout and stderr captured, sets RC.
run ()
{
  echo "+ $*" >&2
  "$@" >"$LOG/stdout" 2>"$LOG/stderr"
  RC=$?
}

# The tool exited 0.
expect_success ()
{
  [ "$RC" -eq 0 ] || fail "expected exit status 0, got $RC"
}

# The tool failed cleanly: a non-zero status that is not a crash, one message (exactly one
# non-empty line over stdout and stderr together, on stderr, not counting the "> ..." progress
# lines of PCL's tools about steps that succeeded), and nothing left in out/.
expect_clean_failure ()
{
  [ "$RC" -ne 0 ] || fail "expected a non-zero exit status, got 0"
  [ "$RC" -lt 128 ] || fail "the tool crashed (exit status $RC)"
  local lines
  lines=$(cat "$LOG/stdout" "$LOG/stderr" | grep -v '^> ' | grep -c .)
  [ "$lines" -eq 1 ] || fail "expected one message, got $lines lines of output"
  grep -v '^> ' "$LOG/stderr" | grep -q . || fail "expected the message on stderr"
  local left
  left=$(ls -A "$OUT")
  [ -z "$left" ] || fail "output left behind after a failure: $left"
  echo "ok, rc=$RC: $(cat "$LOG/stderr")" >&2
}

# The help text: status 0, and a usage line naming the tool and its options.
expect_help ()
{
  expect_success
  cat "$LOG/stdout" "$LOG/stderr" >"$LOG/all"
  grep -q -- "$1" "$LOG/all" || fail "help does not mention $1"
  grep -q -- "-width" "$LOG/all" || fail "help does not mention -width"
  grep -q -- "-threads" "$LOG/all" || fail "help does not mention -threads"
}

# expect_renamed NAME OLD NEW VALUE TOOL ARGS...: an option renamed in this release. TOOL ARGS OLD VALUE
# succeeds with the one stderr line "NAME: OLD is deprecated; use NEW"; OLD with NEW, or OLD twice,
# is refused with one message (the first naming both). out/ is emptied after the success.
expect_renamed ()
{
  local name=$1 old=$2 new=$3 value=$4
  shift 4
  run "$@" "$old" "$value"
  expect_success
  grep -qxF -- "$name: $old is deprecated; use $new" "$LOG/stderr" || fail "no deprecation line for $old"
  [ "$(grep -c 'deprecated' "$LOG/stderr")" -eq 1 ] || fail "the deprecation of $old is not one line"
  rm -rf "${OUT:?}"/*
  run "$@" "$old" "$value" "$new" "$value"
  expect_clean_failure
  grep -q -- "$old and $new" "$LOG/stderr" || fail "giving both $old and $new is not refused by name"
  run "$@" "$old" "$value" "$old" "$value"
  expect_clean_failure
}

# write_pcd FILE < "x y z" lines: an ASCII PCD of pcl::PointXYZ (values may be nan).
write_pcd ()
{
  local body count
  body=$(cat)
  count=$(printf '%s\n' "$body" | grep -c .)
  {
    printf '# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n'
    printf 'COUNT 1 1 1\nWIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA ascii\n' "$count" "$count"
    [ "$count" -gt 0 ] && printf '%s\n' "$body"
  } >"$1"
}

# grid_points N: "x y z" of an N x N grid over [-1, 1]^2 on the paraboloid z = 0.3 (x^2 + y^2).
grid_points ()
{
  awk -v n="$1" 'BEGIN {
    for (j = 0; j < n; ++j)
      for (i = 0; i < n; ++i) {
        x = -1 + 2 * i / (n - 1); y = -1 + 2 * j / (n - 1)
        printf "%.7f %.7f %.7f\n", x, y, 0.3 * (x * x + y * y)
      }
  }'
}

# Fixtures, made at run time.
make_grid_cloud () { grid_points 30 | write_pcd "$1"; }
make_nan_cloud () { { grid_points 30; printf 'nan nan nan\n0.5 nan 0.1\nnan 0.2 0.3\n'; } | write_pcd "$1"; }
make_empty_cloud () { : | write_pcd "$1"; }
make_garbage () { printf 'this is not a point cloud\n\001\002\003 garbage %s\n' "$(date +%s)" >"$1"; }

# value KEY FILE: the value of KEY in a line of key=value pairs.
value ()
{
  tr ' ' '\n' <"$2" | awk -F= -v key="$1" '$1 == key { print $2; found = 1 } END { exit !found }'
}

# less_than A B: A < B as numbers.
less_than ()
{
  awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 < b + 0) }'
}

# ---- A case script's python3 helper and the codec tools (ppss_encode, ppss_decode) ----------------
# A script that writes a python3 helper (struct only, importing pcd_tool.py from this directory) sets
# PYTHON and PY_HELPER (the helper's path in $WORK); one that runs ppss_encode and ppss_decode sets
# ENCODE and DECODE.

# py COMMAND ARGS...: the helper's key=value line, in $WORK/info.
py ()
{
  PCD_TOOL_DIR="$(dirname "$0")" "$PYTHON" "$PY_HELPER" "$@" >"$WORK/info" 2>"$WORK/info.err" ||
    fail "$(basename "$PY_HELPER") $* failed: $(cat "$WORK/info" "$WORK/info.err")"
  echo "  $*: $(cat "$WORK/info")" >&2
}

# info KEY: a value of the last py.
info ()
{
  value "$1" "$WORK/info" || fail "$(basename "$PY_HELPER") gave no $1: $(cat "$WORK/info")"
}

# key KEY FILE.out: a value of a kept key=value line.
key ()
{
  value "$1" "$2" || fail "$2 has no $1"
}

# encode IN OUT.ppss ARGS...: a successful ppss_encode, its key=value line kept in OUT.ppss.out.
encode ()
{
  run "$ENCODE" "$@"
  expect_success
  [ -s "$2" ] || fail "ppss_encode wrote no $2"
  [ "$(grep -c . "$LOG/stdout")" -eq 1 ] || fail "expected one line on stdout"
  cp "$LOG/stdout" "$2.out"
}

# decode IN.ppss OUT ARGS...: a successful ppss_decode, its key=value line kept in OUT.out.
decode ()
{
  run "$DECODE" "$@"
  expect_success
  [ -s "$2" ] || fail "ppss_decode wrote no $2"
  [ "$(grep -c . "$LOG/stdout")" -eq 1 ] || fail "expected one line on stdout"
  cp "$LOG/stdout" "$2.out"
}
