#!/bin/bash
# SPDX-License-Identifier: BSD-3-Clause
# samples/pipeline_example on the bunny: every stage keeps a sensible share of the points, the refined
# surface has about the scan's density and three levels, and the refiner's normals agree with PCL's
# NormalEstimation (mean |cos| > 0.9).
# Usage: pipeline_example_case.sh PIPELINE_EXAMPLE DATA_DIR
set -euo pipefail
EXAMPLE=$1
DATA=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
line=$("$EXAMPLE" "$DATA/bunny.pcd" "$out/bunny.pcd")
echo "$line"
[ -s "$out/bunny.pcd" ] || { echo "FAIL: no output file"; exit 1; }
/usr/bin/python3 - "$line" <<'PY'
import sys
kv = dict(item.split("=") for item in sys.argv[1].split())
n = lambda k: float(kv[k])
checks = [
    ("scan", n("scan") == 35947),
    ("inliers", 0.9 * n("scan") < n("inliers") < n("scan")),
    ("base", 0.02 * n("reference") < n("base") < 0.1 * n("reference")),
    ("refined", 0.5 * n("reference") < n("refined") < 2.0 * n("reference")),
    ("levels", n("levels") == 3),
    ("normal_agreement", n("normal_agreement") > 0.9),
]
failed = [name for name, ok in checks if not ok]
if failed:
    sys.exit("FAIL: " + ", ".join(failed) + " out of range in: " + sys.argv[1])
PY
# A missing input is a clean failure.
if "$EXAMPLE" "$out/missing.pcd" "$out/x.pcd" 2>"$out/err"; then
  echo "FAIL: a missing input succeeded"; exit 1
fi
grep -q "cannot open the file (No such file" "$out/err" || { echo "FAIL: no message for a missing input"; exit 1; }
echo "PASS"
