#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Rate-distortion benchmark of the PPSS codec against Draco and PCL's octree codec.

Every codec gets the same input, data/NAME.pcd (the point cloud R), and every decoded cloud is
measured by the project's own ppss_error against R and the ground-truth mesh data/NAME.ply, in
units of 1e-4 of R's bounding-box diagonal D. The report (Markdown) goes to stdout, progress to
stderr, the plot to OUT/codec_rate_distortion.png and the raw figures to OUT/codec_bench.json.

Usually run through bench/run_codec_bench.sh, which builds the tools first. Needs /usr/bin/python3
with matplotlib (Debian: python3-matplotlib) for the plot; everything else is the standard library.
"""

import argparse
import datetime
import json
import math
import os
import re
import shlex
import shutil
import signal
import statistics
import struct
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

DEFAULT_MODELS = "bunny,horse"
DEFAULT_ERRORS = "1e-5,1e-4,1e-3,5e-3"
DEFAULT_DRACO_QP = "8,9,10,11,12,13,14,16"
# PCL octree codec: the error is set by the point precision p alone (decoded offsets are truncated
# to multiples of p: Metro mean ~ 0.48 p); the voxel size r only changes the size. For each p the
# voxel size among the candidates giving the smallest stream is kept.
DEFAULT_OCTREE_POINT_REL = "2e-3,1e-3,5e-4,2.5e-4,1.25e-4,6.25e-5,3.125e-5"
DEFAULT_OCTREE_VOXEL_REL = "1e-3,2e-3,4e-3,8e-3,16e-3"
OCTREE_MAX_RATIO = 128.0  # PCL codes a point's offset in its voxel as one byte per axis, clamped to 127

QUICK = {
    "models": "bunny",
    "errors": "1e-4,1e-3",
    "draco_qp": "10,12,14",
    "octree_point_rel": "1e-3,2.5e-4",
}

METRO_TARGETS = [0.3, 0.5, 1.0, 2.0, 4.0]
ACCURACY_TARGETS = [1.0, 2.0, 4.0]
COVERAGE_TOLERANCE = 1.1  # accuracy comparison: coverage max no worse than 1.1 x Draco's
DRACO_RATE_TARGET = 0.5   # against each Draco setting: at most this x its bits at no worse accuracy

CODECS = ["PPSS", "Draco", "PCL octree"]


def log(message):
    print(message, file=sys.stderr, flush=True)


# ------------------------------------------------------------------------------------------ parsing
def parse_kv(text):
    """The key=value pairs of a tool's stdout, as strings.

    The line with the most key=value tokens wins (a tool may print other lines); tokens without '='
    are ignored, a value keeps everything after the first '='."""
    best = {}
    for line in text.splitlines():
        pairs = {}
        for token in line.split():
            if "=" in token:
                key, value = token.split("=", 1)
                if key:
                    pairs[key] = value
        if len(pairs) >= len(best):
            best = pairs if pairs else best
    return best


def kv_float(pairs, key):
    """A scalar value as float, or None when the key is missing or not a number."""
    try:
        value = float(pairs[key])
    except (KeyError, ValueError, TypeError):
        return None
    return value if math.isfinite(value) else None


def kv_psnr(pairs, key):
    """A PSNR in dB as float, +inf kept (ppss_error prints inf for no error); None when missing."""
    try:
        value = float(pairs[key])
    except (KeyError, ValueError, TypeError):
        return None
    return value if math.isfinite(value) or value == math.inf else None


def kv_int(pairs, key):
    value = kv_float(pairs, key)
    return int(round(value)) if value is not None else None


def kv_list(pairs, key):
    """A comma-separated list as floats ([] when missing, '-' or malformed)."""
    text = pairs.get(key)
    if not text or text == "-":
        return []
    out = []
    for item in text.split(","):
        try:
            out.append(float(item))
        except ValueError:
            return []
    return out


def parse_float_list(text, name):
    try:
        values = [float(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise SystemExit("--%s: expected a comma-separated list of numbers, got %r" % (name, text))
    if not values or any(not math.isfinite(v) or v <= 0 for v in values):
        raise SystemExit("--%s: expected positive numbers, got %r" % (name, text))
    return values


# -------------------------------------------------------------------------------------- formatting
def fmt(value, digits=3, na="n/a"):
    """Significant-digit formatting; None -> n/a."""
    if value is None:
        return na
    if isinstance(value, int):
        return "{:,}".format(value)
    if value == 0:
        return "0"
    magnitude = abs(value)
    if magnitude >= 10 ** digits:
        return "{:,.0f}".format(value)
    if magnitude < 1e-3:
        return "%.*g" % (digits, value)
    decimals = max(0, digits - 1 - int(math.floor(math.log10(magnitude))))
    return "%.*f" % (decimals, value)


def psnr_cell(value):
    """A PSNR in dB with two decimals; inf for no error, None -> n/a."""
    if value is None:
        return "n/a"
    return "inf" if value == math.inf else "%.2f" % value


def fmt_list(values, digits=3):
    return ", ".join(fmt(v, digits) for v in values) if values else "n/a"


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for row in rows:
        lines.append("| " + " | ".join(str(c) for c in row) + " |")
    return lines


# ------------------------------------------------------------------------------------ point clouds
PCD_TYPES = {("F", 4): "f", ("F", 8): "d", ("I", 1): "b", ("I", 2): "h", ("I", 4): "i", ("I", 8): "q",
             ("U", 1): "B", ("U", 2): "H", ("U", 4): "I", ("U", 8): "Q"}


def read_pcd_xyz(path):
    """x, y, z of a PCD file (ascii or binary; not binary_compressed), finite points only."""
    with open(path, "rb") as f:
        data = f.read()
    header = {}
    offset = 0
    while True:
        end = data.find(b"\n", offset)
        if end < 0:
            raise ValueError("%s: no DATA line in the PCD header" % path)
        line = data[offset:end].decode("ascii", "replace").strip()
        offset = end + 1
        if not line or line.startswith("#"):
            continue
        words = line.split()
        header[words[0].upper()] = words[1:]
        if words[0].upper() == "DATA":
            break
    fields = header.get("FIELDS", [])
    sizes = [int(s) for s in header.get("SIZE", [])]
    types = header.get("TYPE", [])
    counts = [int(c) for c in header.get("COUNT", ["1"] * len(fields))]
    points = int(header.get("POINTS", [0])[0]) if "POINTS" in header else \
        int(header["WIDTH"][0]) * int(header.get("HEIGHT", ["1"])[0])
    kind = header["DATA"][0].lower() if header.get("DATA") else ""
    if not (len(fields) == len(sizes) == len(types) == len(counts)) or not all(f in fields for f in "xyz"):
        raise ValueError("%s: a PCD header with fields x, y, z was expected" % path)
    columns = []  # (first value index, struct code) of every value of a point
    codes = ""
    for name, size, kind_t, count in zip(fields, sizes, types, counts):
        code = PCD_TYPES.get((kind_t.upper(), size))
        if code is None:
            raise ValueError("%s: unsupported PCD field type %s%d" % (path, kind_t, size))
        columns.append((name, len(codes), code))
        codes += code * count
    index = {name: first for name, first, _ in columns}
    xyz = []
    if kind == "binary":
        record = struct.Struct("<" + codes)
        need = record.size * points
        if len(data) - offset < need:
            raise ValueError("%s: truncated binary PCD data" % path)
        ix, iy, iz = index["x"], index["y"], index["z"]
        for values in record.iter_unpack(data[offset:offset + need]):
            xyz.append((float(values[ix]), float(values[iy]), float(values[iz])))
    elif kind == "ascii":
        ix, iy, iz = index["x"], index["y"], index["z"]
        for line in data[offset:].decode("ascii", "replace").splitlines():
            words = line.split()
            if len(words) < len(codes):
                continue
            xyz.append((float(words[ix]), float(words[iy]), float(words[iz])))
    else:
        raise ValueError("%s: PCD DATA %s is not supported (ascii or binary)" % (path, kind or "?"))
    return [p for p in xyz if all(math.isfinite(c) for c in p)]


def bbox_diagonal(points):
    lo = [min(p[i] for p in points) for i in range(3)]
    hi = [max(p[i] for p in points) for i in range(3)]
    return math.sqrt(sum((hi[i] - lo[i]) ** 2 for i in range(3)))


def write_ply_xyz(path, points):
    """A vertex-only binary little-endian PLY (float x y z)."""
    header = ("ply\nformat binary_little_endian 1.0\ncomment codec_bench input: the PCD's points\n"
              "element vertex %d\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
              % len(points)).encode("ascii")
    packer = struct.Struct("<fff")
    with open(path, "wb") as f:
        f.write(header)
        f.write(b"".join(packer.pack(*p) for p in points))


# -------------------------------------------------------------------------------------- processes
class ToolError(RuntimeError):
    pass


def run_tool(cmd, what):
    """Run cmd; returns (stdout, stderr, wall seconds). Raises ToolError on failure."""
    start = time.perf_counter()
    try:
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              errors="replace")
    except OSError as e:
        raise ToolError("%s: could not start %s: %s" % (what, cmd[0], e))
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        tail = " | ".join(proc.stderr.strip().splitlines()[-3:])
        raise ToolError("%s failed (exit %d): %s [%s]" % (what, proc.returncode, tail,
                                                          " ".join(shlex.quote(c) for c in cmd)))
    return proc.stdout, proc.stderr, wall


def communicate(cmd, what, timeout, cwd=None):
    """Run cmd in its own process group; returns (returncode, stdout, stderr, wall seconds). The
    whole group is killed on timeout (a tool may be a child of /usr/bin/time)."""
    start = time.perf_counter()
    try:
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                errors="replace", start_new_session=True, cwd=cwd)
    except OSError as e:
        raise ToolError("%s: could not start %s: %s" % (what, cmd[0], e))
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        raise ToolError("%s: timed out after %g s" % (what, timeout))
    return proc.returncode, out, err, time.perf_counter() - start


def median(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def run_repeated(cmd, what, repeats, own_time):
    """Run cmd `repeats` times. Returns (stdout, stderr of the last run, median wall s, median own s),
    own_time(stdout, stderr) extracting the tool's own timing (or None)."""
    walls, owns = [], []
    out = err = ""
    for _ in range(repeats):
        out, err, wall = run_tool(cmd, what)
        walls.append(wall)
        owns.append(own_time(out, err))
    return out, err, median(walls), median(owns)


