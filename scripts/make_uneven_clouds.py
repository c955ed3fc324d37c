#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Deterministic unevenly sampled and noisy test clouds from the bundled models.

For each model NAME (data/NAME.pcd, binary PCD with fields x y z float32) it writes to OUT:

- NAME_gradient.pcd: a density gradient. Every point is projected on the longest axis of the
  cloud's bounding box, t in [0, 1] from the minimum to the maximum, and kept with probability
  p(t) = ratio^(-t): all points at t = 0, 1/ratio of them at t = 1, falling log-linearly between.
- NAME_noisy.pcd: every point of the model plus isotropic Gaussian noise of standard deviation
  sigma = noise x s, s the model's mean point spacing estimated as estimatePointSpacing does in
  C++ (include/pcl_ppss/impl/point_spacing.hpp): the mean over up to 20,000 evenly strided finite
  points of d_8 / sqrt(8 / pi), d_8 the distance to the 8th nearest neighbour other than the point.

The random numbers come from np.random.default_rng(seed + i), i the model's 0-based position in
--models: first one uniform draw per point for the gradient, then three normal draws per point for
the noise, so every run with the same arguments writes the same bytes. The ground truth of both
clouds stays the model's mesh data/NAME.ply (not copied). Non-finite input points are dropped from
the gradient cloud (they have no t) and stay non-finite in the noisy one.

Output files are binary PCD (VERSION 0.7, FIELDS x y z, float32, HEIGHT 1, DATA binary). stdout gets
one line per file written and nothing else:
  file=PATH points=N source_points=M spacing=S ratio=R seed=SEED
where spacing is the source model's estimated mean spacing s (so sigma = noise x spacing), points the
points written, source_points the model's points and seed the generator's seed (seed + i); the
mesh paths go to stderr.
Input that is not a binary x y z float32 PCD (ascii, binary_compressed, other fields) is rejected
with a message on stderr and exit code 2.

  scripts/make_uneven_clouds.py [--data DIR] [--out DIR] [--models bunny,horse] [--seed 1]
                                [--ratio 10] [--noise 0.5]
  scripts/make_uneven_clouds.py --self-test       # synthetic plane checks, exit 0 (pass) or 1

