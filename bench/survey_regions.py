#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Region reads: the share of a tiled container that ppss_tile_decode -roi reads for squares of 1% of
the cloud's area in x and y.

    /usr/bin/python3 bench/survey_regions.py CONTAINER.ppsst INPUT.pcd -tile_size S [-regions R]
        [-seed K] [-tool build/samples/ppss_tile_decode] [-scratch DIR]

R squares of side 0.1 x the box's (the box of INPUT in x and y) at seeded uniform places inside the
box, and one square at the corner of the tile grid's cell (1, 1), aligned with the tiles. Prints a
Markdown table (tiles read, bytes read, share of the container) and a key=value line with the
median and max share of the seeded squares.
"""
import argparse
import os
import statistics
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from survey_seams import read_xyz_pcd  # noqa: E402


def read_region(tool, container, lo, hi, out):
    roi = "%.6f,%.6f,-1e9,%.6f,%.6f,1e9" % (lo[0], lo[1], hi[0], hi[1])
    run = subprocess.run([tool, container, out, "-roi", roi, "-threads", "2"], check=True, capture_output=True,
                         text=True)
    values = dict(kv.split("=", 1) for kv in run.stdout.split())
    return int(values["tiles_read"]), int(values["bytes_read"]), int(values["container_bytes"])


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("container")
    parser.add_argument("input")
    parser.add_argument("-tile_size", type=float, required=True)
    parser.add_argument("-regions", type=int, default=9)
    parser.add_argument("-seed", type=int, default=1)
    parser.add_argument("-tool", default="build/samples/ppss_tile_decode")
    parser.add_argument("-scratch", default=".")
    args = parser.parse_args()
    xy = read_xyz_pcd(args.input)[:, :2]
    lo, hi = xy.min(0), xy.max(0)
    del xy
    side = 0.1 * (hi - lo)
    rng = np.random.default_rng(args.seed)
    squares = [("seeded %d" % k, lo + rng.random(2) * (hi - lo - side)) for k in range(args.regions)]
    squares.append(("aligned with a tile", lo + args.tile_size))
    out = os.path.join(args.scratch, "region.pcd")
    print("| square (side %.1f x %.1f) | tiles read | bytes read | share of the container |" % tuple(side))
    print("|---|---|---|---|")
    shares = []
    for name, corner in squares:
        tiles, read, total = read_region(args.tool, args.container, corner, corner + side, out)
        print("| %s at %.0f, %.0f | %d | %d | %.2f%% |" % (name, corner[0], corner[1], tiles, read, 100.0 * read / total))
        if name.startswith("seeded"):
            shares.append(read / total)
    os.remove(out)
    print("\nregions=%d share_median=%.4f share_max=%.4f container_bytes=%d" % (
        len(shares), statistics.median(shares), max(shares), total))
    return 0


if __name__ == "__main__":
    sys.exit(main())