def measure_error(tools, test_path, model, args):
    cmd = [tools["ppss_error"], test_path, model["pcd"], "-mesh", model["ply"], "-threads", str(args.threads)]
    if args.samples:
        cmd += ["-samples", str(args.samples)]
    out, _, _ = run_tool(cmd, "ppss_error " + os.path.basename(test_path))
    pairs = parse_kv(out)
    error = {key: kv_float(pairs, key) for key in
             ("metro_mean", "metro_rms", "metro_max", "accuracy_mean", "accuracy_rms", "accuracy_max",
              "coverage_mean", "coverage_max", "test_points", "d1_mse", "d2_mse", "d2_p99", "psnr_peak")}
    error.update({key: kv_psnr(pairs, key) for key in ("d1_psnr", "d2_psnr")})
    return error


def new_run(codec, setting, model, bytes_, enc, dec, error, **extra):
    run = {"codec": codec, "setting": setting, "model": model["name"], "bytes": bytes_,
           "bits_per_input_point": 8.0 * bytes_ / model["points"] if bytes_ is not None else None,
           "encode_wall_s": enc[0], "encode_own_s": enc[1], "decode_wall_s": dec[0], "decode_own_s": dec[1]}
    run.update(error)
    run.update(extra)
    return run


# ------------------------------------------------------------------------------------------- codecs
STEP_ON_STDERR = re.compile(r"\(step\s+([0-9.eE+-]+)\)")


def ppss_runs(tools, model, args, tmp, failures):
    runs = []
    name = model["name"]
    for surface, e in [(s, e) for s in args.reference_surfaces for e in args.errors]:
        tag = "%s_%g_%s" % (name, e, surface)
        stream = os.path.join(tmp, tag + ".ppss")
        decoded = os.path.join(tmp, tag + ".pcd")
        log("  PPSS -error %g -reference_surface %s" % (e, surface))
        try:
            enc_out, enc_err, enc_wall, enc_own = run_repeated(
                [tools["ppss_encode"], model["pcd"], stream, "-error", "%g" % e, "-reference_surface", surface,
                 "-threads", str(args.threads)],
                "ppss_encode " + tag, args.repeats, lambda o, _e: kv_float(parse_kv(o), "encode_seconds"))
            dec_out, _, dec_wall, dec_own = run_repeated(
                [tools["ppss_decode"], stream, decoded, "-threads", str(args.threads)],
                "ppss_decode " + tag, args.repeats, lambda o, _e: kv_float(parse_kv(o), "decode_seconds"))
            error = measure_error(tools, decoded, model, args)
        except ToolError as err:
            failures.append(str(err))
            log("    " + str(err))
            continue
        enc = parse_kv(enc_out)
        dec = parse_kv(dec_out)
        size = kv_int(enc, "bytes")
        if size is None:
            size = os.path.getsize(stream)
        step = kv_float(enc, "displacement_step")
        if step is None:
            step = kv_float(enc, "step")
        if step is None:
            match = STEP_ON_STDERR.search(enc_err)
            step = float(match.group(1)) if match else None
        levels = kv_int(enc, "levels")
        prefix = []
        if args.level_errors and levels:
            # Table II: the error of every prefix P_0..P_k (decoded with -level k, measured once).
            for k in range(levels):
                path = os.path.join(tmp, "%s_level%d.pcd" % (tag, k))
                try:
                    out, _, wall = run_tool([tools["ppss_decode"], stream, path, "-level", str(k),
                                             "-threads", str(args.threads)], "ppss_decode -level %d %s" % (k, tag))
                    pairs = parse_kv(out)
                    entry = measure_error(tools, path, model, args)
                    entry.update({"level": k, "points": kv_int(pairs, "points"),
                                  "decode_own_s": kv_float(pairs, "decode_seconds"), "decode_wall_s": wall})
                except ToolError as err:
                    failures.append(str(err))
                    entry = {"level": k}
                prefix.append(entry)
        runs.append(new_run(
            "PPSS", "e = %g" % e + ("" if surface == "mls" else ", points"), model, size, (enc_wall, enc_own), (dec_wall, dec_own), error,
            error_bound=e, step=step, error_bound_abs=kv_float(enc, "error_bound_abs"),
            input_points=kv_int(enc, "input_points"), output_points=kv_int(enc, "output_points"),
            header_bytes=kv_int(enc, "header_bytes"), base_points=kv_int(enc, "base_points"),
            base_bytes=kv_int(enc, "base_bytes"), levels=levels,
            level_points=kv_list(enc, "level_points"), level_bytes=kv_list(enc, "level_bytes"),
            bits_per_displacement=kv_list(enc, "bits_per_displacement"),
            mean_bits_per_displacement=kv_float(enc, "mean_bits_per_displacement"),
            bits_per_output_point=kv_float(enc, "bits_per_output_point"),
            levels_decoded=kv_int(dec, "levels_decoded"), decoded_points=kv_int(dec, "points"),
            prefix=prefix))
    return runs


