#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Rate-distortion benchmark on real sensor clouds: PPSS (surface and points modes) against the
G-PCC reference encoder (TMC13's tmc3, octree geometry) and Draco, judged by D1/D2 PSNR against the
input points.

Every codec gets the finite points of data/NAME.pcd (NaN points of the organized RGB-D frames are
dropped; bits per point count the finite points only). Every decoded cloud is measured against the
same finite reference, by default with the project's `ppss_error DEC REF -no_metro` (keys d1_psnr,
d2_psnr, ...; peak = the reference's bounding-box diagonal). `--measure numpy` measures with a small
scipy implementation instead, kept as a cross-check of ppss_error (see bench/README.md for its
definitions). The report (Markdown) goes to stdout, progress to stderr, the plot to --plot.

Usually run through bench/run_real_scan_bench.sh, which builds the tools first.
"""

import argparse
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

import codec_bench as cb
import real_scan_io as rio

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CLOUDS = ["kinect_table_scene", "rgbd_learn10", "terrain_fsite8", "room_scan2"]

# G-PCC octree lossy-geometry conditions of TMC13's cfg/octree-*-ctc-lossy-geom-*.yaml, group
# "sparse" (no lasers, not a cat3 frame), geometry only. The positionQuantizationScale of r01..r06 is
# the cfg's formula for a source geometry precision of 16 bits; "m1" (1/128) and "m2" (1/16) are
# added between r02 and r03 and between r04 and r05, whose PSNRs lie 12 dB apart (so that the bits at
# 65 and 80 dB are measured, not interpolated across that gap); "f1", "f2" are finer points added
# here (half and full 16-bit grid), beyond the CTC.
GPCC_FLAGS = ["--mode=0", "--trisoupNodeSizeLog2=0", "--mergeDuplicatedPoints=1",
              "--neighbourAvailBoundaryLog2=8", "--intra_pred_max_node_size_log2=6",
              "--maxNumQtBtBeforeOt=4", "--minQtbtSizeLog2=0", "--planarEnabled=1",
              "--planarModeIdcmUse=0", "--disableAttributeCoding=1"]
GPCC_RATES = [("r01", 1 / 512), ("r02", 1 / 256), ("m1", 1 / 128), ("r03", 1 / 64), ("r04", 1 / 32),
              ("m2", 1 / 16), ("r05", 1 / 8), ("r06", 1 / 4), ("f1", 1 / 2), ("f2", 1.0)]
GPCC_BITS = 16
DRACO_QP = [8, 9, 10, 11, 12, 13, 14, 15, 16]
SURFACE_ERRORS = [1e-3, 3e-4, 1e-4, 3e-5]
POINTS_ERRORS = [3e-3, 1e-3, 5e-4, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6]
QUICK = {"gpcc": ["r04", "f1"], "draco": [10, 14], "surface": [1e-3, 1e-4], "points": [3e-4, 3e-5]}
TARGETS = [65.0, 70.0, 80.0, 90.0, 100.0]
CODECS = ["G-PCC", "Draco", "PPSS surface", "PPSS points"]


def log(message):
    print(message, file=sys.stderr, flush=True)


def run(cmd, what, timeout):
    """Runs a command; returns (seconds, stdout). Raises RuntimeError with the tool's stderr."""
    start = time.perf_counter()
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise RuntimeError("%s: timed out after %g s" % (what, timeout))
    seconds = time.perf_counter() - start
    if proc.returncode != 0:
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-3:]
        raise RuntimeError("%s: exit %d: %s" % (what, proc.returncode, " / ".join(tail)))
    return seconds, proc.stdout


