#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Density benchmark: how well the codec's decoded clouds follow an unevenly sampled input's density.

For each cloud R and each encoder configuration:
- `ppss_encode R S.ppss -threads n [config args]`, `ppss_decode S.ppss DEC.pcd -threads n` (the repeats
  give median times);
- `spacing_compare R DEC.pcd`: the point spacing of DEC against R's, cell by cell, on one grid
  (eval::measureSpacingField; cells of 6 x R's 90th-percentile spacing);
- with a mesh, `ppss_error DEC R -mesh M` (accuracy mean, coverage max) and once per cloud
  `ppss_error R R -mesh M`: R's own coverage max, the reference of the coverage target.
Targets: decoded points 95-115% of R's, spacing ratio p99 <= 1.5, coverage max <= 1.1 x R's own.

The Markdown report goes to stdout and OUT/density_bench.txt, the raw figures to
OUT/density_bench.json, progress to stderr. A failing tool is a FAILED cell with its stderr tail,
never an abort. Usually run through bench/run_density_bench.sh, which builds the tools first.
Standard library only; reuses the helpers of bench/codec_bench.py (key=value parsing, formatting,
the machine's description).
"""

import argparse
import datetime
import os
import shlex
import shutil
import sys
import tempfile

sys.dont_write_bytecode = True  # no bench/__pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import codec_bench as cb  # noqa: E402

ROOT = cb.ROOT
log = cb.log
fmt = cb.fmt

# name -> how R is made, and the mesh (in --data-dir) when there is one.
UNEVEN = {"bunny_gradient": "bunny.ply", "horse_gradient": "horse.ply",
          "bunny_noisy": "bunny.ply", "horse_noisy": "horse.ply"}
FILES = {"kinect": "kinect_table_scene.pcd", "terrain": "terrain_fsite8.pcd"}
ALL_CLOUDS = tuple(UNEVEN) + tuple(FILES)
DEFAULT_CLOUDS = "bunny_gradient,horse_gradient,kinect,terrain"
UNEVEN_SCRIPT = os.path.join(ROOT, "scripts", "make_uneven_clouds.py")

# The targets.
COUNT_RANGE = (95.0, 115.0)    # decoded points, % of R's
RATIO_P99 = 1.5                # spacing ratio DEC / R, 99th percentile over R's cells
COVERAGE_RATIO = 1.1           # decoded coverage max / R's own coverage max

# Keys a newer ppss_encode prints about its schedule; shown when present.
ENCODER_KEYS = ("schedule", "reference_width", "rho0", "width0")
SPACING_KEYS = ("ref_points", "test_points", "cell", "ref_spacing_p90", "cells", "compared_cells", "missing_cells",
                "extra_cells", "ratio_median", "ratio_p99", "ratio_max", "ratio_p01", "count_ratio")
ERROR_KEYS = ("accuracy_mean", "accuracy_max", "coverage_mean", "coverage_max", "metro_mean", "test_points")


# -------------------------------------------------------------------------------------- processes
def tail(text, lines=3):
    """The last lines of a tool's stderr, on one line, safe in a Markdown cell."""
    parts = [l.strip() for l in text.strip().splitlines() if l.strip()][-lines:]
    return (" / ".join(parts) or "no message").replace("|", "\\|")


def run(cmd, what, timeout):
    """Run cmd in its own process group: (stdout, stderr, wall seconds). Raises cb.ToolError with the
    stderr tail on failure or timeout (the whole group is killed)."""
    returncode, out, err, wall = cb.communicate(cmd, what, timeout, cwd=ROOT)
    if returncode != 0:
        code = ("signal %d" % -returncode) if returncode < 0 else ("exit %d" % returncode)
        raise cb.ToolError("%s failed (%s): %s" % (what, code, tail(err)))
    return out, err, wall


def run_repeated(cmd, what, args, own_key):
    """cmd args.repeats times: (key=value pairs of the last run, median wall s, median own s)."""
    walls, owns, pairs = [], [], {}
    for _ in range(args.repeats):
        out, _, wall = run(cmd, what, args.timeout)
        pairs = cb.parse_kv(out)
        walls.append(wall)
        owns.append(cb.kv_float(pairs, own_key))
    return pairs, cb.median(walls), cb.median(owns)


# ------------------------------------------------------------------------------------------ inputs
def parse_uneven_output(text, out_dir):
    """{name: (path, points or None)} from make_uneven_clouds.py's `file=... points=...` lines."""
    found = {}
    for line in text.splitlines():
        pairs = cb.parse_kv(line)
        if "file" not in pairs:
            continue
        path = pairs["file"]
        if not os.path.isabs(path):  # relative to the script's working directory (ROOT), else to DIR
            beside = os.path.join(ROOT, path)
            path = beside if os.path.exists(beside) else os.path.join(out_dir, path)
        name = os.path.splitext(os.path.basename(path))[0]
        found[name] = (path, cb.kv_int(pairs, "points"))
    return found


def uneven_clouds(args, tmp):
    """The clouds of make_uneven_clouds.py: {name: (path, points)}, or a ToolError's text for all."""
    if args.uneven_dir:
        directory, found = os.path.abspath(args.uneven_dir), {}
        source = "`%s`" % cb.shown_path(directory)
    else:
        script = os.path.abspath(args.uneven_script)
        if not os.path.isfile(script):
            return {}, "%s not found (it makes the uneven clouds; or give --uneven-dir)" % cb.shown_path(script)
        directory = os.path.join(tmp, "uneven")
        os.makedirs(directory, exist_ok=True)
        log("making the uneven clouds: %s --out %s" % (cb.shown_path(script), directory))
        try:
            cmd = [sys.executable, script, "--out", directory]
            if args.data_dir != os.path.join(ROOT, "data"):
                cmd += ["--data", args.data_dir]
            out, _, _ = run(cmd, "make_uneven_clouds.py", args.timeout)
        except cb.ToolError as e:
            return {}, str(e)
        found = parse_uneven_output(out, directory)
        source = "`%s --out DIR`" % cb.shown_path(script)
    for name in UNEVEN:  # files the script wrote but did not list
        path = os.path.join(directory, name + ".pcd")
        if name not in found and os.path.isfile(path):
            found[name] = (path, None)
    return {"clouds": found, "source": source}, None


def prepare(name, args, tools, tmp, uneven):
    """{name, pcd (R, finite points only), mesh or None, points or None, source}. Raises cb.ToolError."""
    if name in UNEVEN:
        made, error = uneven
        if error:
            raise cb.ToolError(error)
        if name not in made["clouds"]:
            raise cb.ToolError("%s.pcd was not made by %s" % (name, made["source"].strip("`")))
        path, points = made["clouds"][name]
        if points is None:  # not listed by the script (or --uneven-dir): count the file's finite points
            try:
                points = len(cb.read_pcd_xyz(path))
            except (OSError, ValueError, KeyError):
                points = None
        mesh = os.path.join(args.data_dir, UNEVEN[name])
        has_mesh = os.path.isfile(mesh)
        return {"name": name, "pcd": path, "mesh": mesh if has_mesh else None, "points": points,
                "source": "%s from %s, mesh %s%s" % (os.path.basename(path), made["source"], cb.shown_path(mesh),
                                                     "" if has_mesh else " (MISSING: no accuracy or coverage)")}
    raw = os.path.join(args.data_dir, FILES[name])
    if not os.path.isfile(raw):
        raise cb.ToolError("%s not found" % cb.shown_path(raw))
    # A finite-only x, y, z copy (as speed_bench.py does): every tool sees the same points, and the
    # count of R is that of the points coded.
    pcd = os.path.join(tmp, name + "_finite.pcd")
    out, _, _ = run([tools["make_height_field"], "-finite", raw, pcd], "make_height_field -finite " + name,
                    args.timeout)
    pairs = cb.parse_kv(out)
    return {"name": name, "pcd": pcd, "mesh": None, "points": cb.kv_int(pairs, "points"),
            "source": "the %s finite points of %s's %s (make_height_field -finite), no mesh"
                      % (fmt(cb.kv_int(pairs, "points")), cb.shown_path(raw), fmt(cb.kv_int(pairs, "input_points")))}


def measure_error(tools, test, ref, mesh, args):
    cmd = [tools["ppss_error"], test, ref, "-mesh", mesh, "-threads", str(args.threads)]
    if args.samples:
        cmd += ["-samples", str(args.samples)]
    out, _, _ = run(cmd, "ppss_error", args.timeout)
    pairs = cb.parse_kv(out)
    return {key: cb.kv_float(pairs, key) for key in ERROR_KEYS}


def own_coverage(cloud, tools, args):
    """R against its own mesh: R's coverage max (the reference of the coverage target)."""
    if not cloud.get("mesh"):
        return
    log("  ppss_error %s against its own mesh" % cloud["name"])
    try:
        cloud["own_error"] = measure_error(tools, cloud["pcd"], cloud["pcd"], cloud["mesh"], args)
    except cb.ToolError as e:
        cloud["own_error_failed"] = str(e)


# -------------------------------------------------------------------------------------------- runs
def step(run_entry, name, fn):
    """Run fn(); a cb.ToolError is recorded as run_entry['failed'][name] (its message); returns fn()'s
    value or None."""
    try:
        return fn()
    except cb.ToolError as e:
        run_entry.setdefault("failed", {})[name] = str(e)
        log("    " + str(e))
        return None


def one_run(cloud, config, tools, args, tmp):
    label, extra = config
    tag = "%s_%s" % (cloud["name"], "".join(c if c.isalnum() else "_" for c in label))
    stream, decoded = os.path.join(tmp, tag + ".ppss"), os.path.join(tmp, tag + "_dec.pcd")
    entry = {"cloud": cloud["name"], "config": label, "config_args": extra}
    log("  %s, config %s" % (cloud["name"], label))
    encode = [tools["ppss_encode"], cloud["pcd"], stream, "-threads", str(args.threads)] + extra
    entry["encode_cmd"] = encode
    enc = step(entry, "ppss_encode", lambda: run_repeated(encode, "ppss_encode", args, "encode_seconds"))
    if enc is None:
        return entry
    pairs, entry["encode_wall_s"], entry["encode_own_s"] = enc
    entry["encoder"] = pairs
    decode = [tools["ppss_decode"], stream, decoded, "-threads", str(args.threads)]
    dec = step(entry, "ppss_decode", lambda: run_repeated(decode, "ppss_decode", args, "decode_seconds"))
    if dec is None:
        return entry
    pairs, entry["decode_wall_s"], entry["decode_own_s"] = dec
    entry["decoder"] = pairs
    spacing = step(entry, "spacing_compare", lambda: run([tools["spacing_compare"], cloud["pcd"], decoded],
                                                         "spacing_compare", args.timeout))
    if spacing is not None:
        pairs = cb.parse_kv(spacing[0])
        entry["spacing"] = {key: cb.kv_float(pairs, key) for key in SPACING_KEYS}
        entry["spacing"]["worst_place"] = pairs.get("worst_place")
    if cloud.get("mesh"):
        entry["error"] = step(entry, "ppss_error",
                              lambda: measure_error(tools, decoded, cloud["pcd"], cloud["mesh"], args))
    return entry


# ------------------------------------------------------------------------------------------- report
def verdict(ok):
    return "" if ok is None else (" ok" if ok else " MISS")


def r_points(cloud, entry):
    return cb.kv_int(entry.get("encoder") or {}, "input_points") or cloud.get("points")


def out_points(entry):
    return cb.kv_int(entry.get("decoder") or {}, "points") or cb.kv_int(entry.get("encoder") or {}, "output_points")


def time_cell(wall, own):
    if wall is None:
        return "n/a"
    return "%s (%s)" % (fmt(wall), fmt(own)) if own is not None else fmt(wall)


def failed_cell(entry, *steps):
    """'FAILED' when any of steps failed or did not run because an earlier one failed; else None."""
    failed = entry.get("failed", {})
    order = ["ppss_encode", "ppss_decode"]
    for s in steps:
        if s in failed:
            return "FAILED"
        if s in order and any(o in failed for o in order[:order.index(s)]):
            return "FAILED"
        if s not in order and any(o in failed for o in order):
            return "FAILED"
    return None


def row(cloud, entry):
    if "prepare_failed" in cloud:
        return [cloud["name"], "FAILED"] + ["–"] * 12 + ["input: " + cloud["prepare_failed"].replace("|", "\\|")]
    failed = entry.get("failed", {})
    points, output = r_points(cloud, entry), out_points(entry)
    enc, sp, err = entry.get("encoder") or {}, entry.get("spacing") or {}, entry.get("error") or {}
    share = 100.0 * output / points if output is not None and points else None
    p99 = sp.get("ratio_p99")
    own = (cloud.get("own_error") or {}).get("coverage_max")
    cov = err.get("coverage_max")
    cov_ratio = cov / own if cov is not None and own else None
    cells = [cloud["name"], fmt(points),
             failed_cell(entry, "ppss_decode") or fmt(output),
             failed_cell(entry, "ppss_decode") or ("%.1f%%" % share + verdict(
                 COUNT_RANGE[0] <= share <= COUNT_RANGE[1]) if share is not None else "n/a")]
    sp_fail = failed_cell(entry, "spacing_compare")
    cells += [sp_fail or fmt(sp.get("ratio_median")),
              sp_fail or (fmt(p99) + verdict(p99 <= RATIO_P99) if p99 is not None else "n/a"),
              sp_fail or fmt(sp.get("ratio_max")),
              sp_fail or ("%s of %s" % (fmt(cb.kv_int(sp, "missing_cells")), fmt(cb.kv_int(sp, "cells")))
                          if sp.get("cells") is not None else "n/a")]
    if cloud.get("mesh"):
        err_fail = failed_cell(entry, "ppss_error")
        own_text = fmt(own) if own is not None else ("FAILED" if "own_error_failed" in cloud else "n/a")
        cells += [err_fail or "%s vs %s (%sx%s)" % (fmt(cov), own_text, fmt(cov_ratio),
                                                     verdict(cov_ratio <= COVERAGE_RATIO) if cov_ratio else ""),
                  err_fail or "%s (R: %s)" % (fmt(err.get("accuracy_mean")),
                                              fmt((cloud.get("own_error") or {}).get("accuracy_mean")))]
    else:
        cells += ["no mesh", "no mesh"]
    settings = ", ".join("%s=%s" % (k, enc[k]) for k in ENCODER_KEYS if k in enc)
    cells += [failed_cell(entry, "ppss_encode") or fmt(cb.kv_float(enc, "bits_per_input_point")),
              failed_cell(entry, "ppss_encode") or time_cell(entry.get("encode_wall_s"), entry.get("encode_own_s")),
              failed_cell(entry, "ppss_decode") or time_cell(entry.get("decode_wall_s"), entry.get("decode_own_s")),
              settings or "–"]
    notes = ["%s: %s" % (s, m.replace("|", "\\|")) for s, m in failed.items()]
    if cloud.get("own_error_failed"):
        notes.append("R's own ppss_error: " + cloud["own_error_failed"].replace("|", "\\|"))
    return cells + ["; ".join(notes) or "–"]


HEADER = ["cloud", "R points", "output points", "% of R (95-115)", "spacing ratio median", "ratio p99 (<= 1.5)",
          "ratio max", "missing cells", "coverage max vs R's own (<= 1.1x)", "accuracy mean", "bits/input point",
          "encode s", "decode s", "encoder schedule keys", "failures"]


def config_section(config, clouds, runs):
    label, extra = config
    lines = ["", "## Config `%s`: `ppss_encode R S.ppss%s`" % (label, (" " + " ".join(shlex.quote(a) for a in extra))
                                                               if extra else ""), ""]
    rows = []
    for cloud in clouds:
        entry = runs.get((cloud["name"], label), {})
        rows.append(row(cloud, entry))
    worst = ["%s %s at (%s)" % (cloud["name"], fmt((runs[(cloud["name"], label)]["spacing"] or {}).get("ratio_max")),
                                runs[(cloud["name"], label)]["spacing"].get("worst_place") or "?")
             for cloud in clouds if (runs.get((cloud["name"], label)) or {}).get("spacing")]
    return lines + cb.table(HEADER, rows) + ([""] + ["Largest ratio (the cell's centroid, R's coordinates): "
                                                     + "; ".join(worst) + "."] if worst else [])


def report(ctx):
    args = ctx["args"]
    lines = ["# Density benchmark: decoded spacing against an uneven input's", ""]
    lines += ["Clouds:", ""]
    for cloud in ctx["clouds"]:
        lines.append("- %s: %s" % (cloud["name"], cloud.get("source") or ("FAILED: " + cloud.get("prepare_failed", ""))))
    for config in ctx["configs"]:
        lines += config_section(config, ctx["clouds"], ctx["runs"])
    lines += ["",
              "Spacing ratio: DEC's spacing / R's in each cell of R's spacing field (`spacing_compare R DEC.pcd`: "
              "`eval::measureSpacingField` on one grid of cells of 6 x R's 90th-percentile spacing d_8 / sqrt(8/pi); "
              "a cell counts with >= 8 points that measure the spacing); median, 99th percentile and maximum over "
              "R's cells that DEC also has. Missing cells: R's cells DEC has not (holes, or DEC too sparse there "
              "to measure). Coverage and accuracy: `ppss_error DEC R -mesh M -threads %d` in units of 1e-4 of R's "
              "bounding-box diagonal; R's own coverage: `ppss_error R R -mesh M`. Times: the process's wall clock, "
              "median of %d run(s), the tool's own figure in parentheses. Targets marked ok / MISS."
              % (args.threads, args.repeats), ""]
    lines += ["- command: `%s`" % " ".join(shlex.quote(a) for a in [cb.shown_path(sys.argv[0])] + sys.argv[1:]),
              "- date: %s (%.0f s)" % (ctx["started"].strftime("%Y-%m-%d %H:%M:%S %Z"),
                                       (ctx["finished"] - ctx["started"]).total_seconds()),
              "- machine: `nproc` = %s, CPU: %s; load average at start %s, at end %s"
              % (cb.nproc(), cb.cpu_model(), ctx["load_start"], cb.loadavg()),
              "- build: `%s`; %d thread(s) for the ppss tools" % (cb.shown_path(args.build), args.threads)]
    lines += ["- note: " + n for n in ctx["notes"]]
    return lines


# --------------------------------------------------------------------------------------- arguments
def parse_configs(text):
    """'NAME=ARGS;NAME=ARGS' -> [(name, [args])] (ARGS split like a shell)."""
    configs = []
    for part in text.split(";"):
        if not part.strip():
            continue
        if "=" not in part:
            raise SystemExit("--configs: %r is not NAME=ARGS" % part)
        name, rest = part.split("=", 1)
        name = name.strip()
        if not name or name in [c[0] for c in configs]:
            raise SystemExit("--configs: empty or repeated name in %r" % text)
        try:
            configs.append((name, shlex.split(rest)))
        except ValueError as e:
            raise SystemExit("--configs: %s in %r" % (e, rest))
    if not configs:
        raise SystemExit("--configs: no configuration in %r" % text)
    return configs


def parse_args(argv=None):
    p = argparse.ArgumentParser(description="How well the codec's decoded clouds follow an uneven input's density. "
                                            "Markdown report on stdout and in OUT/density_bench.txt.")
    p.add_argument("--configs", default="default=",
                   help="'NAME=ARGS;NAME=ARGS': a label and the extra ppss_encode arguments of each configuration "
                        "(default 'default=', no extra argument)")
    p.add_argument("--clouds", default=DEFAULT_CLOUDS, help="comma-separated subset of %s (default %s)"
                                                            % (",".join(ALL_CLOUDS), DEFAULT_CLOUDS))
    p.add_argument("--repeats", type=int, default=1, help="encode/decode runs, median times (default 1)")
    p.add_argument("--threads", type=int, default=2, help="threads of the ppss tools (default 2)")
    p.add_argument("--samples", type=int, default=0, help="ppss_error Metro samples (default: its own)")
    p.add_argument("--timeout", type=float, default=1800.0, help="seconds per process (default 1800)")
    p.add_argument("--build", default=os.path.join(ROOT, "build"), help="build directory (default build/)")
    p.add_argument("--out", default=os.path.join(ROOT, "out"), help="output directory (default out/)")
    p.add_argument("--data-dir", default=os.path.join(ROOT, "data"), help="meshes, Kinect and terrain (default data/)")
    p.add_argument("--uneven-dir", default=None, help="take the uneven clouds (NAME.pcd) from this directory instead "
                                                      "of running the script")
    p.add_argument("--uneven-script", default=UNEVEN_SCRIPT, help="the script that makes them (default "
                                                                  "scripts/make_uneven_clouds.py)")
    p.add_argument("--keep", action="store_true", help="keep the temporary directory")
    p.add_argument("--note", action="append", default=[], help="a line for the report (repeatable)")
    p.add_argument("--self-test", action="store_true", help="check the parsers and the report, then exit")
    args = p.parse_args(argv)
    if args.self_test:
        return args
    if args.repeats < 1 or args.threads < 0 or args.samples < 0 or args.timeout <= 0:
        raise SystemExit("--repeats must be >= 1, --threads and --samples >= 0, --timeout > 0")
    args.configs = parse_configs(args.configs)
    names = [n.strip() for n in args.clouds.split(",") if n.strip()]
    unknown = [n for n in names if n not in ALL_CLOUDS]
    if unknown or not names:
        raise SystemExit("--clouds: expected names of %s, got %r" % (",".join(ALL_CLOUDS), args.clouds))
    args.clouds = list(dict.fromkeys(names))
    args.build, args.out, args.data_dir = (os.path.abspath(p) for p in (args.build, args.out, args.data_dir))
    return args


def usable(path):
    return bool(path) and os.path.isfile(path) and os.access(path, os.X_OK)


def find_tools(build):
    tools = {name: os.path.join(build, "samples", name) for name in ("ppss_encode", "ppss_decode", "ppss_error")}
    for name in ("spacing_compare", "make_height_field"):
        tools[name] = os.path.join(build, "bench", name)
    missing = [path for path in tools.values() if not usable(path)]
    if missing:
        raise SystemExit("missing: %s (build the targets; bench/run_density_bench.sh does)" % ", ".join(missing))
    return tools


# -------------------------------------------------------------------------------------------- main
def write_atomically(path, text):
    fd, tmp = tempfile.mkstemp(prefix=".density_bench_", dir=os.path.dirname(os.path.abspath(path)))
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)


def run_all(args, tools, tmp):
    wants_uneven = any(n in UNEVEN for n in args.clouds)
    uneven = uneven_clouds(args, tmp) if wants_uneven else ({}, None)
    clouds = []
    for name in args.clouds:
        log("cloud %s" % name)
        try:
            cloud = prepare(name, args, tools, tmp, uneven)
        except (cb.ToolError, OSError) as e:
            log("  " + str(e))
            clouds.append({"name": name, "prepare_failed": str(e)})
            continue
        own_coverage(cloud, tools, args)
        clouds.append(cloud)
    runs = {}
    for config in args.configs:
        log("config %s: ppss_encode ... %s" % (config[0], " ".join(config[1])))
        for cloud in clouds:
            if "prepare_failed" not in cloud:
                runs[(cloud["name"], config[0])] = one_run(cloud, config, tools, args, tmp)
    return clouds, runs


def main(argv=None):
    args = parse_args(argv)
    if args.self_test:
        return self_test()
    tools = find_tools(args.build)
    os.makedirs(args.out, exist_ok=True)
    load_start, started = cb.loadavg(), datetime.datetime.now().astimezone()
    tmp = tempfile.mkdtemp(prefix="density_bench_")
    try:
        clouds, runs = run_all(args, tools, tmp)
    finally:
        if args.keep:
            log("Temporary files kept in %s" % tmp)
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    ctx = {"args": args, "configs": args.configs, "clouds": clouds, "runs": runs, "notes": args.note,
           "load_start": load_start, "started": started, "finished": datetime.datetime.now().astimezone()}
    text = "\n".join(report(ctx)) + "\n"
    write_atomically(os.path.join(args.out, "density_bench.txt"), text)
    cb.write_json(os.path.join(args.out, "density_bench.json"), {
        "command": sys.argv, "date": started.isoformat(), "build": args.build, "repeats": args.repeats,
        "threads": args.threads, "machine": {"nproc": cb.nproc(), "cpu": cb.cpu_model(), "load_start": load_start,
                                             "load_end": cb.loadavg()},
        "configs": [{"name": n, "args": a} for n, a in args.configs], "clouds": clouds,
        "runs": list(runs.values()), "notes": args.note})
    sys.stdout.write(text)
    return 0 if any("spacing" in r for r in runs.values()) else 1


# ---------------------------------------------------------------------------------------- self-test
def self_test():
    assert parse_configs("default=") == [("default", [])]
    assert parse_configs("uniform=-schedule uniform;local=-schedule local -rho 0.01") == [
        ("uniform", ["-schedule", "uniform"]), ("local", ["-schedule", "local", "-rho", "0.01"])]
    for bad in ("x", "a=;a=-levels 2", ";"):
        try:
            parse_configs(bad)
        except SystemExit:
            continue
        raise AssertionError("accepted --configs %r" % bad)
    found = parse_uneven_output("some text\nfile=/d/bunny_gradient.pcd points=12000\nfile=/d/horse_noisy.pcd "
                                "points=48485\n", "/d")
    assert found == {"bunny_gradient": ("/d/bunny_gradient.pcd", 12000), "horse_noisy": ("/d/horse_noisy.pcd", 48485)}
    assert tail("a\nb | c\n\nd\ne\n") == "b \\| c / d / e"
    cloud = {"name": "bunny_gradient", "mesh": "m.ply", "points": 1000,
             "own_error": {"coverage_max": 80.0, "accuracy_mean": 0.5}}
    entry = {"encoder": {"input_points": "1000", "bits_per_input_point": "9.5", "schedule": "local"},
             "decoder": {"points": "1100"}, "encode_wall_s": 1.0, "encode_own_s": 0.5, "decode_wall_s": 0.4,
             "spacing": {"ratio_median": 1.0, "ratio_p99": 1.6, "ratio_max": 2.0, "missing_cells": 2.0,
                         "cells": 300.0},
             "error": {"coverage_max": 84.0, "accuracy_mean": 0.7}}
    cells = row(cloud, entry)
    assert len(cells) == len(HEADER), (len(cells), len(HEADER))
    assert cells[3] == "110.0% ok" and cells[5] == "1.60 MISS" and cells[7] == "2 of 300", cells
    assert cells[8] == "84.0 vs 80.0 (1.05x ok)" and cells[13] == "schedule=local" and cells[14] == "–", cells
    failed = {"encoder": entry["encoder"], "failed": {"ppss_decode": "ppss_decode failed (exit 1): bad"}}
    cells = row(cloud, failed)
    assert cells[2] == "FAILED" and cells[5] == "FAILED" and cells[8] == "FAILED" and cells[10] == "9.50", cells
    assert cells[14] == "ppss_decode: ppss_decode failed (exit 1): bad", cells
    cells = row({"name": "terrain", "mesh": None}, {"encoder": entry["encoder"], "decoder": entry["decoder"],
                                                    "failed": {"spacing_compare": "x"}})
    assert cells[4] == "FAILED" and cells[8] == "no mesh" and cells[2] == "1,100", cells
    assert len(row({"name": "kinect", "prepare_failed": "data/x.pcd not found"}, {})) == len(HEADER)
    print("density_bench.py self-test: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
