#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""The Python package's overhead over the C++ tools on the same work: encode and decode of a model,
wall time of the tool process (ppss_encode / ppss_decode, median of R runs) against the same calls
from Python (the file read included, median of R runs), alternating so that both see the same load.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py [MODEL.pcd] [-repeats R] [-build DIR]
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import pcl_ppss
from pcl_ppss import _pcl_ppss as core


def timed(fn):
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("model", nargs="?", default=os.path.join(os.path.dirname(__file__), "..", "data", "bunny.pcd"))
    parser.add_argument("-repeats", type=int, default=5)
    parser.add_argument("-build", default=os.path.join(os.path.dirname(__file__), "..", "build"))
    args = parser.parse_args()
    encode_tool = os.path.join(args.build, "samples", "ppss_encode")
    decode_tool = os.path.join(args.build, "samples", "ppss_decode")
    rows = {"encode": ([], []), "decode": ([], [])}
    with tempfile.TemporaryDirectory() as tmp:
        stream_path, cloud_path = os.path.join(tmp, "m.ppss"), os.path.join(tmp, "m.pcd")
        for _ in range(args.repeats):
            rows["encode"][0].append(timed(lambda: subprocess.run(
                [encode_tool, args.model, stream_path, "-threads", "2"], check=True, capture_output=True)))
            rows["encode"][1].append(timed(lambda: pcl_ppss.encode(core.read_cloud(args.model), threads=2)))
            rows["decode"][0].append(timed(lambda: subprocess.run(
                [decode_tool, stream_path, cloud_path, "-threads", "2"], check=True, capture_output=True)))
            data = open(stream_path, "rb").read()
            rows["decode"][1].append(timed(lambda: pcl_ppss.decode(data, threads=2)))
        same = pcl_ppss.encode(core.read_cloud(args.model), threads=2) == open(stream_path, "rb").read()
    print("%s, %d repeats, medians; load %s" % (os.path.basename(args.model), args.repeats,
                                                 " ".join(open("/proc/loadavg").read().split()[:3])))
    print("| work | tool s | Python s | Python / tool |")
    print("|---|---|---|---|")
    for work, (tool, py) in rows.items():
        t, p = statistics.median(tool), statistics.median(py)
        print("| %s | %.3f | %.3f | %.3f |" % (work, t, p, p / t))
    print("Python's stream is the tool's, byte for byte: %s" % ("yes" if same else "NO"))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