# ------------------------------------------------------------------------------------ measurement
class NumpyMeasure:
    """Cross-check of ppss_error: D1 (point-to-point) and D2 (point-to-plane, normals of the
    reference by PCA of its K nearest points, used in both directions) mean squared errors, the
    symmetric maximum of the two directions, PSNR = 10 log10(diag^2 / MSE)."""
    K = 12

    def __init__(self, ref):
        from scipy.spatial import cKDTree
        self.ref = ref
        self.tree = cKDTree(ref)
        self.diag = float(np.linalg.norm(ref.max(axis=0) - ref.min(axis=0)))
        _, idx = self.tree.query(ref, k=min(self.K, len(ref)))
        nb = ref[idx] - ref[idx].mean(axis=1, keepdims=True)
        _, vectors = np.linalg.eigh(np.einsum("nki,nkj->nij", nb, nb))
        self.normals = vectors[:, :, 0]  # eigenvector of the smallest eigenvalue

    def __call__(self, dec):
        from scipy.spatial import cKDTree
        _, to_ref = self.tree.query(dec)          # DEC -> REF
        _, to_dec = cKDTree(dec).query(self.ref)  # REF -> DEC
        e_dr = dec - self.ref[to_ref]
        e_rd = dec[to_dec] - self.ref
        d1 = max(np.mean(np.sum(e_dr ** 2, axis=1)), np.mean(np.sum(e_rd ** 2, axis=1)))
        d2 = max(np.mean(np.sum(e_dr * self.normals[to_ref], axis=1) ** 2),
                 np.mean(np.sum(e_rd * self.normals, axis=1) ** 2))
        return {"d1_psnr": psnr(self.diag, d1), "d2_psnr": psnr(self.diag, d2)}


def psnr(peak, mse):
    return math.inf if mse <= 0 else 10.0 * math.log10(peak * peak / mse)


def ppss_error_measure(tool, ref_pcd, timeout):
    def measure(dec_pcd):
        _, out = run([tool, dec_pcd, ref_pcd, "-no_metro"], "ppss_error", timeout)
        pairs = cb.parse_kv(out)
        values = {k: parse_psnr(pairs.get(k)) for k in ("d1_psnr", "d2_psnr")}
        if values["d2_psnr"] is None:
            raise RuntimeError("ppss_error printed no d2_psnr (keys: %s)" % " ".join(sorted(pairs)))
        return values
    return measure


def parse_psnr(text):
    if text is None:
        return None
    try:
        return float(text)  # float() reads "inf"
    except ValueError:
        return None


# ------------------------------------------------------------------------------------------ codecs
class Cloud:
    def __init__(self, name, work):
        self.name = name
        self.pcd = os.path.join(ROOT, "data", name + ".pcd")
        self.points, self.total = rio.read_pcd_xyz(self.pcd)
        self.count = len(self.points)
        self.dir = os.path.join(work, name)
        os.makedirs(self.dir, exist_ok=True)
        self.ref_pcd = self.path("ref.pcd")
        rio.write_pcd_xyz(self.ref_pcd, self.points)
        self.float_ply = self.path("input_float.ply")
        rio.write_ply_xyz(self.float_ply, self.points, "float")
        self.lo = self.points.min(axis=0)
        extent = float((self.points.max(axis=0) - self.lo).max())
        self.scale = ((1 << GPCC_BITS) - 1) / extent if extent > 0 else 1.0
        self.grid_ply = None

    def path(self, leaf):
        return os.path.join(self.dir, leaf)

    def grid(self):
        """The integer PLY of tmc3: (x - min) * (65535 / max extent), rounded, stored as float (tmc3
        reads every 4-byte binary position as a float; float32 holds these integers exactly)."""
        if self.grid_ply is None:
            self.grid_ply = self.path("input_grid16.ply")
            grid = np.rint((self.points - self.lo) * self.scale)
            rio.write_ply_xyz(self.grid_ply, grid, "float")
        return self.grid_ply


def gpcc_run(cloud, tools, rate, timeout):
    tag, scale = rate
    stream, dec = cloud.path("gpcc_%s.bin" % tag), cloud.path("gpcc_%s_dec.ply" % tag)
    enc_s, _ = run([tools["tmc3"]] + GPCC_FLAGS + ["--positionQuantizationScale=%.10g" % scale,
                   "--uncompressedDataPath=" + cloud.grid(), "--compressedStreamPath=" + stream],
                   "tmc3 encode " + tag, timeout)
    dec_s, _ = run([tools["tmc3"], "--mode=1", "--outputBinaryPly=1", "--compressedStreamPath=" + stream,
                    "--reconstructedDataPath=" + dec], "tmc3 decode " + tag, timeout)
    world = rio.read_ply_xyz(dec) / cloud.scale + cloud.lo
    return "%s (scale %s)" % (tag, cb.fmt(scale, 3)), stream, world, enc_s, dec_s