DRACO_ENCODE_MS = re.compile(r"\((\d+(?:\.\d+)?) ms to encode\)")
DRACO_DECODE_MS = re.compile(r"\((\d+(?:\.\d+)?) ms to decode\)")


def draco_ms(pattern):
    def own(out, err):
        match = pattern.search(out + err)
        return float(match.group(1)) / 1000.0 if match else None
    return own


def draco_runs(tools, model, args, tmp, failures):
    runs = []
    name = model["name"]
    ply_in = os.path.join(tmp, name + "_points.ply")
    write_ply_xyz(ply_in, model["xyz"])
    for qp in args.draco_qp:
        qp = int(qp)
        tag = "%s_qp%d" % (name, qp)
        drc = os.path.join(tmp, tag + ".drc")
        decoded = os.path.join(tmp, tag + ".ply")
        log("  Draco -qp %d" % qp)
        try:
            _, _, enc_wall, enc_own = run_repeated(
                [tools["draco_encoder"], "-point_cloud", "-i", ply_in, "-o", drc, "-qp", str(qp), "-cl", "10"],
                "draco_encoder " + tag, args.repeats, draco_ms(DRACO_ENCODE_MS))
            _, _, dec_wall, dec_own = run_repeated(
                [tools["draco_decoder"], "-i", drc, "-o", decoded], "draco_decoder " + tag, args.repeats,
                draco_ms(DRACO_DECODE_MS))
            error = measure_error(tools, decoded, model, args)
        except ToolError as err:
            failures.append(str(err))
            log("    " + str(err))
            continue
        runs.append(new_run("Draco", "qp %d, cl 10" % qp, model, os.path.getsize(drc), (enc_wall, enc_own),
                            (dec_wall, dec_own), error, qp=qp))
    return runs


def octree_runs(tools, model, args, tmp, failures):
    runs = []
    name = model["name"]
    diag = model["diagonal"]
    own_enc = lambda o, _e: kv_float(parse_kv(o), "encode_seconds")
    own_dec = lambda o, _e: kv_float(parse_kv(o), "decode_seconds")
    for prel in args.octree_point_rel:
        p = prel * diag
        voxels = [v for v in args.octree_voxel_rel if prel < v <= OCTREE_MAX_RATIO * prel * (1 + 1e-9)]
        if not voxels:
            failures.append("PCL octree p = %g D: no voxel size r in --octree-voxel-rel with p < r <= %g p"
                            % (prel, OCTREE_MAX_RATIO))
            continue
        log("  PCL octree p = %g D (r/D in %s)" % (prel, ",".join("%g" % v for v in voxels)))
        best = None
        tried = []
        for vrel in voxels:
            out_path = os.path.join(tmp, "%s_oct_p%g_r%g.pcd" % (name, prel, vrel))
            cmd = [tools["pcl_octree_codec"], model["pcd"], out_path, "-resolution", "%.9g" % (vrel * diag),
                   "-point_resolution", "%.9g" % p]
            try:
                out, _, _ = run_tool(cmd, "pcl_octree_codec p=%g r=%g %s" % (prel, vrel, name))
            except ToolError as err:
                failures.append(str(err))
                continue
            pairs = parse_kv(out)
            size = kv_int(pairs, "bytes")
            if size is None:
                continue
            tried.append((vrel, size))
            if best is None or size < best[1]:
                best = (vrel, size, cmd, out_path, pairs)
        if best is None:
            continue
        vrel, size, cmd, out_path, pairs = best
        try:
            # The timing repeats on the chosen voxel size: encode and decode run in one process, the
            # wall time is the process's (load, encode, decode, save).
            walls, encs, decs = [], [], []
            for _ in range(args.repeats):
                out, _, wall = run_tool(cmd, "pcl_octree_codec " + name)
                walls.append(wall)
                encs.append(own_enc(out, ""))
                decs.append(own_dec(out, ""))
            wall, enc_own, dec_own = median(walls), median(encs), median(decs)
            error = measure_error(tools, out_path, model, args)
        except ToolError as err:
            failures.append(str(err))
            continue
        runs.append(new_run("PCL octree", "p = %g D, r = %g D" % (prel, vrel), model, size,
                            (wall, enc_own), (None, dec_own), error, point_rel=prel, voxel_rel=vrel,
                            voxel_sizes_tried=tried, points_out=kv_int(pairs, "points_out")))
    return runs


# ---------------------------------------------------------------------------------- interpolation
def bits_at_error(runs, key, target):
    """Bits per input point at error `target`, log-linear in error and linear in bits between the two
    runs that bracket it. Runs are walked in order of increasing rate; the cheapest bracketing pair is
    used. Returns (bits, t, lower-rate run, higher-rate run) or None outside the measured range."""
    points = sorted((r for r in runs if r.get(key) and r.get("bits_per_input_point") is not None),
                    key=lambda r: r["bits_per_input_point"])
    for a, b in zip(points, points[1:]):
        ea, eb = a[key], b[key]
        if ea <= 0 or eb <= 0 or not (min(ea, eb) <= target <= max(ea, eb)):
            continue
        if ea == eb:
            t = 0.0
        else:
            t = (math.log(target) - math.log(ea)) / (math.log(eb) - math.log(ea))
        bits = a["bits_per_input_point"] + t * (b["bits_per_input_point"] - a["bits_per_input_point"])
        return bits, t, a, b
    for r in points:  # a run exactly on target (e.g. a single run)
        if r[key] == target:
            return r["bits_per_input_point"], 0.0, r, r
    return None


def interpolated(found, key):
    if found is None:
        return None
    _, t, a, b = found
    if a.get(key) is None or b.get(key) is None:
        return None
    return a[key] + t * (b[key] - a[key])


# ------------------------------------------------------------------------------------------- report
def loadavg():
    try:
        with open("/proc/loadavg") as f:
            return " ".join(f.read().split()[:3])
    except OSError:
        return "n/a"


def nproc():
    try:
        return subprocess.run(["nproc"], stdout=subprocess.PIPE, text=True).stdout.strip()
    except OSError:
        return str(os.cpu_count())


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "n/a"


