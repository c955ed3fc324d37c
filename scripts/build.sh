#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
#
# Configure and build pcl_ppss into build/ (Release). Safe to run again: it re-uses the tree.
#
#   bash scripts/build.sh [extra cmake configure arguments...]
#
# Environment: BUILD_DIR (default build), BUILD_TYPE (default Release), JOBS (default nproc), and
# PPSS_UNITY / PPSS_CCACHE (default 1: a unity build, ccache when installed; scripts/build_options.sh).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-build}"
BUILD_TYPE="${BUILD_TYPE:-Release}"
JOBS="${JOBS:-$(nproc)}"
cd "$ROOT"
# shellcheck source=scripts/build_options.sh
source scripts/build_options.sh "$ROOT"

start=$(date +%s)
echo "[build] configure ${BUILD_DIR}/ (${BUILD_TYPE})"
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE="$BUILD_TYPE" "${PPSS_BUILD_OPTIONS[@]}" "$@"
echo "[build] build with ${JOBS} jobs"
cmake --build "$BUILD_DIR" --parallel "$JOBS"
echo "[build] done in $(( $(date +%s) - start )) s"