def draco_run(cloud, tools, qp, timeout):
    stream, dec = cloud.path("draco_qp%d.drc" % qp), cloud.path("draco_qp%d_dec.ply" % qp)
    enc_s, _ = run([tools["draco_encoder"], "-point_cloud", "-i", cloud.float_ply, "-o", stream,
                    "-qp", str(qp), "-cl", "10"], "draco_encoder qp %d" % qp, timeout)
    dec_s, _ = run([tools["draco_decoder"], "-i", stream, "-o", dec], "draco_decoder qp %d" % qp, timeout)
    return "qp %d" % qp, stream, rio.read_ply_xyz(dec), enc_s, dec_s


def ppss_run(cloud, tools, error, points_mode, timeout):
    mode = "points" if points_mode else "surface"
    stream = cloud.path("ppss_%s_%g.ppss" % (mode, error))
    dec = cloud.path("ppss_%s_%g_dec.pcd" % (mode, error))
    # Geometry only, as G-PCC and Draco are run: a cloud with colour would code it too by default.
    extra = ["-geometry_only"] + (["-bound", "points"] if points_mode else [])
    enc_s, _ = run([tools["ppss_encode"], cloud.pcd, stream] + extra + ["-error", "%g" % error],
                   "ppss_encode %s %g" % (mode, error), timeout)
    dec_s, _ = run([tools["ppss_decode"], stream, dec], "ppss_decode %s %g" % (mode, error), timeout)
    return "-error %g" % error, stream, dec, enc_s, dec_s


def measure_row(cloud, codec, result, measure):
    setting, stream, decoded, enc_s, dec_s = result
    if isinstance(decoded, str):  # a PCD written by the codec itself
        dec_pcd = decoded
        dec_points = None
    else:
        dec_pcd = stream + ".dec.pcd"
        rio.write_pcd_xyz(dec_pcd, decoded)
        dec_points = decoded.astype(np.float32).astype(np.float64)  # what the PCD holds
    if measure.uses_points:
        if dec_points is None:
            dec_points, _ = rio.read_pcd_xyz(dec_pcd)
        values = measure(dec_points)
    else:
        values = measure(dec_pcd)
    bits = 8.0 * os.path.getsize(stream) / cloud.count
    return {"codec": codec, "setting": setting, "bits": bits, "d1": values["d1_psnr"],
            "d2": values["d2_psnr"], "enc_s": enc_s, "dec_s": dec_s}


def cloud_jobs(cloud, tools, enabled, args):
    jobs = []
    if enabled["G-PCC"]:
        jobs += [("G-PCC", lambda r=r: gpcc_run(cloud, tools, r, args.timeout)) for r in args.gpcc]
    if enabled["Draco"]:
        jobs += [("Draco", lambda q=q: draco_run(cloud, tools, q, args.timeout)) for q in args.draco]
    if enabled["PPSS surface"]:
        jobs += [("PPSS surface", lambda e=e: ppss_run(cloud, tools, e, False, args.timeout))
                 for e in args.surface]
    if enabled["PPSS points"]:
        jobs += [("PPSS points", lambda e=e: ppss_run(cloud, tools, e, True, args.timeout))
                 for e in args.points]
    return jobs


