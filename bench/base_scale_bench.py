#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""What the encoder's choice of base scale costs (issue 28, deliverable 2).

For each cloud and error bound, in one run: ppss_encode with its defaults (the encoder chooses the
base scale, DESIGN.md 5.1), then ppss_encode -base_scale S with the scale S it chose (one encoding,
the same stream: checked byte for byte). The whole encode over the one encoding is the figure the
issue bounds (at most 1.3x). With --baseline DIR, the same default encode by another build's
ppss_encode (its library from DIR first), and each stream decoded and measured against its input with
ppss_error (D1, D2 PSNR, the bounding-box diagonal as the peak). 2 threads; medians of --repeats.

The Markdown report goes to stdout and OUT/base_scale_bench.md, progress to stderr.

  bench/base_scale_bench.py [--build build] [--baseline DIR] [--clouds a.pcd,b.pcd] [--errors 1e-4,5e-3]
                            [--repeats 3] [--out out]
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import codec_bench as cb  # noqa: E402

ROOT = cb.ROOT
DEFAULT_CLOUDS = ("data/fandisk.pcd,data/kinect_table_scene.pcd,data/rgbd_learn10.pcd,data/terrain_fsite8.pcd,"
                  "data/room_scan2.pcd")
TARGET = 1.3  # the whole encode over one encoding at the scale it ends with


def run(cmd, what, env=None):
    """stdout of cmd (env: its environment); raises cb.ToolError when it fails."""
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, errors="replace", env=env)
    if proc.returncode != 0:
        raise cb.ToolError("%s failed (exit %d): %s" % (what, proc.returncode, proc.stderr.strip()[-300:]))
    return proc.stdout


def timed(cmd, what, env=None):
    """(wall seconds, key=value pairs of stdout) of one run."""
    start = time.monotonic()
    out = run(cmd, what, env)
    return time.monotonic() - start, cb.parse_kv(out)


def encode(tool, cloud, stream, e, repeats, extra=(), env=None):
    """Median wall time and the last run's statistics of ppss_encode."""
    walls, pairs = [], {}
    for _ in range(repeats):
        wall, pairs = timed([tool, cloud, stream, "-error", e, "-geometry_only", "-threads", "2", *extra],
                            "ppss_encode " + os.path.basename(cloud), env)
        walls.append(wall)
    return cb.median(walls), pairs


def fidelity(tools, env, stream, cloud, tmp):
    """(D1 PSNR, D2 PSNR, points out) of a stream against its input cloud."""
    decoded = os.path.join(tmp, "decoded.pcd")
    run([os.path.join(tools, "ppss_decode"), stream, decoded], "ppss_decode", env)
    pairs = cb.parse_kv(run([os.path.join(tools, "ppss_error"), decoded, cloud, "-no_metro"], "ppss_error"))
    return cb.kv_psnr(pairs, "d1_psnr"), cb.kv_psnr(pairs, "d2_psnr"), cb.kv_int(pairs, "test_points")


def one_case(cloud, e, args, tmp):
    tools = os.path.join(args.build, "samples")
    encoder = os.path.join(tools, "ppss_encode")
    chosen_stream, given_stream = os.path.join(tmp, "chosen.ppss"), os.path.join(tmp, "given.ppss")
    whole, pairs = encode(encoder, cloud, chosen_stream, e, args.repeats)
    scale = pairs.get("base_scale", "1")
    one, _ = encode(encoder, cloud, given_stream, e, args.repeats, ("-base_scale", scale))
    same = open(chosen_stream, "rb").read() == open(given_stream, "rb").read()
    row = {"cloud": os.path.basename(cloud), "e": e, "scale": "%.4g" % float(scale), "whole": whole, "one": one, "same": same,
           "bits": cb.kv_float(pairs, "bits_per_input_point"), "holes": cb.kv_float(pairs, "hole_share")}
    row["d1"], row["d2"], row["points"] = fidelity(tools, None, chosen_stream, cloud, tmp)
    if args.baseline:
        env = dict(os.environ, LD_LIBRARY_PATH=args.baseline)
        base_stream = os.path.join(tmp, "baseline.ppss")
        row["base_whole"], base_pairs = encode(os.path.join(args.baseline, "ppss_encode"), cloud, base_stream, e,
                                               args.repeats, env=env)
        row["base_scale"] = base_pairs.get("base_scale", "?")
        row["base_bits"] = cb.kv_float(base_pairs, "bits_per_input_point")
        row["base_d1"], row["base_d2"], row["base_points"] = fidelity(tools, None, base_stream, cloud, tmp)
    return row


def report(rows, args):
    header = ["cloud", "e", "scale", "encode s", "one encoding s", "ratio (<= %.1f)" % TARGET, "same stream",
              "bits / point", "D1 / D2 PSNR dB", "points out", "hole share"]
    if args.baseline:
        header += ["baseline scale", "baseline encode s", "baseline bits", "baseline D1 / D2 dB", "encode / baseline"]
    lines = []
    for r in rows:
        ratio = r["whole"] / r["one"] if r["one"] > 0 else float("nan")
        cells = [r["cloud"], r["e"], r["scale"], cb.fmt(r["whole"]), cb.fmt(r["one"]),
                 "%s %s" % (cb.fmt(ratio), "met" if ratio <= TARGET else "missed"), "yes" if r["same"] else "NO",
                 cb.fmt(r["bits"]), "%s / %s" % (cb.fmt(r["d1"], 4), cb.fmt(r["d2"], 4)), str(r["points"]),
                 cb.fmt(r["holes"])]
        if args.baseline:
            cells += [r["base_scale"], cb.fmt(r["base_whole"]), cb.fmt(r["base_bits"]),
                      "%s / %s" % (cb.fmt(r["base_d1"], 4), cb.fmt(r["base_d2"], 4)),
                      cb.fmt(r["whole"] / r["base_whole"])]
        lines.append(cells)
    return "\n".join(cb.table(header, lines))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build", default=os.path.join(ROOT, "build"))
    parser.add_argument("--baseline", default="", help="a directory with another build's ppss_encode and library")
    parser.add_argument("--clouds", default=DEFAULT_CLOUDS)
    parser.add_argument("--errors", default="1e-4,1e-3,5e-3")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--out", default=os.path.join(ROOT, "out"))
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for cloud in args.clouds.split(","):
            path = cloud if os.path.isabs(cloud) else os.path.join(ROOT, cloud)
            for e in args.errors.split(","):
                cb.log("%s at e = %s" % (os.path.basename(path), e))
                rows.append(one_case(path, e, args, tmp))
    text = ("# Base scale: the whole encode against one encoding at the scale chosen\n\n"
            "2 threads, medians of %d, wall clock; load average %s; %s\n\n%s\n"
            % (args.repeats, cb.loadavg(), cb.cpu_model(), report(rows, args)))
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "base_scale_bench.md"), "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
