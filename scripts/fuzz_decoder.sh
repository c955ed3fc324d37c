#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
#
# Build the decoder's libFuzzer target and the tiled container reader's (fuzz/, clang with
# AddressSanitizer and UBSan) into build-fuzz/, replay the reproducers of fuzz/crashes/, fuzz the
# decoder for SECONDS (default 600) on a copy of fuzz/corpus, then the container reader for a quarter
# of that (at least 5 s) on a copy of fuzz/container_corpus. Exits non-zero when a fuzzer reports
# anything (crash, sanitizer report, failed check, leak, timeout, out-of-memory), when a reproducer
# reports again, or when the build fails. See fuzz/README.md.
#
#   bash scripts/fuzz_decoder.sh [SECONDS]
#
# Environment: FUZZ_BUILD_DIR (default build-fuzz), JOBS (default 2), FUZZ_CXX / FUZZ_CC (default
# clang++ / clang), FUZZ_ARGS (more libFuzzer options, e.g. "-use_value_profile=1 -seed=7"),
# PPSS_UNITY / PPSS_CCACHE (scripts/build_options.sh).
# Each run leaves in FUZZ_BUILD_DIR/fuzz-run/ (the decoder) and fuzz-run-container/: corpus/ (the seeds
# and what the run added), log.txt, and artifacts/ (the input of a report: crash-*, leak-*, timeout-*,
# oom-*).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

SECONDS_TO_RUN="${1:-600}"
if ! [[ "$SECONDS_TO_RUN" =~ ^[0-9]+$ ]] || [[ "$SECONDS_TO_RUN" -eq 0 ]]; then
  echo "usage: bash scripts/fuzz_decoder.sh [SECONDS] (a positive whole number; default 600)" >&2
  exit 2
fi
BUILD_DIR="${FUZZ_BUILD_DIR:-build-fuzz}"
JOBS="${JOBS:-2}"
FUZZ_CXX="${FUZZ_CXX:-clang++}"
FUZZ_CC="${FUZZ_CC:-clang}"

for tool in cmake "$FUZZ_CXX" "$FUZZ_CC"; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "[fuzz_decoder] $tool not found (bash scripts/install_deps.sh installs clang and libFuzzer)" >&2
    exit 1
  fi
done

# shellcheck source=scripts/build_options.sh
source scripts/build_options.sh "$ROOT"
start=$(date +%s)
if [[ ! -f "$BUILD_DIR/CMakeCache.txt" ]]; then
  echo "[fuzz_decoder] configure ${BUILD_DIR}/ (${FUZZ_CXX})"
  cmake -S fuzz -B "$BUILD_DIR" -DCMAKE_CXX_COMPILER="$FUZZ_CXX" -DCMAKE_C_COMPILER="$FUZZ_CC" "${PPSS_BUILD_OPTIONS[@]}"
fi
echo "[fuzz_decoder] build with ${JOBS} jobs"
cmake --build "$BUILD_DIR" --target fuzz_decoder fuzz_container --parallel "$JOBS"
echo "[fuzz_decoder] built in $(( $(date +%s) - start )) s"

# The reproducers of fixed bugs (fuzz/crashes/) first: each must run without a report.
mapfile -t reproducers < <(find fuzz/crashes -type f ! -name '*.md' 2>/dev/null | sort)
if [[ ${#reproducers[@]} -gt 0 ]]; then
  echo "[fuzz_decoder] replay ${#reproducers[@]} reproducers of fuzz/crashes/"
  if ! "$BUILD_DIR/fuzz_decoder" -rss_limit_mb=2048 -timeout=10 "${reproducers[@]}" >"$BUILD_DIR/replay.txt" 2>&1; then
    cat "$BUILD_DIR/replay.txt" >&2
    echo "[fuzz_decoder] FAILED: a reproducer of fuzz/crashes/ reports again" >&2
    exit 1
  fi
fi

# fuzz TARGET SEEDS RUN_DIR SECONDS: fuzzes TARGET on a copy of SEEDS; non-zero on any report.
fuzz () {
  local target=$1 seeds=$2 run_dir=$3 seconds=$4
  rm -rf "$run_dir"
  mkdir -p "$run_dir/corpus" "$run_dir/artifacts"
  cp "$seeds"/* "$run_dir/corpus/"
  local log="$run_dir/log.txt"
  echo "[fuzz_decoder] fuzzing $target for ${seconds} s on $(find "$run_dir/corpus" -type f | wc -l) seeds (log: $log)"
  local status=0
  # shellcheck disable=SC2086  # FUZZ_ARGS is a list of options
  "$BUILD_DIR/$target" -max_len=65536 -rss_limit_mb=2048 -timeout=10 -max_total_time="$seconds" \
    -print_final_stats=1 -artifact_prefix="$run_dir/artifacts/" ${FUZZ_ARGS:-} "$run_dir/corpus" \
    >"$log" 2>&1 || status=$?

  # The coverage lines of libFuzzer ("#N  INITED/pulse/DONE cov: C ft: F corp: ... exec/s: E") and its
  # final statistics.
  grep -E '^#[0-9]+[[:space:]]+(INITED|DONE)' "$log" || true
  grep -E '^#[0-9]+[[:space:]]+pulse' "$log" | tail -n 1 || true
  grep -E '^stat::' "$log" || true

  local artifacts
  artifacts=$(find "$run_dir/artifacts" -type f | sort)
  if [[ $status -ne 0 || -n "$artifacts" ]]; then
    echo "[fuzz_decoder] the fuzzer reported a problem (exit status ${status}):" >&2
    # The report: from the sanitizer's or libFuzzer's first line of it to the end of the log (without the
    # final statistics, printed above); the log's end when no such line is found.
    local report
    report=$(sed -n -E '/^(==[0-9]+==|.*runtime error:|fuzz_(decoder|container|points): check failed|INFO: a leak|SUMMARY:)/,$p' \
      "$log" | grep -v '^stat::' | head -n 150 || true)
    if [[ -n "$report" ]]; then
      printf '%s\n' "$report" >&2
    else
      tail -n 40 "$log" >&2
    fi
    for artifact in $artifacts; do
      echo "[fuzz_decoder] reproducer: $artifact (run: $BUILD_DIR/$target $artifact)" >&2
    done
    echo "[fuzz_decoder] FAILED after $(( $(date +%s) - start )) s" >&2
    exit 1
  fi
  echo "[fuzz_decoder] $target: no problem found in ${seconds} s; corpus grew to $(find "$run_dir/corpus" -type f | wc -l) inputs"
}

# UBSan's reports with their stack, as AddressSanitizer's.
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}"
fuzz fuzz_decoder fuzz/corpus "$BUILD_DIR/fuzz-run" "$SECONDS_TO_RUN"
container_seconds=$(( SECONDS_TO_RUN / 4 > 5 ? SECONDS_TO_RUN / 4 : 5 ))
fuzz fuzz_container fuzz/container_corpus "$BUILD_DIR/fuzz-run-container" "$container_seconds"
echo "[fuzz_decoder] done in $(( $(date +%s) - start )) s"