def package_version(name):
    try:
        out = subprocess.run(["dpkg-query", "-W", "-f", "${Version}", name], stdout=subprocess.PIPE,
                             stderr=subprocess.DEVNULL, text=True)
        return out.stdout.strip() or None
    except OSError:
        return None


def shown_path(path):
    """A path relative to the repository when it lies inside it, else absolute."""
    path = os.path.abspath(path)
    return os.path.relpath(path, ROOT) if path.startswith(ROOT + os.sep) else path


def time_cell(wall, own):
    if wall is None and own is None:
        return "n/a"
    if wall is None:
        return "(%s)" % fmt(own, 2)
    if own is None:
        return fmt(wall, 2)
    return "%s (%s)" % (fmt(wall, 2), fmt(own, 2))


def ppss_bits_table(ppss):
    """Table I: the bits per displacement of every PPSS run."""
    lines = ["", "### Table I (PPSS): bits per displacement", ""]
    if not ppss:
        return lines + ["(no PPSS runs)"]
    rows = []
    for r in ppss:
        rows.append(["%g" % r["error_bound"], fmt(r.get("step"), 3),
                     fmt_list(r.get("bits_per_displacement")), fmt(r.get("mean_bits_per_displacement")),
                     fmt(r.get("metro_mean")), fmt(r.get("accuracy_mean")), fmt(r.get("coverage_max"))])
    lines += table(["error bound e (x D)", "step", "bits/Δ per level (1, 2, ...)", "mean bits/Δ",
                    "Metro mean", "accuracy mean", "coverage max"], rows)
    lines += ["", "step: the displacement quantisation step, in R's units (ppss_encode's `displacement_step`, "
              "else its stderr report). Errors of the fully decoded cloud."]
    return lines


def ppss_level_rows(r, n):
    """Table II's rows of one PPSS run: the base set, then each level's prefix (one row `all` when the
    encoder did not report its parts). n: the input's points."""
    header = r.get("header_bytes") or 0
    base_points, base_bytes = r.get("base_points"), r.get("base_bytes")
    level_points = r.get("level_points") or []
    level_bytes = r.get("level_bytes") or []
    bpd = r.get("bits_per_displacement") or []
    prefix = {p["level"]: p for p in r.get("prefix", [])}
    if base_points is None or base_bytes is None:
        return [["%g" % r["error_bound"], "all", "n/a", "n/a", fmt(r.get("output_points")),
                 "%s (%s KB)" % (fmt(r["bytes"]), fmt(r["bytes"] / 1024.0)),
                 fmt(r["bits_per_input_point"]), fmt(r.get("bits_per_output_point")),
                 fmt(r.get("metro_mean")), fmt(r.get("encode_own_s"), 2), fmt(r.get("decode_own_s"), 2)]]
    rows = []
    total_points = base_points
    total_bytes = header + base_bytes
    levels = len(level_points)
    for k in range(levels + 1):
        if k == 0:
            inserted, bits = base_points, 8.0 * base_bytes / base_points if base_points else None
            bits_cell = "%s per base point" % fmt(bits)
        else:
            inserted = int(level_points[k - 1])
            total_points += inserted
            total_bytes += int(level_bytes[k - 1]) if k - 1 < len(level_bytes) else 0
            bits_cell = fmt(bpd[k - 1]) if k - 1 < len(bpd) else "n/a"
        last = k == levels
        metro = r.get("metro_mean") if last else prefix.get(k, {}).get("metro_mean")
        decode = r.get("decode_own_s") if last else prefix.get(k, {}).get("decode_own_s")
        size = r["bytes"] if last else total_bytes
        rows.append(["%g" % r["error_bound"], str(k), fmt(inserted), bits_cell, fmt(total_points),
                     "%s (%s KB)" % (fmt(size), fmt(size / 1024.0)), fmt(8.0 * size / n),
                     fmt(8.0 * size / total_points if total_points else None), fmt(metro),
                     fmt(r.get("encode_own_s"), 2) if last else "", fmt(decode, 2)])
    return rows


def ppss_levels_table(ppss, n):
    """Table II: the sizes of every PPSS run level by level."""
    lines = ["", "### Table II (PPSS): sizes level by level", ""]
    if not ppss:
        return lines + ["(no PPSS runs)"]
    rows = []
    for r in ppss:
        rows += ppss_level_rows(r, n)
    lines += table(["e (x D)", "level", "inserted points", "bits/Δ", "total points", "total size bytes (KB)",
                    "avg bits/input point", "avg bits/output point", "Metro mean", "encode s", "decode s"],
                   rows)
    lines += ["", "Level 0 is the base set (its size includes the stream header). A prefix's size is header + "
              "base + its levels; the last level's is the whole stream. Metro of a prefix: ppss_decode "
              "-level k, measured once. Times: the tools' own (no file I/O), medians; a prefix's decode "
              "time is of one run."]
    return lines


def side_by_side_table(runs):
    """Every run of every codec, by codec and rate."""
    lines = ["", "### Codecs side by side", ""]
    rows = []
    for codec in CODECS:
        for r in sorted((r for r in runs if r["codec"] == codec), key=lambda r: r["bits_per_input_point"]):
            rows.append([codec, r["setting"], fmt(r["bytes"]), fmt(r["bits_per_input_point"]),
                         fmt(r.get("metro_mean")), psnr_cell(r.get("d1_psnr")), psnr_cell(r.get("d2_psnr")),
                         fmt(r.get("d2_p99")), fmt(r.get("accuracy_mean")), fmt(r.get("coverage_max")),
                         fmt(int(r["test_points"])) if r.get("test_points") is not None else "n/a",
                         time_cell(r.get("encode_wall_s"), r.get("encode_own_s")),
                         time_cell(r.get("decode_wall_s"), r.get("decode_own_s"))])
    if not rows:
        return lines + ["(no runs)"]
    lines += table(["codec", "setting", "bytes", "bits/input point", "Metro mean", "D1 PSNR dB", "D2 PSNR dB",
                    "D2 p99", "accuracy mean", "coverage max", "decoded points", "encode s", "decode s"], rows)
    lines += ["", "D1, D2: MPEG's point-to-point and point-to-plane distortion (pc_error's definitions, "
              "ppss_error's d1_psnr, d2_psnr: symmetric, peak D, R's normals by PCA of 12 neighbours); "
              "D2 p99: the 99th percentile of the decoded points' point-to-plane distance to R, in 1e-4 D.",
              "", "Times: wall clock of the tool's process (start, file I/O, coding), in parentheses the "
              "codec's own figure (Draco: its millisecond report; PCL octree: encode and decode run in one "
              "process, so only its own figures exist for decoding). Medians of the repeats."]
    return lines