def bench_cloud(name, tools, enabled, args, work, notes):
    log("%s: loading" % name)
    cloud = Cloud(name, work)
    if args.measure == "numpy":
        measure = NumpyMeasure(cloud.points)
        measure.uses_points = True
    else:
        measure = ppss_error_measure(tools["ppss_error"], cloud.ref_pcd, args.timeout)
        measure.uses_points = False
    rows = []
    for codec, job in cloud_jobs(cloud, tools, enabled, args):
        try:
            row = measure_row(cloud, codec, job(), measure)
        except (RuntimeError, ValueError, OSError) as err:
            notes.append("%s, %s: FAILED: %s" % (name, codec, err))
            log("  FAILED: %s" % err)
            continue
        log("  %s %s: %.3f bpp, D2 %.2f dB" % (codec, row["setting"], row["bits"], row["d2"]))
        rows.append(row)
    if not args.keep:
        shutil.rmtree(cloud.dir, ignore_errors=True)
    return {"name": name, "count": cloud.count, "total": cloud.total, "rows": rows,
            "diag": float(np.linalg.norm(cloud.points.max(axis=0) - cloud.lo)), "scale": cloud.scale}


# ----------------------------------------------------------------------------------------- summary
def bits_at(rows, codec, target):
    """Bits per point of a codec at a D2 PSNR, log-linear in bits between the two measured points
    around it (by increasing bits); None outside the measured range."""
    pts = sorted((r["bits"], r["d2"]) for r in rows if r["codec"] == codec and r["bits"] > 0)
    for (b0, p0), (b1, p1) in zip(pts, pts[1:]):
        if p0 == target:
            return b0
        if min(p0, p1) <= target <= max(p0, p1) and p1 != p0 and math.isfinite(p0) and math.isfinite(p1):
            t = (target - p0) / (p1 - p0)
            return math.exp(math.log(b0) + t * (math.log(b1) - math.log(b0)))
    if pts and pts[-1][1] == target:
        return pts[-1][0]
    return None


def ratio(a, b):
    return a / b if a is not None and b is not None and b > 0 else None


def cell(value, digits=3):
    return cb.fmt(value, digits, na="-")


def psnr_cell(value):
    if value is None:
        return "-"
    return "inf" if math.isinf(value) else "%.2f" % value


def cloud_report(result):
    lines = ["## %s" % result["name"], "",
             "%s finite points (of %s in the file); bounding-box diagonal %s; G-PCC grid step %s." % (
                 cb.fmt(result["count"]), cb.fmt(result["total"]), cb.fmt(result["diag"], 4),
                 cb.fmt(1.0 / result["scale"], 3)), ""]
    body = [[r["codec"], r["setting"], "%.4f" % r["bits"], psnr_cell(r["d1"]), psnr_cell(r["d2"]),
             "%.2f" % r["enc_s"], "%.2f" % r["dec_s"]] for r in result["rows"]]
    lines += cb.table(["codec", "setting", "bits/input point", "D1 PSNR (dB)", "D2 PSNR (dB)",
                       "encode (s)", "decode (s)"], body)
    summary = []
    for target in TARGETS:
        bits = {c: bits_at(result["rows"], c, target) for c in CODECS}
        summary.append(["%g" % target] + [cell(bits[c]) for c in CODECS] + [
            cell(ratio(bits["PPSS points"], bits["G-PCC"])), cell(ratio(bits["PPSS points"], bits["Draco"])),
            cell(ratio(bits["PPSS surface"], bits["G-PCC"])), cell(ratio(bits["PPSS surface"], bits["Draco"]))])
    lines += ["", "Bits per input point at a D2 PSNR (log-linear interpolation; - outside the measured range):", ""]
    lines += cb.table(["D2 PSNR (dB)"] + CODECS + ["points / G-PCC", "points / Draco", "surface / G-PCC",
                                                   "surface / Draco"], summary)
    return lines + [""]


def plot(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(results), figsize=(5 * len(results), 4), squeeze=False)
    for ax, result in zip(axes[0], results):
        for codec, marker in zip(CODECS, "osD^"):
            pts = sorted((r["bits"], r["d2"]) for r in result["rows"]
                         if r["codec"] == codec and math.isfinite(r["d2"]))
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=marker, label=codec)
        ax.set_xscale("log")
        ax.set_xlabel("bits per input point")
        ax.set_ylabel("D2 PSNR (dB)")
        ax.set_title(result["name"])
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


# ------------------------------------------------------------------------------------------- setup
def usable(path):
    return bool(path) and os.path.isfile(path) and os.access(path, os.X_OK)