Needs only Debian's /usr/bin/python3 and numpy (python3-numpy); scipy (python3-scipy) is used for
the nearest-neighbour search when it is installed.
"""

import argparse
import io
import math
import os
import sys

import numpy as np

# The k-nearest-neighbour search of the spacing estimate: scipy.spatial.cKDTree when this Python has
# scipy (python3-scipy), else a numpy brute force over the strided sample in chunks (same result,
# O(samples x points) time: a few seconds for the bundled models).
try:
    from scipy.spatial import cKDTree
except ImportError:  # pragma: no cover - depends on the machine
    cKDTree = None

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_DATA = os.path.join(ROOT, "data")
DEFAULT_OUT = os.path.join(ROOT, "out", "uneven")

SPACING_K = 8                # as estimatePointSpacing
SPACING_MAX_SAMPLES = 20000  # as estimatePointSpacing
MAX_HEADER_BYTES = 1 << 16


class PcdError(Exception):
    """A file that this script does not read (exit code 2)."""


def log(message):
    print(message, file=sys.stderr, flush=True)


def shown_path(path):
    """A path relative to the repository when it lies inside it, else absolute."""
    path = os.path.abspath(path)
    return os.path.relpath(path, ROOT) if path.startswith(ROOT + os.sep) else path


# ------------------------------------------------------------------------------------------ PCD I/O
def parse_pcd(data, name):
    """The points (n x 3 float32) of a binary PCD with fields x y z float32, given as bytes."""
    header = {}
    offset = 0
    while "DATA" not in header:
        end = data.find(b"\n", offset, MAX_HEADER_BYTES)
        if end < 0:
            raise PcdError("%s: not a PCD file (no DATA line in the first %d bytes)" % (name, MAX_HEADER_BYTES))
        line = data[offset:end].decode("ascii", "replace").strip()
        offset = end + 1
        if not line or line.startswith("#"):
            continue
        words = line.split()
        header[words[0].upper()] = words[1:]
    kind = " ".join(header["DATA"]).lower()
    if kind != "binary":
        raise PcdError("%s: PCD 'DATA %s' is not supported: only 'DATA binary' is read "
                       "(convert with: pcl_convert_pcd_ascii_binary IN OUT 1)" % (name, kind or "?"))
    fields = header.get("FIELDS", [])
    sizes = header.get("SIZE", [])
    types = [t.upper() for t in header.get("TYPE", [])]
    counts = header.get("COUNT", ["1"] * len(fields))
    if fields != ["x", "y", "z"] or sizes != ["4"] * 3 or types != ["F"] * 3 or counts != ["1"] * 3:
        raise PcdError("%s: PCD fields %s (SIZE %s, TYPE %s, COUNT %s) are not supported: only "
                       "'FIELDS x y z' of float32 (SIZE 4 4 4, TYPE F F F, COUNT 1 1 1) is read"
                       % (name, " ".join(fields) or "?", " ".join(sizes), " ".join(types), " ".join(counts)))
    try:
        width = int(header.get("WIDTH", ["0"])[0])
        height = int(header.get("HEIGHT", ["1"])[0])
        points = int(header["POINTS"][0]) if "POINTS" in header else width * height
    except (ValueError, IndexError):
        raise PcdError("%s: bad WIDTH, HEIGHT or POINTS in the PCD header" % name)
    if points < 0 or points != width * height:
        raise PcdError("%s: POINTS %d is not WIDTH x HEIGHT = %d x %d" % (name, points, width, height))
    need = 12 * points
    if len(data) - offset < need:
        raise PcdError("%s: truncated binary PCD data (%d bytes for %d points, %d needed)"
                       % (name, len(data) - offset, points, need))
    # Binary PCD is the in-memory layout of the points: little-endian on every platform PCL runs on.
    return np.frombuffer(data, dtype="<f4", count=3 * points, offset=offset).reshape(points, 3).astype(np.float32)


def read_pcd(path):
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise PcdError("%s: %s" % (path, e.strerror or e))
    return parse_pcd(data, path)


def pcd_bytes(points):
    """A binary PCD (the header layout of data/bunny.pcd) of n x 3 points, as bytes."""
    points = np.ascontiguousarray(points, dtype="<f4")
    n = len(points)
    header = ("# .PCD v0.7 - Point Cloud Data file format\n"
              "VERSION 0.7\n"
              "FIELDS x y z\n"
              "SIZE 4 4 4\n"
              "TYPE F F F\n"
              "COUNT 1 1 1\n"
              "WIDTH %d\n"
              "HEIGHT 1\n"
              "VIEWPOINT 0 0 0 1 0 0 0\n"
              "POINTS %d\n"
              "DATA binary\n" % (n, n))
    return header.encode("ascii") + points.tobytes()


def write_pcd(path, points):
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(pcd_bytes(points))
    os.replace(tmp, path)


# ------------------------------------------------------------------------------------------ spacing
def kth_distances_brute(points, queries, k):
    """Distance from every query to its k-th nearest point of points (the query itself counting as
    the first when it is one of them), by brute force in chunks of queries."""
    chunk = max(1, 4000000 // max(1, len(points)))
    out = np.empty(len(queries))
    for start in range(0, len(queries), chunk):
        q = queries[start:start + chunk]
        d2 = np.zeros((len(q), len(points)))
        for axis in range(3):  # differences, not |a|^2 + |b|^2 - 2ab: exact for large offsets too
            d2 += (q[:, axis:axis + 1] - points[None, :, axis]) ** 2
        out[start:start + len(q)] = np.sqrt(np.partition(d2, k - 1, axis=1)[:, k - 1])
    return out


def kth_distances(points, queries, k, brute=False):
    if cKDTree is not None and not brute:
        distances, _ = cKDTree(points).query(queries, k=k)
        return distances[:, k - 1]
    return kth_distances_brute(points, queries, k)


def estimate_point_spacing(points, brute=False):
    """Mean point spacing as pcl_ppss::estimatePointSpacing: 0 for 8 finite points or fewer."""
    finite = points[np.isfinite(points).all(axis=1)].astype(np.float64)
    if len(finite) <= SPACING_K:
        return 0.0
    stride = (len(finite) + SPACING_MAX_SAMPLES - 1) // SPACING_MAX_SAMPLES
    d = kth_distances(finite, finite[::stride], SPACING_K + 1, brute)  # + 1: the point itself
    mean = float(np.mean(d))
    if not mean > 0.0:
        return 0.0
    return mean / math.sqrt(SPACING_K / math.pi)


# ------------------------------------------------------------------------------------------ clouds
def gradient_keep(points, ratio, rng):
    """Keep mask of the density gradient and t of every point (NaN for non-finite points). Draws
    exactly one uniform per input point, finite or not."""
    u = rng.random(len(points))
    finite = np.isfinite(points).all(axis=1)
    t = np.full(len(points), np.nan)
    if finite.any():
        p64 = points[finite].astype(np.float64)
        lo, hi = p64.min(axis=0), p64.max(axis=0)
        axis = int(np.argmax(hi - lo))
        extent = hi[axis] - lo[axis]
        t[finite] = (p64[:, axis] - lo[axis]) / extent if extent > 0 else 0.0
    keep = finite.copy()
    keep[finite] = u[finite] < np.power(float(ratio), -t[finite])
    return keep, t


def noisy(points, sigma, rng):
    noise = rng.standard_normal((len(points), 3)) * sigma
    return (points.astype(np.float64) + noise).astype(np.float32)


def make_model(points, ratio, noise, rng):
    """(gradient cloud, noisy cloud, spacing) of one model."""
    keep, _ = gradient_keep(points, ratio, rng)
    spacing = estimate_point_spacing(points)
    return points[keep], noisy(points, noise * spacing, rng), spacing


# ------------------------------------------------------------------------------------------ self-test
def synthetic_plane(n, seed):
    """n uniform points on a tilted 1 x 10 rectangle, long along y: z = 0.1 x."""
    rng = np.random.default_rng(seed)
    x = rng.random(n)
    y = 10.0 * rng.random(n)
    return np.stack([x, y, 0.1 * x], axis=1).astype(np.float32)


def self_test(ratio, seed):
    failures = []

    def check(ok, what):
        print("%s: %s" % ("ok" if ok else "FAIL", what))
        if not ok:
            failures.append(what)

    plane = synthetic_plane(400000, 12345)
    # 1. The gradient: kept points per unit length in the first and the last 5% of the long axis.
    keep, t = gradient_keep(plane, ratio, np.random.default_rng(seed))
    band = 0.05
    length = 10.0
    near0 = np.count_nonzero(keep & (t <= band)) / (band * length)
    near1 = np.count_nonzero(keep & (t >= 1.0 - band)) / (band * length)
    measured = near0 / near1 if near1 > 0 else float("inf")
    check(abs(measured / ratio - 1.0) <= 0.30,
          "gradient keeps %.4g points per unit length near t=0, %.4g near t=1: %.3g x (ratio %g, within 30%%)"
          % (near0, near1, measured, ratio))
    # The log-linear profile: slope of log(kept / source) over 20 bands = -ln(ratio).
    edges = np.linspace(0.0, 1.0, 21)
    bins = np.clip(np.digitize(t, edges) - 1, 0, 19)
    kept = np.bincount(bins[keep], minlength=20)
    source = np.bincount(bins, minlength=20)
    centres = 0.5 * (edges[:-1] + edges[1:])
    ok = bool(np.all(kept > 0))
    fitted = math.exp(-np.polyfit(centres, np.log(kept / source), 1)[0]) if ok else float("nan")
    check(ok and abs(fitted / ratio - 1.0) <= 0.10,
          "log-linear fit of the kept fraction over 20 bands: %.3g x end to end (ratio %g, within 10%%)"
          % (fitted, ratio))
    # 2. Determinism: the same seed gives the same bytes, another seed other bytes.
    g1, n1, s1 = make_model(plane, ratio, 0.5, np.random.default_rng(seed))
    g2, n2, s2 = make_model(plane, ratio, 0.5, np.random.default_rng(seed))
    g3, n3, _ = make_model(plane, ratio, 0.5, np.random.default_rng(seed + 1))
    check(pcd_bytes(g1) == pcd_bytes(g2) and pcd_bytes(n1) == pcd_bytes(n2) and s1 == s2,
          "two runs with seed %d write identical gradient (%d points) and noisy clouds" % (seed, len(g1)))
    check((ratio == 1.0 or pcd_bytes(g1) != pcd_bytes(g3)) and pcd_bytes(n1) != pcd_bytes(n3),
          "seed %d gives other clouds" % (seed + 1))
    # 3. The spacing estimate: a uniform sample of density rho has s about 1 / sqrt(rho) (the
    # estimator's own bias near the border aside), and the brute force agrees with the k-d tree.
    small = synthetic_plane(5000, 7)
    area = 10.0 * math.sqrt(1.0 + 0.1 ** 2)
    expected = math.sqrt(area / len(small))
    s = estimate_point_spacing(small)
    check(abs(s / expected - 1.0) <= 0.15,
          "spacing of 5000 uniform points on the plane %.4g, 1/sqrt(density) %.4g" % (s, expected))
    if cKDTree is not None:
        s_brute = estimate_point_spacing(small, brute=True)
        check(abs(s_brute - s) <= 1e-12 * s, "brute-force spacing %.17g = k-d tree spacing %.17g" % (s_brute, s))
    else:
        print("note: no scipy, the brute-force spacing search was used")
    # 4. The noise: sigma = 0.5 x spacing, measured on the plane's normal direction.
    normal = np.array([-0.1, 0.0, 1.0]) / math.sqrt(1.01)
    offsets = (n1.astype(np.float64) - plane.astype(np.float64)) @ normal
    check(abs(np.std(offsets) / (0.5 * s1) - 1.0) <= 0.02,
          "noise sigma along the normal %.4g, 0.5 x spacing %.4g" % (np.std(offsets), 0.5 * s1))
    # 5. PCD I/O: round trip, and other data kinds rejected.
    check(np.array_equal(parse_pcd(pcd_bytes(g1), "round trip"), g1), "binary PCD round trip")
    ascii_pcd = pcd_bytes(g1[:3]).replace(b"DATA binary", b"DATA ascii")
    for what, data in (("ascii", ascii_pcd),
                       ("binary_compressed", pcd_bytes(g1[:3]).replace(b"DATA binary", b"DATA binary_compressed")),
                       ("x y z rgb", pcd_bytes(g1[:3]).replace(b"FIELDS x y z", b"FIELDS x y rgb"))):
        try:
            parse_pcd(data, what)
            check(False, "%s PCD rejected" % what)
        except PcdError as e:
            check(True, "%s PCD rejected (%s)" % (what, e))
    print("self-test %s" % ("passed" if not failures else "FAILED: %d check(s)" % len(failures)))
    return 0 if not failures else 1


# ------------------------------------------------------------------------------------------ main
def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", default=DEFAULT_DATA, help="directory of NAME.pcd and NAME.ply (default: the repo's data/)")
    parser.add_argument("--out", default=DEFAULT_OUT, help="output directory (default: the repo's out/uneven)")
    parser.add_argument("--models", default="bunny,horse", help="comma-separated model names (default: bunny,horse)")
    parser.add_argument("--seed", type=int, default=1, help="random seed; model i uses seed + i (default: 1)")
    parser.add_argument("--ratio", type=float, default=10.0,
                        help="density ratio from one end of the gradient to the other, >= 1 (default: 10)")
    parser.add_argument("--noise", type=float, default=0.5,
                        help="noise sigma in units of the mean point spacing, >= 0 (default: 0.5)")
    parser.add_argument("--self-test", action="store_true", help="check the script on a synthetic plane and exit")
    args = parser.parse_args()
    if not (math.isfinite(args.ratio) and args.ratio >= 1.0):
        parser.error("--ratio must be a finite number >= 1")
    if not (math.isfinite(args.noise) and args.noise >= 0.0):
        parser.error("--noise must be a finite number >= 0")
    if args.seed < 0:
        parser.error("--seed must be >= 0")
    if args.self_test:
        return self_test(args.ratio, args.seed)
    models = [m for m in args.models.split(",") if m]
    if not models:
        parser.error("--models is empty")

    try:
        clouds = [(name, read_pcd(os.path.join(args.data, name + ".pcd"))) for name in models]
    except PcdError as e:
        log("make_uneven_clouds: %s" % e)
        return 2
    os.makedirs(args.out, exist_ok=True)
    for i, (name, points) in enumerate(clouds):
        gradient, noisy_points, spacing = make_model(points, args.ratio, args.noise, np.random.default_rng(args.seed + i))
        for suffix, cloud in (("gradient", gradient), ("noisy", noisy_points)):
            path = os.path.join(args.out, "%s_%s.pcd" % (name, suffix))
            write_pcd(path, cloud)
            print("file=%s points=%d source_points=%d spacing=%.6g ratio=%g seed=%d"
                  % (shown_path(path), len(cloud), len(points), spacing, args.ratio, args.seed + i), flush=True)
        mesh = os.path.join(args.data, name + ".ply")
        log("mesh=%s (ground truth of %s_gradient.pcd and %s_noisy.pcd%s)"
            % (shown_path(mesh), name, name, "" if os.path.isfile(mesh) else "; missing"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
