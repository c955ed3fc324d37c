#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
#
# The whole test suite: install the dependencies, build (a unity build with ccache:
# scripts/build_options.sh), run CTest's tool, Python, packaging, style and docs tests, run the unit
# tests and the tools' hostile-input cases in an ASan + UBSan build, fuzz the decoder for 60 s and the
# container reader for 15 s, then build the project and a downstream package in a colcon workspace.
# Exits non-zero when any step fails.
#
# Environment: TEST_TIMEOUT (seconds per CTest test, default 900), CTEST_JOBS (default 2),
# PPSS_RUN_SANITIZERS (default 1: the sanitizer step, scripts/run_sanitizers.sh; 0 skips it).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

start=$(date +%s)
bash scripts/install_deps.sh
bash scripts/build.sh

log="$(mktemp)"
trap 'rm -f "$log"' EXIT

# The unit tests (label unit) run once, in the sanitizer step below, under ASan + UBSan; here the
# rest (the tools' cases, the Python package, packaging, style and docs checks). Without the
# sanitizer step, everything runs here.
status=0
ctest_select=()
if [[ "${PPSS_RUN_SANITIZERS:-1}" == "1" ]]; then
  ctest_select=(-LE '^unit$')
fi
echo "[run_tests] ctest ${ctest_select[*]}"
ctest_start=$(date +%s)
ctest --test-dir build --output-on-failure -j"${CTEST_JOBS:-2}" --timeout "${TEST_TIMEOUT:-900}" \
  "${ctest_select[@]}" 2>&1 | tee "$log" || status=1
echo "[run_tests] ctest took $(( $(date +%s) - ctest_start )) s"
# CTest's summary: "NN% tests passed, F tests failed out of T".
summary="$(grep -E '^[0-9]+% tests passed, [0-9]+ tests? failed out of [0-9]+' "$log" | tail -n 1 || true)"
if [[ -n "$summary" ]]; then
  failed=$(sed -E 's/.* ([0-9]+) tests? failed out of ([0-9]+).*/\1/' <<<"$summary")
  total=$(sed -E 's/.* ([0-9]+) tests? failed out of ([0-9]+).*/\2/' <<<"$summary")
else
  echo "[run_tests] ctest printed no summary" >&2
  failed=1
  total=1
  status=1
fi
if [[ "$total" -eq 0 ]]; then
  echo "[run_tests] ctest ran no test" >&2
  status=1
fi
passed=$(( total - failed ))

# The unit tests and the hostile-input cases under AddressSanitizer, LeakSanitizer and UBSan
# (build-asan/: the library and the tools instrumented, the tests' objects from ccache). A default
# step; PPSS_RUN_SANITIZERS=0 skips it (and the unit tests then run in the step above).
if [[ "${PPSS_RUN_SANITIZERS:-1}" == "1" ]]; then
  echo "[run_tests] sanitizer suite (ASan + UBSan)"
  san_start=$(date +%s)
  san_log="$(mktemp)"
  san_status=0
  bash scripts/run_sanitizers.sh 2>&1 | tee "$san_log" || san_status=1
  # Its CTest runs' summaries count in the totals, test by test.
  while read -r san_failed san_total; do
    passed=$(( passed + san_total - san_failed ))
    failed=$(( failed + san_failed ))
  done < <(grep -E '^[0-9]+% tests passed, [0-9]+ tests? failed out of [0-9]+' "$san_log" |
           sed -E 's/.* ([0-9]+) tests? failed out of ([0-9]+).*/\1 \2/')
  if [[ $san_status -ne 0 ]]; then
    # A failed build (or a run without a summary) counts once.
    grep -qE 'tests? failed out of' "$san_log" || failed=$(( failed + 1 ))
    status=1
  fi
  rm -f "$san_log"
  echo "[run_tests] sanitizer suite took $(( $(date +%s) - san_start )) s"
fi

# The decoder's fuzz target, then the container reader's, for a bounded time (scripts/fuzz_decoder.sh;
# longer runs: see fuzz/README.md).
echo "[run_tests] decoder and container-reader fuzzing (60 s + 15 s)"
if bash scripts/fuzz_decoder.sh 60; then
  passed=$(( passed + 1 ))
else
  failed=$(( failed + 1 ))
  status=1
fi

echo "[run_tests] colcon workspace check"
if bash scripts/colcon_check.sh; then
  passed=$(( passed + 1 ))
else
  failed=$(( failed + 1 ))
  status=1
fi

if [[ $status -eq 0 ]]; then
  echo "[run_tests] all passed in $(( $(date +%s) - start )) s"
else
  echo "[run_tests] FAILED (see above) after $(( $(date +%s) - start )) s" >&2
fi
echo "run_tests: ${passed} passed, ${failed} failed"
exit $status