def equal_error_row(by_codec, key, target):
    """One row of the rate at equal error: each codec's bits at `target`, the ratios (and at equal
    accuracy the coverage max, PPSS's against Draco's)."""
    found = {c: bits_at_error(by_codec[c], key, target) for c in CODECS}
    bits = {c: found[c][0] if found[c] else None for c in CODECS}
    ratio_d = bits["PPSS"] / bits["Draco"] if bits["PPSS"] and bits["Draco"] else None
    ratio_o = bits["PPSS"] / bits["PCL octree"] if bits["PPSS"] and bits["PCL octree"] else None
    row = [fmt(target)] + [fmt(bits[c]) for c in CODECS] + [fmt(ratio_d), fmt(ratio_o)]
    if key != "accuracy_mean":
        return row
    cov = {c: interpolated(found[c], "coverage_max") for c in CODECS}
    for c in CODECS:
        f = found[c]
        row.append("n/a" if f is None else "%s (%s / %s)" % (
            fmt(cov[c]), fmt(f[2].get("coverage_max")), fmt(f[3].get("coverage_max"))))
    if cov["PPSS"] is not None and cov["Draco"]:
        q = cov["PPSS"] / cov["Draco"]
        row.append("%s %s" % (fmt(q), "ok" if q <= COVERAGE_TOLERANCE else "WORSE"))
    else:
        row.append("n/a")
    return row


def equal_error_tables(runs):
    """The bits of each codec at the same Metro mean and at the same accuracy mean."""
    lines = ["", "### Rate at equal error", ""]
    lines += ["Bits per input point of each codec at the same error, interpolated between the two runs that "
              "bracket it (linear in bits, log-linear in error); n/a outside the measured range.", ""]
    by_codec = {c: [r for r in runs if r["codec"] == c] for c in CODECS}
    for key, label, targets in (("metro_mean", "Metro mean", METRO_TARGETS),
                                ("accuracy_mean", "accuracy mean", ACCURACY_TARGETS)):
        rows = [equal_error_row(by_codec, key, target) for target in targets]
        header = ["%s (1e-4 D)" % label] + ["%s bits/pt" % c for c in CODECS] + ["PPSS / Draco",
                                                                                "PPSS / PCL octree"]
        if key == "accuracy_mean":
            header += ["%s coverage max (bracketing runs)" % c for c in CODECS] + \
                      ["PPSS / Draco coverage (<= %g)" % COVERAGE_TOLERANCE]
        lines += ["At equal %s:" % label, ""] + table(header, rows) + [""]
    lines += ["Coverage max at equal accuracy: interpolated like the rate, the bracketing runs' values in "
              "parentheses. The accuracy comparison only counts where PPSS's coverage max is at most %g x "
              "Draco's." % COVERAGE_TOLERANCE]
    return lines


def model_report(model, runs, notes):
    """One model's section of the report: its tables, as lines of Markdown."""
    name = model["name"]
    n = model["points"]
    lines = ["", "## %s" % name, "",
             "R = `data/%s.pcd`: %s points, bounding-box diagonal D = %.6g; mesh `data/%s.ply`. "
             "Errors in units of 1e-4 D; bits per input point = 8 bytes / %s." % (
                 name, fmt(n), model["diagonal"], name, fmt(n))]
    for note in notes:
        lines += ["", "Note: " + note]
    ppss = [r for r in runs if r["codec"] == "PPSS"]
    lines += ppss_bits_table(ppss)
    lines += ppss_levels_table(ppss, n)
    lines += side_by_side_table(runs)
    lines += equal_error_tables(runs)
    lines += [""] + draco_setting_lines(runs)
    return lines


def cheapest_no_worse(runs, accuracy):
    """The PPSS run with the fewest bits whose accuracy is at most `accuracy`, or None."""
    fit = [r for r in runs if r["codec"] == "PPSS" and r.get("accuracy_mean") is not None
           and r["accuracy_mean"] <= accuracy]
    return min(fit, key=lambda r: r["bits_per_input_point"]) if fit else None


def draco_setting_lines(runs):
    """Each Draco run against the cheapest measured PPSS run of no worse accuracy (no interpolation)."""
    rows = []
    for d in sorted((r for r in runs if r["codec"] == "Draco" and r.get("accuracy_mean") is not None),
                    key=lambda r: r["bits_per_input_point"]):
        p = cheapest_no_worse(runs, d["accuracy_mean"])
        ratio = p["bits_per_input_point"] / d["bits_per_input_point"] if p else None
        rows.append([d["setting"], fmt(d["bits_per_input_point"]), fmt(d["accuracy_mean"]),
                     p["setting"] if p else "none", fmt(p["bits_per_input_point"]) if p else "n/a",
                     fmt(p["accuracy_mean"]) if p else "n/a",
                     "%s %s" % (fmt(ratio), "ok" if ratio <= DRACO_RATE_TARGET else "MISS") if p else "MISS"])
    if not rows:
        return []
    return ["### Against each Draco setting", "",
            "The cheapest measured PPSS run whose accuracy mean is no worse than the Draco run's (target: at "
            "most %g x Draco's bits)." % DRACO_RATE_TARGET, ""] + \
        table(["Draco", "bits/input point", "accuracy mean", "PPSS", "bits/input point", "accuracy mean",
               "PPSS / Draco bits"], rows) + [""]


# --------------------------------------------------------------------------------------------- plot
def write_plot(path, models, runs):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        log("No plot: matplotlib is not available to %s (%s)." % (sys.executable, e))
        return False
    styles = {"PPSS": ("o", "-"), "Draco": ("s", "--"), "PCL octree": ("^", ":")}
    fig, axes = plt.subplots(len(models), 2, figsize=(11, 4.2 * len(models)), squeeze=False)
    for row, model in enumerate(models):
        for col, (key, label) in enumerate((("metro_mean", "Metro mean error"),
                                            ("accuracy_mean", "accuracy mean (to the mesh)"))):
            ax = axes[row][col]
            for codec, series in [(c, c) for c in CODECS] + [("PPSS", "PPSS, points")]:
                # -reference_surface points is its own series (its settings end in ", points").
                pts = sorted((r["bits_per_input_point"], r[key]) for r in runs
                             if r["model"] == model["name"] and r["codec"] == codec and r.get(key)
                             and (codec != "PPSS" or r["setting"].endswith(", points") == (series != codec)))
                if not pts:
                    continue
                marker, line = styles[codec] if series == codec else ("D", "-.")
                ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=marker, linestyle=line, label=series)
            ax.set_yscale("log")
            ax.set_xlabel("bits per input point")
            ax.set_ylabel("%s (1e-4 D)" % label.split(" (")[0])
            ax.set_title("%s: %s" % (model["name"], label))
            ax.grid(True, which="both", alpha=0.3)
            if ax.get_legend_handles_labels()[0]:
                ax.legend()
    fig.tight_layout()
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".codec_rd_", suffix=".png", dir=directory)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=110)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.remove(tmp)
    return True


def finite_json(value):
    """\a value with every infinite float (a PSNR of no error) as the string "inf": strict JSON."""
    if isinstance(value, float) and math.isinf(value):
        return "inf" if value > 0 else "-inf"
    if isinstance(value, dict):
        return {k: finite_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_json(v) for v in value]
    return value


def write_json(path, payload):
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".codec_bench_", suffix=".json", dir=directory)
    with os.fdopen(fd, "w") as f:
        json.dump(finite_json(payload), f, indent=1, default=str)
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)


