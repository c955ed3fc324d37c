#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
#
# ROS-style workspace check: build pcl_ppss and a downstream package that <depend>s on it with
# colcon, in a fresh temporary workspace, then run the downstream program from the sourced
# install space. The workspace is removed afterwards (KEEP_WORKSPACE=1 keeps it).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

for tool in colcon cmake tar; do
  command -v "$tool" >/dev/null 2>&1 || { echo "[colcon_check] $tool not found (run scripts/install_deps.sh)" >&2; exit 1; }
done

WS="$(mktemp -d "${TMPDIR:-/tmp}/pcl_ppss_colcon.XXXXXX")"
cleanup() {
  if [[ "${KEEP_WORKSPACE:-0}" == "1" ]]; then
    echo "[colcon_check] workspace kept: $WS"
  else
    rm -rf "$WS"
  fi
}
trap cleanup EXIT

start=$(date +%s)
echo "[colcon_check] workspace $WS"
mkdir -p "$WS/src/pcl_ppss" "$WS/src/ppss_downstream"
# A copy of the repository without build trees, outputs, workspaces or git metadata.
tar -C "$ROOT" \
  --exclude=./.git --exclude='./build' --exclude='./build-*' --exclude='./build_*' \
  --exclude=./out --exclude=./install --exclude=./log --exclude=./tmp \
  -cf - . | tar -C "$WS/src/pcl_ppss" -xf -
# The downstream package lives once in the workspace, beside pcl_ppss (colcon stops crawling at
# src/pcl_ppss, so the copy under its tests/ is not seen twice).
cp -R "$ROOT/tests/downstream/." "$WS/src/ppss_downstream/"

cd "$WS"
# A unity build, and ccache with the workspace as its base directory (scripts/build_options.sh).
# shellcheck source=scripts/build_options.sh
source "$ROOT/scripts/build_options.sh" "$WS"
# Keep user-level colcon configuration (defaults, mixins) out of the check.
export COLCON_HOME="$WS/.colcon_home"
export COLCON_LOG_PATH="$WS/log"
colcon build \
  --base-paths src \
  --event-handlers console_direct+ \
  --cmake-args -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF \
               -DPCL_PPSS_BUILD_BENCH=OFF -DPCL_PPSS_BUILD_SAMPLES=OFF -DPCL_PPSS_BUILD_PYTHON=OFF \
               "${PPSS_BUILD_OPTIONS[@]}"

# The setup scripts are not written for `set -u`.
set +u
# shellcheck disable=SC1091
source "$WS/install/setup.bash"
set -u

exe="$(command -v ppss_downstream || true)"
if [[ -z "$exe" || "$exe" != "$WS/install/"* ]]; then
  echo "[colcon_check] ppss_downstream is not on PATH from the install space (got '${exe}')" >&2
  exit 1
fi
echo "[colcon_check] running $exe"
if ! "$exe"; then
  echo "[colcon_check] FAILED: ppss_downstream returned non-zero" >&2
  exit 1
fi
echo "[colcon_check] passed in $(( $(date +%s) - start )) s"
