#!/bin/bash
# SPDX-License-Identifier: BSD-3-Clause
# Command-line behaviour of ppss_stream_demo IN.ppss [-chunk N] [-level k] [-threads n]: one key=value
# line per level as it becomes ready (level, bytes, points, seconds), then a summary line.
# Usage: ppss_stream_demo_cases.sh CASE PPSS_STREAM_DEMO PPSS_ENCODE PPSS_DECODE DATA_DIR
CASE=$1
DEMO=$2
ENCODE=$3
DECODE=$4
DATA=$5
source "$(dirname "$0")/tool_test_lib.sh"

# The stream of bunny_small (in in/) and ppss_decode's key=value line of it.
make_stream ()
{
  run "$ENCODE" "$DATA/bunny_small.pcd" "$IN/s.ppss" -error 3e-4
  expect_success
  run "$DECODE" "$IN/s.ppss" "$WORK/s.pcd"
  expect_success
  cp "$LOG/stdout" "$WORK/decode.out"
}

# level_field K FIELD: FIELD of the demo's line for level K.
level_field ()
{
  grep "^level=$1 " "$LOG/stdout" >"$WORK/line" || fail "no line for level $1"
  key "$2" "$WORK/line"
}

case "$CASE" in
  help)
    for flag in -h --help; do
      run "$DEMO" $flag
      expect_success
      cat "$LOG/stdout" "$LOG/stderr" >"$LOG/all"
      grep -q 'Usage' "$LOG/all" || fail "no usage text"
      for option in -chunk -level -threads; do
        grep -q -- "$option" "$LOG/all" || fail "the help does not mention $option"
      done
    done
    ;;
  missing_input)
    run "$DEMO" "$IN/none.ppss"
    expect_clean_failure
    ;;
  garbage_input)
    make_garbage "$IN/garbage.ppss"
    run "$DEMO" "$IN/garbage.ppss"
    expect_clean_failure
    grep -q 'not a ppss stream' "$LOG/stderr" || fail "the message does not say it is not a stream"
    ;;
  bad_options)
    make_stream
    for option in "-chunk 0" "-chunk x" "-level -2" "-threads -1" "-bogus 1"; do
      # shellcheck disable=SC2086  # option and value are two words
      run "$DEMO" "$IN/s.ppss" $option
      expect_clean_failure
    done
    run "$DEMO" "$IN/s.ppss" "$IN/s.ppss"
    expect_clean_failure
    ;;
  levels)
    make_stream
    levels=$(key levels_in_stream "$WORK/decode.out")
    points=$(key points "$WORK/decode.out")
    size=$(stat -c %s "$IN/s.ppss")
    for chunk in 1 4096 1000000; do
      run "$DEMO" "$IN/s.ppss" -chunk "$chunk" -threads 2
      expect_success
      [ "$(grep -c '^level=' "$LOG/stdout")" -eq $((levels + 1)) ] || fail "chunk $chunk: not one line per level"
      [ "$(key complete "$LOG/stdout")" = 1 ] || fail "chunk $chunk: not complete"
      [ "$(level_field "$levels" points)" = "$points" ] || fail "chunk $chunk: the last level is not ppss_decode's"
      [ "$(level_field "$levels" bytes)" = "$size" ] || fail "chunk $chunk: the last level was ready early"
      previous=0
      for k in $(seq 0 "$levels"); do
        b=$(level_field "$k" bytes)
        ! less_than "$b" "$previous" || fail "chunk $chunk: level $k ready after $b bytes, before level $((k - 1))"
        # byte by byte, each level has bytes of its own: it is ready after more than the one before
        [ "$chunk" -ne 1 ] || less_than "$previous" "$b" || fail "chunk 1: level $k ready with level $((k - 1))"
        previous=$b
      done
    done
    ;;
  truncated)
    make_stream
    head -c "$(($(stat -c %s "$IN/s.ppss") - 5))" "$IN/s.ppss" >"$IN/cut.ppss"
    run "$DEMO" "$IN/cut.ppss" -chunk 512
    expect_success
    [ "$(key complete "$LOG/stdout")" = 0 ] || fail "a cut stream reads as complete"
    less_than "$(key levels_ready "$LOG/stdout")" "$(($(key levels_wanted "$LOG/stdout") + 1))" ||
      fail "a cut stream has every level"
    head -c 60 "$IN/s.ppss" >"$IN/header.ppss"
    run "$DEMO" "$IN/header.ppss"
    expect_clean_failure
    grep -q 'before its base set' "$LOG/stderr" || fail "the message does not say where the stream ends"
    ;;
  *)
    fail "unknown case $CASE"
    ;;
esac
echo "ok: $CASE"