# ---------------------------------------------------------------------------------------- self-test
def self_test_parsers():
    """The key=value parser and the little parsers around it."""
    enc_line = ("input_points=35947 output_points=36010 bytes=40321 header_bytes=64 base_points=1900 "
                "base_bytes=5000 levels=3 level_points=3000,9000,22110 level_bytes=2000,8000,25257 "
                "bits_per_displacement=5.3333,7.1111,9.1388 mean_bits_per_displacement=8.4 "
                "bits_per_input_point=8.9735 bits_per_output_point=8.9575 error_bound=0.0001 "
                "error_bound_abs=2.50246638e-05 base_error_abs=2.5e-05 encode_seconds=1.234 future_key=x")
    text = "some banner line\n" + enc_line + "\n"
    kv = parse_kv(text)
    assert kv_int(kv, "input_points") == 35947
    assert kv_int(kv, "bytes") == 40321
    assert kv_int(kv, "levels") == 3
    assert kv_list(kv, "level_points") == [3000.0, 9000.0, 22110.0]
    assert kv_list(kv, "level_bytes") == [2000.0, 8000.0, 25257.0]
    assert kv_list(kv, "bits_per_displacement") == [5.3333, 7.1111, 9.1388]
    assert abs(kv_float(kv, "mean_bits_per_displacement") - 8.4) < 1e-12
    assert abs(kv_float(kv, "error_bound_abs") - 2.50246638e-05) < 1e-18
    assert kv_float(kv, "encode_seconds") == 1.234
    assert kv.get("future_key") == "x"                          # unknown keys are kept, harmless
    assert kv_float(kv, "missing") is None and kv_list(kv, "missing") == []
    assert fmt(kv_float(kv, "missing")) == "n/a"
    assert kv_list(parse_kv("levels=0 level_points=-"), "level_points") == []
    assert kv_float(parse_kv("a=nan b=1"), "a") is None
    dec = parse_kv("levels_decoded=3 levels_in_stream=3 truncated=0 points=36010 bytes_read=40321 "
                   "decode_seconds=0.456")
    assert kv_int(dec, "levels_decoded") == 3 and kv_int(dec, "points") == 36010
    assert kv_float(dec, "decode_seconds") == 0.456
    err = parse_kv("metro_mean=0.252203 metro_rms=0.489924 metro_max=32.6521 accuracy_mean=0.775921 "
                   "accuracy_rms=1.1847 accuracy_max=47.5982 coverage_mean=20.4015 coverage_max=87.1662 "
                   "test_points=35947 ref_points=35947\n")
    assert kv_float(err, "metro_mean") == 0.252203 and kv_float(err, "coverage_max") == 87.1662
    d = parse_kv("metro_mean=44.4141 d1_mse=0.000557905148 d1_rms=943.869 d1_psnr=20.5018 d2_mse=3.22401892e-05 "
                 "d2_rms=226.898 d2_psnr=inf d2_p50=7.44788 d2_p90=26.9566 d2_p99=52.2779 d2_max=100.005 "
                 "psnr_peak=0.250246638 normals=pca duplicates_merged=0 test_points=397\n")
    assert kv_psnr(d, "d1_psnr") == 20.5018 and kv_psnr(d, "d2_psnr") == math.inf and kv_psnr(d, "x") is None
    assert kv_float(d, "d2_p99") == 52.2779 and kv_float(d, "d2_psnr") is None
    assert psnr_cell(20.5018) == "20.50" and psnr_cell(math.inf) == "inf" and psnr_cell(None) == "n/a"
    assert finite_json({"a": [math.inf, 1.0]}) == {"a": ["inf", 1.0]}
    assert STEP_ON_STDERR.search("  error bound 0.0001 x D = 2.5e-05 (step 5e-05); base").group(1) == "5e-05"
    assert abs(draco_ms(DRACO_ENCODE_MS)("Encoded point cloud saved to x.drc (9 ms to encode).", "") - 0.009) < 1e-12


def self_test_interpolation():
    """The rate at an error: log-linear in error, linear in bits, n/a outside; the number format."""
    runs = [{"bits_per_input_point": 10.0, "metro_mean": 4.0, "coverage_max": 80.0},
            {"bits_per_input_point": 20.0, "metro_mean": 1.0, "coverage_max": 90.0},
            {"bits_per_input_point": 30.0, "metro_mean": 0.25, "coverage_max": 100.0}]
    bits, t, a, b = bits_at_error(runs, "metro_mean", 2.0)
    assert abs(bits - 15.0) < 1e-9 and abs(t - 0.5) < 1e-12 and a is runs[0] and b is runs[1]
    assert abs(interpolated((bits, t, a, b), "coverage_max") - 85.0) < 1e-9
    assert abs(bits_at_error(runs, "metro_mean", 0.5)[0] - 25.0) < 1e-9
    assert abs(bits_at_error(runs, "metro_mean", 4.0)[0] - 10.0) < 1e-9
    assert bits_at_error(runs, "metro_mean", 8.0) is None
    assert bits_at_error(runs, "metro_mean", 0.1) is None
    assert bits_at_error([], "metro_mean", 1.0) is None
    assert bits_at_error(runs[:1], "metro_mean", 4.0)[0] == 10.0

    assert fmt(None) == "n/a" and fmt(12345) == "12,345" and fmt(0.252203) == "0.252" and fmt(16.43) == "16.4"
    assert fmt(1e-5) == "1e-05" and fmt(2.5e-3) == "0.00250" and fmt(1234.5) == "1,234"


def self_test_files(tmp):
    """The PCD reader (binary with an extra field, ascii) and the PLY writer, in the directory tmp."""
    pts = [(0.0, 0.0, 0.0), (1.0, 2.0, 2.0), (0.5, float("nan"), 0.0)]
    head = ("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 2\nTYPE F F F U\nCOUNT 1 1 1 1\n"
            "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA %s\n")
    path = os.path.join(tmp, "b.pcd")
    with open(path, "wb") as f:
        f.write((head % "binary").encode())
        for i, p in enumerate(pts):
            f.write(struct.pack("<fffH", p[0], p[1], p[2], i))
    xyz = read_pcd_xyz(path)
    assert xyz == pts[:2], xyz
    assert abs(bbox_diagonal(xyz) - 3.0) < 1e-12
    path = os.path.join(tmp, "a.pcd")
    with open(path, "w") as f:
        f.write((head % "ascii").replace("SIZE 4 4 4 2", "SIZE 4 4 4 2"))
        f.write("0 0 0 1\n1 2 2 2\nnan 0 0 3\n")
    assert read_pcd_xyz(path) == pts[:2]
    ply = os.path.join(tmp, "p.ply")
    write_ply_xyz(ply, xyz)
    with open(ply, "rb") as f:
        data = f.read()
    body = data[data.index(b"end_header\n") + len(b"end_header\n"):]
    assert b"element vertex 2\n" in data and len(body) == 24
    assert struct.unpack("<6f", body) == (0.0, 0.0, 0.0, 1.0, 2.0, 2.0)
    bad = os.path.join(tmp, "bad.pcd")
    with open(bad, "w") as f:
        f.write("not a pcd\n")
    try:
        read_pcd_xyz(bad)
        raise AssertionError("a file without a PCD header was accepted")
    except ValueError:
        pass