def has_points_bound(tool):
    """Whether ppss_encode knows `-bound` (its usage text, with no arguments and with -h)."""
    text = ""
    for extra in ([], ["-h"]):
        try:
            proc = subprocess.run([tool] + extra, capture_output=True, text=True, timeout=30)
            text += proc.stdout + proc.stderr
        except (OSError, subprocess.TimeoutExpired):
            pass
    return "-bound" in text


def find_tools(args, notes):
    samples = os.path.join(os.path.abspath(args.build_dir), "samples")
    tools = {name: os.path.join(samples, name) for name in ("ppss_encode", "ppss_decode", "ppss_error")}
    tools["tmc3"] = args.tmc3 or os.environ.get("TMC3")
    tools["draco_encoder"] = shutil.which("draco_encoder")
    tools["draco_decoder"] = shutil.which("draco_decoder")
    enabled = {c: c in args.codecs for c in CODECS}
    if enabled["G-PCC"] and not usable(tools["tmc3"]):
        enabled["G-PCC"] = False
        notes.append("G-PCC rows skipped: no tmc3 (give --tmc3 PATH or set TMC3; bench/run_gpcc_anchor.sh "
                     "builds it).")
    if enabled["Draco"] and not (usable(tools["draco_encoder"]) and usable(tools["draco_decoder"])):
        enabled["Draco"] = False
        notes.append("Draco rows skipped: draco_encoder/draco_decoder not on PATH (Debian package draco: "
                     "apt-get install draco).")
    ppss = usable(tools["ppss_encode"]) and usable(tools["ppss_decode"])
    for mode in ("PPSS surface", "PPSS points"):
        if enabled[mode] and not ppss:
            enabled[mode] = False
            notes.append("%s rows skipped: no ppss_encode/ppss_decode in %s." % (mode, samples))
    if enabled["PPSS points"] and not has_points_bound(tools["ppss_encode"]):
        enabled["PPSS points"] = False
        notes.append("PPSS points rows skipped: this ppss_encode has no -bound option.")
    if args.measure == "ppss_error" and not usable(tools["ppss_error"]):
        raise SystemExit("no %s: build it or use --measure numpy" % tools["ppss_error"])
    return tools, enabled


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--clouds", default=",".join(CLOUDS), help="comma-separated subset of " + ",".join(CLOUDS))
    p.add_argument("--codecs", default=",".join(CODECS), help="comma-separated subset of " + ",".join(CODECS))
    p.add_argument("--quick", action="store_true", help="two rate points per codec")
    p.add_argument("--tmc3", help="the tmc3 binary (default: $TMC3)")
    p.add_argument("--build-dir", default=os.path.join(ROOT, "build"), help="the project's build directory")
    p.add_argument("--measure", choices=["ppss_error", "numpy"], default="ppss_error",
                   help="ppss_error -no_metro (default) or the scipy cross-check")
    p.add_argument("--plot", help="write the bits / D2 PSNR plot (PNG) here")
    p.add_argument("--work", help="scratch directory (default: a temporary one)")
    p.add_argument("--keep", action="store_true", help="keep the streams and decoded clouds")
    p.add_argument("--timeout", type=float, default=1800.0, help="seconds per tool run (default 1800)")
    p.add_argument("--self-test", action="store_true", help="check the readers, the measure and the "
                   "interpolation on known answers (no tools needed) and exit")
    args = p.parse_args()
    if args.self_test:
        self_test()
        sys.exit(0)
    args.clouds = pick(args.clouds, CLOUDS, "--clouds")
    args.codecs = pick(args.codecs, CODECS, "--codecs")
    rates = dict(GPCC_RATES)
    args.gpcc = [(t, rates[t]) for t in (QUICK["gpcc"] if args.quick else [t for t, _ in GPCC_RATES])]
    args.draco = QUICK["draco"] if args.quick else DRACO_QP
    args.surface = QUICK["surface"] if args.quick else SURFACE_ERRORS
    args.points = QUICK["points"] if args.quick else POINTS_ERRORS
    return args


