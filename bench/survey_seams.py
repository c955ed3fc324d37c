#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Seams against the interior: coverage and accuracy of a decoded cloud near its tiles' seams.

    /usr/bin/python3 bench/survey_seams.py DECODED.pcd INPUT.pcd MESH.ply -tile_size S -halo W
        -extent E -seed K [-error_tool build/samples/ppss_error] [-samples N] [-label NAME]

The tiles are the grid of ppss_tile_encode -tile_size S from INPUT's box corner; its seams are the
grid lines inside the box. A place is "near a seam" within 2 W of one, "interior" beyond 4 W of
every seam (and 4 W inside the survey's border, where no tile has a neighbour).

- Coverage: N area-uniform samples of the survey's mesh (make_survey.survey_mesh(E, K), a seed of
  its own), each one's distance to the nearest decoded point (scipy's cKDTree); max and 99th
  percentile over the samples near a seam and over the interior ones.
- Accuracy: DECODED split into its points near a seam and its interior points, each measured by
  ppss_error -mesh MESH against INPUT (accuracy_mean, exact point-to-triangle distances).

Prints one Markdown table row per measure (in 1e-4 of the mesh's diagonal) and one line of
key=value pairs: coverage_max_ratio, coverage_p99_ratio, accuracy_ratio (seam / interior).
"""
import argparse
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy.spatial import cKDTree

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
import make_survey  # noqa: E402


def read_xyz_pcd(path):
    """The x y z of a binary float32 PCD whose first three fields are x y z (ppss tools' output)."""
    with open(path, "rb") as f:
        header = {}
        while True:
            line = f.readline().decode("ascii").strip()
            if not line or line.startswith("#"):
                continue
            key, _, value = line.partition(" ")
            header[key] = value.split()
            if key == "DATA":
                break
        if header["DATA"][0] != "binary":
            raise SystemExit("survey_seams: %s is not a binary PCD" % path)
        sizes = [int(s) for s in header["SIZE"]]
        counts = [int(c) for c in header.get("COUNT", ["1"] * len(sizes))]
        record = sum(s * c for s, c in zip(sizes, counts))
        points = int(header["POINTS"][0])
        raw = np.frombuffer(f.read(points * record), dtype=np.uint8).reshape(points, record)
    names = header["FIELDS"]
    offsets = np.cumsum([0] + [s * c for s, c in zip(sizes, counts)])
    columns = [raw[:, offsets[names.index(a)]:offsets[names.index(a)] + 4].copy().view("<f4")[:, 0] for a in "xyz"]
    xyz = np.stack(columns, 1).astype(np.float64)
    return xyz[np.isfinite(xyz).all(1)]


def seam_distance(xy, lo, hi, tile_size):
    """Each place's distance in x or y to the nearest grid line strictly inside the box."""
    distance = np.full(len(xy), np.inf)
    for axis in range(2):
        lines = lo[axis] + tile_size * np.arange(1, int(np.ceil((hi[axis] - lo[axis]) / tile_size)))
        if len(lines):
            nearest = np.abs(xy[:, axis, None] - lines[None, :]).min(1)
            distance = np.minimum(distance, nearest)
    return distance


def border_distance(xy, lo, hi):
    return np.minimum((xy - lo).min(1), (hi - xy).min(1))


def bands(xy, lo, hi, tile_size, halo):
    """(near a seam, interior) masks."""
    seam = seam_distance(xy, lo, hi, tile_size)
    near = seam <= 2.0 * halo
    interior = (seam > 4.0 * halo) & (border_distance(xy, lo, hi) > 4.0 * halo)
    return near & (border_distance(xy, lo, hi) > 4.0 * halo), interior


def accuracy(error_tool, points, reference, mesh, directory, name):
    path = os.path.join(directory, name + ".pcd")
    make_survey.write_pcd(path, len(points), [points])
    out = subprocess.run([error_tool, path, reference, "-mesh", mesh], check=True, capture_output=True, text=True)
    values = dict(kv.split("=", 1) for kv in out.stdout.split())
    return float(values["accuracy_mean"]), float(values["diagonal"])


def main():
    parser = argparse.ArgumentParser()
    for name in ("decoded", "input", "mesh"):
        parser.add_argument(name)
    parser.add_argument("-tile_size", type=float, required=True)
    parser.add_argument("-halo", type=float, required=True)
    parser.add_argument("-extent", type=float, required=True)
    parser.add_argument("-seed", type=int, required=True)
    parser.add_argument("-error_tool", default="build/samples/ppss_error")
    parser.add_argument("-samples", type=int, default=2000000)
    parser.add_argument("-label", default="tiled")
    args = parser.parse_args()
    decoded, source = read_xyz_pcd(args.decoded), read_xyz_pcd(args.input)
    lo, hi = source[:, :2].min(0), source[:, :2].max(0)
    (vertices, triangles), _ = make_survey.survey_mesh(args.extent, args.seed)
    samples, _ = make_survey.sample_mesh(vertices, triangles, args.samples, np.random.default_rng(args.seed + 7))
    coverage = cKDTree(decoded).query(samples, workers=2)[0]
    near, interior = bands(samples[:, :2], lo, hi, args.tile_size, args.halo)
    point_near, point_interior = bands(decoded[:, :2], lo, hi, args.tile_size, args.halo)
    with tempfile.TemporaryDirectory() as tmp:
        acc_near, diagonal = accuracy(args.error_tool, decoded[point_near], args.input, args.mesh, tmp, "near")
        acc_interior, _ = accuracy(args.error_tool, decoded[point_interior], args.input, args.mesh, tmp, "interior")
    unit = diagonal * 1e-4
    rows = [("coverage max", coverage[near].max() / unit, coverage[interior].max() / unit),
            ("coverage 99th percentile", np.percentile(coverage[near], 99) / unit,
             np.percentile(coverage[interior], 99) / unit),
            ("accuracy mean", acc_near, acc_interior)]
    for name, a, b in rows:
        print("| %s | %s | %.3f | %.3f | %.3f |" % (args.label, name, a, b, a / b))
    print("label=%s coverage_max_ratio=%.4f coverage_p99_ratio=%.4f accuracy_ratio=%.4f near_points=%d "
          "interior_points=%d near_samples=%d interior_samples=%d" % (
              args.label, rows[0][1] / rows[0][2], rows[1][1] / rows[1][2], rows[2][1] / rows[2][2],
              point_near.sum(), point_interior.sum(), near.sum(), interior.sum()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