def self_test_report(tmp):
    """The report renders with missing keys (n/a), and the plot is written atomically (into tmp)."""
    model = {"name": "fake", "points": 100, "diagonal": 1.0, "pcd": "", "ply": ""}
    ppss = new_run("PPSS", "e = 0.0001", model, 1000, (1.0, 0.5), (0.4, 0.2),
                   {"metro_mean": 1.0, "accuracy_mean": 2.0, "coverage_max": 50.0}, error_bound=1e-4,
                   step=None, header_bytes=10, base_points=10, base_bytes=90, level_points=[40, 50],
                   level_bytes=[300, 600], bits_per_displacement=[6.0, 9.6], prefix=[])
    draco = [new_run("Draco", "qp %d" % q, model, b, (0.1, None), (0.1, None),
                     {"metro_mean": m, "accuracy_mean": m * 2, "coverage_max": 50.0, "d1_psnr": 60.0 + q,
                      "d2_psnr": math.inf, "d2_p99": 3.0 * m})
             for q, b, m in ((10, 500, 4.0), (12, 2000, 0.5))]
    lines = model_report(model, [ppss] + draco, ["a note"])
    joined = "\n".join(lines)
    assert "| 0.0001 | n/a | 6.00, 9.60 | n/a |" in joined, joined
    assert "| 0.0001 | 2 | 50 | 9.60 | 100 | 1,000 (0.977 KB) | 80.0 | 80.0 | 1.00 | 0.50 | 0.20 |" in joined, joined
    assert "| 1.00 | 80.0 | 120 | n/a | 0.667 | n/a |" in joined, joined
    assert "| Draco | qp 10 | 500 | 40.0 | 4.00 | 70.00 | inf | 12.0 | 8.00 | 50.0 |" in joined, joined
    assert "| PPSS | e = 0.0001 | 1,000 | 80.0 | 1.00 | n/a | n/a | n/a | 2.00 |" in joined, joined
    assert "| 2.00 | 80.0 | 120 | n/a | 0.667 | n/a | 50.0 (50.0 / 50.0) |" in joined, joined
    png = os.path.join(tmp, "rd.png")
    if write_plot(png, [model], [ppss] + draco):
        assert os.path.getsize(png) > 1000
        assert not [f for f in os.listdir(tmp) if f.startswith(".codec_rd_")]


def self_test_draco_settings():
    """Against each Draco setting: the cheapest PPSS run of no worse accuracy, none when all are worse."""
    few = [{"codec": "PPSS", "setting": "a", "bits_per_input_point": 3.0, "accuracy_mean": 1.0},
           {"codec": "PPSS", "setting": "b", "bits_per_input_point": 6.0, "accuracy_mean": 0.2},
           {"codec": "Draco", "setting": "qp 9", "bits_per_input_point": 10.0, "accuracy_mean": 1.5},
           {"codec": "Draco", "setting": "qp 12", "bits_per_input_point": 20.0, "accuracy_mean": 0.1}]
    assert cheapest_no_worse(few, 1.5)["setting"] == "a" and cheapest_no_worse(few, 0.5)["setting"] == "b"
    assert cheapest_no_worse(few, 0.1) is None
    report = "\n".join(draco_setting_lines(few))
    assert "| qp 9 | 10.0 | 1.50 | a | 3.00 | 1.00 | 0.300 ok |" in report and "| qp 12 | 20.0 | 0.100 | none |" in report, report


def self_test():
    self_test_parsers()
    self_test_interpolation()
    tmp = tempfile.mkdtemp(prefix="codec_bench_selftest_")
    try:
        self_test_files(tmp)
        self_test_report(tmp)
    finally:
        shutil.rmtree(tmp)
    self_test_draco_settings()
    print("codec_bench.py self-test: all checks passed")
    return 0


# --------------------------------------------------------------------------------------------- main
def argument_parser():
    parser = argparse.ArgumentParser(
        description="Rate-distortion benchmark: PPSS codec vs Draco vs PCL's octree codec, measured with "
                    "ppss_error. Report (Markdown) on stdout.")
    parser.add_argument("--build", default=os.path.join(ROOT, "build"), help="build directory (default build/)")
    parser.add_argument("--out", default=os.path.join(ROOT, "out"), help="output directory (default out/)")
    parser.add_argument("--data-dir", default=os.path.join(ROOT, "data"), help="models (default data/)")
    parser.add_argument("--models", default=None, help="comma-separated (default %s)" % DEFAULT_MODELS)
    parser.add_argument("--errors", default=None, help="PPSS error bounds, fractions of D (default %s)"
                        % DEFAULT_ERRORS)
    parser.add_argument("--draco-qp", default=None, help="Draco position bits (default %s)" % DEFAULT_DRACO_QP)
    parser.add_argument("--octree-point-rel", default=None,
                        help="PCL octree point precision p / D, sets its error (default %s)"
                             % DEFAULT_OCTREE_POINT_REL)
    parser.add_argument("--octree-voxel-rel", default=DEFAULT_OCTREE_VOXEL_REL,
                        help="PCL octree voxel sizes r / D tried for each p, the smallest stream kept "
                             "(default %s)" % DEFAULT_OCTREE_VOXEL_REL)
    parser.add_argument("--samples", type=int, default=0, help="ppss_error Metro samples (default: its own, 30000)")
    parser.add_argument("--threads", type=int, default=2, help="threads of the ppss tools (default 2)")
    parser.add_argument("--repeats", type=int, default=1, help="encode/decode repeats, median times (default 1)")
    parser.add_argument("--reference-surfaces", default="mls",
                        help="ppss_encode -reference_surface values, comma-separated (default mls; mls,points "
                             "adds rows 'e = X, points')")
    parser.add_argument("--no-level-errors", dest="level_errors", action="store_false",
                        help="skip the Metro error of every PPSS prefix in Table II")
    parser.add_argument("--codecs", default="PPSS,Draco,octree", help="subset of PPSS,Draco,octree to run")
    parser.add_argument("--quick", action="store_true",
                        help="smoke run: bunny, errors 1e-4,1e-3, Draco qp 10,12,14, two octree settings")
    parser.add_argument("--keep", action="store_true", help="keep the temporary directory")
    parser.add_argument("--self-test", action="store_true", help="check the parsers and the report, then exit")
    return parser


def check_arguments(parser, args):
    """Fills in the defaults (--quick's or the full ones) and parses the lists; returns the models and
    the codecs wanted (lower case)."""
    for key, default in (("models", DEFAULT_MODELS), ("errors", DEFAULT_ERRORS), ("draco_qp", DEFAULT_DRACO_QP),
                         ("octree_point_rel", DEFAULT_OCTREE_POINT_REL)):
        if getattr(args, key) is None:
            setattr(args, key, QUICK[key] if args.quick else default)
    if args.repeats < 1 or args.threads < 0 or args.samples < 0:
        raise SystemExit("--repeats must be >= 1, --threads and --samples >= 0")
    models_arg = [m.strip() for m in args.models.split(",") if m.strip()]
    args.errors = parse_float_list(args.errors, "errors")
    args.reference_surfaces = [s for s in args.reference_surfaces.split(",") if s]
    if not args.reference_surfaces or any(s not in ("mls", "points") for s in args.reference_surfaces):
        parser.error("--reference-surfaces: mls and/or points")
    args.draco_qp = parse_float_list(args.draco_qp, "draco-qp")
    args.octree_point_rel = parse_float_list(args.octree_point_rel, "octree-point-rel")
    args.octree_voxel_rel = parse_float_list(args.octree_voxel_rel, "octree-voxel-rel")
    wanted = {c.strip().lower() for c in args.codecs.split(",")}
    unknown = wanted - {"ppss", "draco", "octree"}
    if unknown:
        raise SystemExit("--codecs: unknown %s (PPSS, Draco, octree)" % ",".join(sorted(unknown)))
    return models_arg, wanted