def pick(text, allowed, option):
    names = [t.strip() for t in text.split(",") if t.strip()]
    bad = [n for n in names if n not in allowed]
    if bad or not names:
        raise SystemExit("%s: unknown %s (choose from %s)" % (option, ",".join(bad) or "(empty)", ",".join(allowed)))
    return names


# --------------------------------------------------------------------------------------- self-test
def self_test():
    """Known answers: LZF, the file round trips, the numpy measure, the interpolation."""
    # LZF: a 3-byte literal "abc", then a back reference of 5 bytes at distance 3 (overlapping).
    assert rio.lzf_decompress(bytes([2]) + b"abc" + bytes([(3 << 5) | 0, 2]), 8) == b"abcabcab"
    try:
        rio.lzf_decompress(bytes([0x20, 9]), 2)
        raise AssertionError("a reference before the start was accepted")
    except ValueError:
        pass
    rng = np.random.default_rng(1)
    grid = np.stack(np.meshgrid(np.arange(60.0), np.arange(60.0)), axis=-1).reshape(-1, 2)
    plane = np.column_stack([grid, np.zeros(len(grid))])
    with tempfile.TemporaryDirectory() as tmp:
        pts = rng.normal(size=(100, 3)).astype(np.float32).astype(np.float64)
        rio.write_pcd_xyz(os.path.join(tmp, "a.pcd"), pts)
        rio.write_ply_xyz(os.path.join(tmp, "a.ply"), pts, "float")
        assert np.array_equal(rio.read_pcd_xyz(os.path.join(tmp, "a.pcd"))[0], pts)
        assert np.array_equal(rio.read_ply_xyz(os.path.join(tmp, "a.ply")), pts)
    measure = NumpyMeasure(plane)
    diag = math.sqrt(2) * 59.0
    shifted = measure(plane + [0.0, 0.0, 0.1])  # off the plane: D1 = D2 = 0.01
    assert abs(shifted["d1_psnr"] - psnr(diag, 0.01)) < 1e-9, shifted
    assert abs(shifted["d2_psnr"] - psnr(diag, 0.01)) < 1e-9, shifted
    along = measure(plane + [0.2, 0.0, 0.0])  # along the plane: D1 = 0.04, D2 = 0
    assert abs(along["d1_psnr"] - psnr(diag, 0.04)) < 1e-9 and math.isinf(along["d2_psnr"]), along
    rows = [{"codec": "Draco", "bits": b, "d2": p} for b, p in ((1.0, 60.0), (4.0, 80.0))]
    assert abs(bits_at(rows, "Draco", 70.0) - 2.0) < 1e-12  # log-linear: the geometric mean
    assert bits_at(rows, "Draco", 59.0) is None and bits_at(rows, "Draco", 81.0) is None
    assert bits_at(rows, "Draco", 80.0) == 4.0 and bits_at(rows, "G-PCC", 70.0) is None
    print("real_scan_bench self-test: ok")


def main():
    args = parse_args()
    notes = []
    tools, enabled = find_tools(args, notes)
    for note in notes:
        log(note)
    work = args.work or tempfile.mkdtemp(prefix="real_scan_bench_")
    os.makedirs(work, exist_ok=True)
    results = [bench_cloud(name, tools, enabled, args, work, notes) for name in args.clouds]
    if not args.work and not args.keep:
        shutil.rmtree(work, ignore_errors=True)
    lines = ["# Real-scan rate-distortion benchmark", "",
             "- command: `%s`" % " ".join(sys.argv),
             "- measure: %s" % ("numpy/scipy cross-check" if args.measure == "numpy" else "ppss_error -no_metro"),
             "- tmc3: `%s`" % (tools["tmc3"] if enabled["G-PCC"] else "none"), ""]
    lines += ["- note: " + n for n in notes] + ([""] if notes else [])
    for result in results:
        lines += cloud_report(result)
    print("\n".join(lines))
    if args.plot:
        plot(results, args.plot)
        log("plot: " + args.plot)


if __name__ == "__main__":
    main()
