#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Dask workers against one: the wall time of python3 -m pcl_ppss.tiles encode on a LocalCluster of 1
and of 2 workers (medians of R runs, alternating), the same container each time (checked).

    PYTHONPATH=build/python /usr/bin/python3 bench/dask_bench.py CLOUD.pcd [-tile_points N | -tile_size S]
        [-repeats R]
"""
import argparse
import os
import statistics
import sys
import tempfile
import time

from pcl_ppss import tiles


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("cloud")
    parser.add_argument("-tile_points", type=int, default=0)
    parser.add_argument("-tile_size", type=float, default=0.0)
    parser.add_argument("-repeats", type=int, default=3)
    args = parser.parse_args()
    if args.tile_points > 0 and args.tile_size > 0.0:
        parser.error("give one of -tile_points and -tile_size")
    if args.tile_size <= 0.0:
        args.tile_points = args.tile_points or 100000
    seconds = {1: [], 2: []}
    containers = set()
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "c.ppsst")
        for _ in range(args.repeats):
            for workers in (1, 2):
                start = time.perf_counter()
                result = tiles.encode_tiles([args.cloud], out, tile_size=args.tile_size, tile_points=args.tile_points,
                                            workers=workers)
                seconds[workers].append(time.perf_counter() - start)
                containers.add(open(out, "rb").read())
    one, two = statistics.median(seconds[1]), statistics.median(seconds[2])
    print("%s: %d tiles, %d repeats (medians); %d cores, load %s" % (
        os.path.basename(args.cloud), result["tiles"], args.repeats, os.cpu_count(),
        " ".join(open("/proc/loadavg").read().split()[:3])))
    print("| workers | wall s |")
    print("|---|---|")
    print("| 1 | %.2f |" % one)
    print("| 2 | %.2f |" % two)
    print("speed-up 2 / 1 workers: %.2fx; one container for every run: %s" % (one / two, len(containers) == 1))
    return 0 if len(containers) == 1 else 1


if __name__ == "__main__":
    sys.exit(main())
