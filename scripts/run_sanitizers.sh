#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
#
# The library and the tools under AddressSanitizer (with LeakSanitizer) and UndefinedBehaviorSanitizer:
# configure a separate build tree (default build-asan/) with PCL_PPSS_SANITIZE=ON, build the
# library, the tools and the tests, and run every unit test (label unit) and every tool case that
# hands a tool hostile input (label hostile; the tool cases run the instrumented tools: CTest hands
# them $<TARGET_FILE:...> of this tree). Exits non-zero when the build fails or any test fails.
#
# What is instrumented: the code under test, i.e. the library and the tools (CMakeLists.txt:
# PCL_PPSS_SANITIZE_OPTIONS). The tests' own code and GoogleTest keep the normal build's flags and
# link the sanitizers' runtime: every access the library makes is still checked, every allocation
# goes through ASan's allocator, and ccache hands the test objects over from the normal build
# (scripts/build_options.sh) instead of compiling them a second time.
#
#   bash scripts/run_sanitizers.sh [extra cmake configure arguments...]
#
# Environment: SANITIZE_BUILD_DIR (default build-asan), JOBS (default 2), CTEST_JOBS (default 2),
# TEST_TIMEOUT (seconds per test that sets none of its own, default 900), SANITIZE_LABELS (the CTest
# label regex, default unit|hostile; "." runs every test that can run instrumented).
#
# A report fails its test: every sanitizer aborts on its first report (abort_on_error=1, UBSan's
# checks do not recover), so a tool dies of SIGABRT (status 134), which the tool tests take for a
# crash (they want 0, or a clean failure below 128 with one line of output), and a GTest
# executable fails as a whole. LeakSanitizer reports at exit the same way.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

BUILD_DIR="${SANITIZE_BUILD_DIR:-build-asan}"
JOBS="${JOBS:-2}"

# The instrumented code's flags (PCL_PPSS_SANITIZE_OPTIONS in CMakeLists.txt), and why:
# - -O2, frame pointers kept, -g1 (line tables: the reports' stacks have files and lines): Eigen's
#   small fixed-size types and expression templates need the inlining -O1 does not do.
#   -ffp-contract=off and -fno-fast-math come from CMakeLists.txt as for every build.
# - _GLIBCXX_ASSERTIONS adds libstdc++'s bounds checks of operator[] (within a vector's capacity,
#   where ASan sees nothing).
# - -fno-sanitize-address-use-after-scope: GCC's use-after-scope instrumentation poisons and
#   unpoisons the shadow of every named temporary as its scope opens and closes, which keeps each
#   Eigen value of the MLS kernels (energyDerivatives, compactWeightDerivatives) in memory: ten times
#   the run time of ASan without it on the bunny tests. Heap and stack overflows, use after free and
#   use after return (detect_stack_use_after_return below) are still reported.
# - EIGEN_MALLOC_ALREADY_ALIGNED=1: Eigen stops trusting malloc's 16-byte alignment under
#   __SANITIZE_ADDRESS__ and then allocates with an offset header, while Debian's (uninstrumented)
#   PCL libraries allocate and free the same aligned_allocator vectors with plain malloc/free: a
#   cloud made in libpcl_filters and destroyed in our code (or the reverse) would be a false
#   heap-buffer-overflow or bad free. Eigen's allocation stays as in the normal build.

# Tests that do not run under the sanitizers, each for a reason:
# - packaging.install_and_downstream installs this tree and builds tests/downstream against it
#   with plain compiler flags: an uninstrumented program loading the instrumented library stops
#   at once ("ASan runtime does not come first in initial library list"). What it checks (the
#   installed package) is not what the sanitizers check; scripts/run_tests.sh runs it in the
#   normal build.
# - python.pytest is not built: the Python package is a module that Debian's uninstrumented
#   interpreter loads, which stops at once for the same reason. The library code it calls runs
#   under the sanitizers in the C++ tests and the tools' cases; scripts/run_tests.sh runs the
#   Python tests in the normal build.
EXCLUDE='^packaging\.install_and_downstream$'

# shellcheck source=scripts/build_options.sh
source scripts/build_options.sh "$ROOT"
LABELS="${SANITIZE_LABELS:-unit|hostile}"

start=$(date +%s)
echo "[sanitizers] configure ${BUILD_DIR}/ (ASan + UBSan on the library and the tools)"
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DPCL_PPSS_SANITIZE=ON \
  -DPCL_PPSS_BUILD_BENCH=OFF -DPCL_PPSS_BUILD_PYTHON=OFF "${PPSS_BUILD_OPTIONS[@]}" "$@"
echo "[sanitizers] build with ${JOBS} jobs"
cmake --build "$BUILD_DIR" --parallel "$JOBS"
built=$(date +%s)
echo "[sanitizers] built in $(( built - start )) s"

# detect_leaks: LeakSanitizer runs at each program's exit. Suppressions: leaks inside the system
# libraries the tools load (see scripts/sanitizer_leaks.supp), never in pcl_ppss.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:halt_on_error=1:strict_string_checks=1:check_initialization_order=1:detect_stack_use_after_return=1:print_summary=1"
export LSAN_OPTIONS="suppressions=${ROOT}/scripts/sanitizer_leaks.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:abort_on_error=1:print_summary=1"

# ppss_view's cases run without LeakSanitizer (ASan and UBSan stay on): Mesa's OpenGL driver, which
# VTK loads with dlopen under xvfb-run, leaves small blocks that LeakSanitizer reports at exit
# with frames it cannot name (so no suppression can match them).
VIEW='^tools\.ppss_view\.'
echo "[sanitizers] ctest (labels ${LABELS}; excluded: ${EXCLUDE})"
status=0
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"${CTEST_JOBS:-2}" --timeout "${TEST_TIMEOUT:-900}" \
  -L "$LABELS" -E "${EXCLUDE}|${VIEW}" || status=1
echo "[sanitizers] ctest: ppss_view cases, without leak checks"
ASAN_OPTIONS="${ASAN_OPTIONS/detect_leaks=1/detect_leaks=0}" \
  ctest --test-dir "$BUILD_DIR" --output-on-failure -j"${CTEST_JOBS:-2}" --timeout "${TEST_TIMEOUT:-900}" \
  -L "$LABELS" -R "$VIEW" -E "$EXCLUDE" || status=1

if [[ $status -eq 0 ]]; then
  echo "[sanitizers] all tests passed; tests ran in $(( $(date +%s) - built )) s, $(( $(date +%s) - start )) s in all"
else
  echo "[sanitizers] FAILED (see above) after $(( $(date +%s) - start )) s" >&2
fi
exit $status