def find_tools(build, wanted):
    """The tools' paths, the codecs that can run and the notes on those that cannot (each logged)."""
    tools = {
        "ppss_encode": os.path.join(build, "samples", "ppss_encode"),
        "ppss_decode": os.path.join(build, "samples", "ppss_decode"),
        "ppss_error": os.path.join(build, "samples", "ppss_error"),
        "pcl_octree_codec": os.path.join(build, "bench", "pcl_octree_codec"),
        "draco_encoder": shutil.which("draco_encoder"),
        "draco_decoder": shutil.which("draco_decoder"),
    }
    usable = lambda path: bool(path) and os.path.isfile(path) and os.access(path, os.X_OK)
    if not usable(tools["ppss_error"]):
        raise SystemExit("%s is missing: build the target ppss_error (bench/run_codec_bench.sh does)."
                         % tools["ppss_error"])
    global_notes = []
    enabled = {"PPSS": "ppss" in wanted, "Draco": "draco" in wanted, "PCL octree": "octree" in wanted}
    if enabled["PPSS"] and not (usable(tools["ppss_encode"]) and usable(tools["ppss_decode"])):
        missing = [t for t in ("ppss_encode", "ppss_decode") if not usable(tools[t])]
        global_notes.append("PPSS rows skipped: %s not found under %s/samples (build the targets)."
                            % (" and ".join(missing), build))
        enabled["PPSS"] = False
    if enabled["Draco"] and not (usable(tools["draco_encoder"]) and usable(tools["draco_decoder"])):
        global_notes.append("Draco rows skipped: draco_encoder/draco_decoder not on PATH (Debian package draco).")
        enabled["Draco"] = False
    if enabled["PCL octree"] and not usable(tools["pcl_octree_codec"]):
        global_notes.append("PCL octree rows skipped: %s not found (build the target pcl_octree_codec)."
                            % tools["pcl_octree_codec"])
        enabled["PCL octree"] = False
    for note in global_notes:
        log(note)
    return tools, enabled, global_notes


def measure_model(name, tools, enabled, args, tmp, runs, failures):
    """Runs every enabled codec on one model (its runs appended to runs); the model, or None (a failure
    noted) when its files are missing or hold no points."""
    pcd = os.path.join(args.data_dir, name + ".pcd")
    ply = os.path.join(args.data_dir, name + ".ply")
    if not (os.path.isfile(pcd) and os.path.isfile(ply)):
        failures.append("%s: %s or %s is missing" % (name, pcd, ply))
        return None
    try:
        xyz = read_pcd_xyz(pcd)
    except (OSError, ValueError) as e:
        failures.append(str(e))
        return None
    if not xyz:
        failures.append("%s: no points" % pcd)
        return None
    model = {"name": name, "pcd": pcd, "ply": ply, "xyz": xyz, "points": len(xyz),
             "diagonal": bbox_diagonal(xyz)}
    log("%s: %d points, D = %.6g" % (name, model["points"], model["diagonal"]))
    if enabled["PPSS"]:
        runs += ppss_runs(tools, model, args, tmp, failures)
    if enabled["Draco"]:
        runs += draco_runs(tools, model, args, tmp, failures)
    if enabled["PCL octree"]:
        runs += octree_runs(tools, model, args, tmp, failures)
    del model["xyz"]
    return model


def report_header(args, build, started, finished, load_start, global_notes, failures):
    """The report's title and its list of how it was measured (date, machine, command, tools, notes)."""
    lines = ["# Codec rate-distortion benchmark", ""]
    lines.append("- date: %s (%.0f s)" % (started.strftime("%Y-%m-%d %H:%M:%S %Z"),
                                          (finished - started).total_seconds()))
    lines.append("- machine: `nproc` = %s, CPU: %s, load average at start %s, at end %s"
                 % (nproc(), cpu_model(), load_start, loadavg()))
    lines.append("- command: `%s`" % " ".join(shlex.quote(a) for a in [shown_path(sys.argv[0])]
                                             + sys.argv[1:]))
    lines.append("- build: `%s`; Draco %s (draco_encoder -point_cloud -cl 10); PCL %s; %d thread(s) for the "
                 "ppss tools; %d repeat(s) of every encode/decode (median times)"
                 % (shown_path(build), package_version("draco") or "?",
                    package_version("libpcl-dev") or "?", args.threads, args.repeats))
    lines.append("- errors: ppss_error TEST data/NAME.pcd -mesh data/NAME.ply%s, in units of 1e-4 of R's "
                 "bounding-box diagonal D: Metro mean (MLS surface to MLS surface), accuracy mean (decoded "
                 "points to the mesh), coverage max (mesh samples to the nearest decoded point)"
                 % (" -samples %d" % args.samples if args.samples else ""))
    lines.append("- PCL octree: OctreePointCloudCompression<PointXYZ>, manual configuration, no voxel-grid "
                 "downsampling; for each point precision p the voxel size r among r/D in {%s} (with p < r <= "
                 "%g p) giving the smallest stream" % (", ".join("%g" % v for v in args.octree_voxel_rel),
                                                       OCTREE_MAX_RATIO))
    for note in global_notes:
        lines.append("- note: " + note)
    if failures:
        lines += ["", "Failed runs:"] + ["- " + f for f in failures]
    return lines


def main():
    parser = argument_parser()
    args = parser.parse_args()
    if args.self_test:
        return self_test()
    models_arg, wanted = check_arguments(parser, args)
    build = os.path.abspath(args.build)
    tools, enabled, global_notes = find_tools(build, wanted)

    os.makedirs(args.out, exist_ok=True)
    load_start = loadavg()
    started = datetime.datetime.now().astimezone()
    tmp = tempfile.mkdtemp(prefix="codec_bench_")
    models, runs, failures = [], [], []
    try:
        for name in models_arg:
            model = measure_model(name, tools, enabled, args, tmp, runs, failures)
            if model is not None:
                models.append(model)
    finally:
        if args.keep:
            log("Temporary files kept in %s" % tmp)
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    finished = datetime.datetime.now().astimezone()

    lines = report_header(args, build, started, finished, load_start, global_notes, failures)
    for model in models:
        lines += model_report(model, [r for r in runs if r["model"] == model["name"]], [])
    png = os.path.join(args.out, "codec_rate_distortion.png")
    if runs and write_plot(png, models, runs):
        lines += ["", "Plot: `%s`" % shown_path(png)]
    write_json(os.path.join(args.out, "codec_bench.json"),
               {"command": sys.argv, "date": started.isoformat(), "models": models, "runs": runs,
                "failures": failures, "notes": global_notes})
    print("\n".join(lines))
    return 1 if failures and not runs else 0


if __name__ == "__main__":
    sys.exit(main())
