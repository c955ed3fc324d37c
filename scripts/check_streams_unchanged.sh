#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
#
# A refactor must not change a stream byte. This script encodes every model in data/ at three
# error bounds, with the local schedule (the newest format), the uniform one (format 2) and the Gaussian
# kernel (format 1, bunny and fandisk only), and either records the streams or compares them with
# a recording, byte for byte (cmp).
#
#   bash scripts/check_streams_unchanged.sh record  DIR [BUILD_DIR]   # before the change
#   bash scripts/check_streams_unchanged.sh compare DIR [BUILD_DIR]   # after it: exit 1 on a change
#
# BUILD_DIR defaults to build/. The streams do not depend on the thread count; two threads are used.
set -euo pipefail

mode="${1:-}"
dir="${2:-}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${3:-${root}/build}"
if [[ "$mode" != record && "$mode" != compare ]] || [[ -z "$dir" ]]; then
  echo "usage: $0 record|compare DIR [BUILD_DIR]" >&2
  exit 2
fi
encode="${build}/samples/ppss_encode"
if [[ ! -x "$encode" ]]; then
  echo "$0: ${encode} is not built; build the project first (bash scripts/build.sh)" >&2
  exit 2
fi
mkdir -p "$dir"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT

# name | input | options (-geometry_only: the geometry streams; attribute coding changes on purpose)
cases=()
for model in bunny_small fandisk bunny horse kinect_table_scene rgbd_learn10 terrain_fsite8; do
  for e in 1e-3 3e-4 1e-4; do
    cases+=("${model}_local_${e}|${model}.pcd|-error ${e} -geometry_only")
  done
  cases+=("${model}_uniform_3e-4|${model}.pcd|-error 3e-4 -schedule uniform -geometry_only")
done
for model in bunny_small fandisk bunny; do
  cases+=("${model}_gaussian_3e-4|${model}.pcd|-error 3e-4 -kernel gaussian")
done

changed=0
for c in "${cases[@]}"; do
  IFS='|' read -r name input options <<<"$c"
  out="${scratch}/${name}.ppss"
  # shellcheck disable=SC2086  # options are words
  if ! "$encode" "${root}/data/${input}" "$out" $options -threads 2 >"${scratch}/${name}.log" 2>&1; then
    echo "${name}: the encoder failed:" >&2
    tail -n 5 "${scratch}/${name}.log" >&2
    changed=1
    continue
  fi
  if [[ "$mode" == record ]]; then
    cp "$out" "${dir}/${name}.ppss"
    echo "${name}: recorded ($(stat -c %s "$out") bytes)"
  elif [[ ! -f "${dir}/${name}.ppss" ]]; then
    echo "${name}: no recording in ${dir}" >&2
    changed=1
  elif cmp -s "$out" "${dir}/${name}.ppss"; then
    echo "${name}: same"
  else
    echo "${name}: CHANGED ($(stat -c %s "$out") bytes, recorded $(stat -c %s "${dir}/${name}.ppss"))" >&2
    changed=1
  fi
done
exit "$changed"
