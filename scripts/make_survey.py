#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""A seeded synthetic survey: terrain, buildings, trees and fences, sampled from triangle meshes.

    /usr/bin/python3 scripts/make_survey.py OUT.pcd [--points N] [--extent E] [--seed S]
        [--mesh OUT.ply]
    /usr/bin/python3 scripts/make_survey.py --self-test      # exit 0 (pass) or 1

The scene covers [0, E] x [0, E] metres (E = 1000 by default):

- terrain: a height-field mesh on a 2 m grid, six seeded Gaussian hills on a gentle slope;
- buildings (about 1 per 5,000 m^2): rotated boxes with flat or pitched roofs, set 1 m into the
  terrain, no floor; every fifth flat roof has a rectangular opening with no walls below it, a
  mesh with a hole (a boundary loop);
- trees (about 1 per 2,000 m^2): a trunk of radius 0.15-0.3 m (a thin structure: about one point
  spacing at the default density) under an ellipsoidal crown;
- fences (about 1 per 40,000 m^2): two sheets 0.2 m apart, 2 m high, 20-60 m long (thinner than
  the fits' support).

The terrain's cells under a building are dropped. N points (20,000,000 by default) are drawn
area-uniformly from all triangles, in chunks of 2^21, so memory stays near one chunk whatever N is.
Everything comes from np.random.default_rng(seed): the same arguments write the same bytes.

OUT is a binary PCD (FIELDS x y z, float32). --mesh also writes the scene's mesh as a binary PLY
(the ground truth). stdout gets one line: file=OUT points=N extent=E seed=S triangles=T
buildings=B trees=K fences=F area=A.

The module's functions (survey_mesh, sample_mesh) are also used by bench/survey_seams.py.
"""

import argparse
import math
import sys

import numpy as np

CHUNK = 1 << 21


def terrain_height(x, y, hills):
    """The terrain's height at (x, y): a slope plus Gaussian hills (cx, cy, amplitude, width)."""
    z = 0.01 * x + 0.005 * y
    for cx, cy, amplitude, width in hills:
        z = z + amplitude * np.exp(-((x - cx) ** 2 + (y - cy) ** 2) / (2.0 * width * width))
    return z


def grid_mesh(extent, step, hills, keep_cell):
    """The terrain mesh: two triangles per kept grid cell; returns (vertices, triangles)."""
    n = int(round(extent / step))
    g = np.linspace(0.0, extent, n + 1)
    gx, gy = np.meshgrid(g, g, indexing="ij")
    vertices = np.stack([gx.ravel(), gy.ravel(), terrain_height(gx, gy, hills).ravel()], axis=1)
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    keep = keep_cell((i + 0.5) * step, (j + 0.5) * step)
    i, j = i[keep], j[keep]
    a = i * (n + 1) + j
    b, c, d = a + (n + 1), a + 1, a + (n + 1) + 1
    triangles = np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)])
    return vertices, triangles


class MeshBuilder:
    """Triangles gathered as (vertices, triangles) pieces, then joined."""

    def __init__(self):
        self.pieces = []
        self.count = 0

    def add(self, vertices, triangles):
        vertices = np.asarray(vertices, dtype=np.float64)
        self.pieces.append((vertices, np.asarray(triangles, dtype=np.int64) + self.count))
        self.count += len(vertices)

    def quad(self, a, b, c, d):
        self.add([a, b, c, d], [[0, 1, 2], [0, 2, 3]])

    def join(self):
        return (np.concatenate([p[0] for p in self.pieces]), np.concatenate([p[1] for p in self.pieces]))


def rectangle(cx, cy, half_w, half_d, angle):
    """The corners (4 x 2) of a rotated rectangle, counter-clockwise."""
    c, s = math.cos(angle), math.sin(angle)
    local = np.array([[-half_w, -half_d], [half_w, -half_d], [half_w, half_d], [-half_w, half_d]])
    return np.stack([cx + c * local[:, 0] - s * local[:, 1], cy + s * local[:, 0] + c * local[:, 1]], 1)


def add_walls(mesh, corners, z0, z1):
    """Vertical quads along a closed polygon, from z0 to z1."""
    for k in range(len(corners)):
        p, q = corners[k], corners[(k + 1) % len(corners)]
        mesh.quad([p[0], p[1], z0], [q[0], q[1], z0], [q[0], q[1], z1], [p[0], p[1], z1])


def add_building(mesh, rng, cx, cy, ground, kind):
    """A box building: flat roof, pitched roof, or flat roof with an opening (kind 0, 1, 2)."""
    half_w, half_d = rng.uniform(5.0, 15.0), rng.uniform(5.0, 15.0)
    angle, height = rng.uniform(0.0, math.pi), rng.uniform(6.0, 25.0)
    corners = rectangle(cx, cy, half_w, half_d, angle)
    z0, z1 = ground - 1.0, ground + height
    add_walls(mesh, corners, z0, z1)
    top = [np.array([c[0], c[1], z1]) for c in corners]
    if kind == 1:  # two roof slopes over the long axis, gables at the ends
        ridge = [(top[0] + top[3]) / 2 + [0, 0, 3.0], (top[1] + top[2]) / 2 + [0, 0, 3.0]]
        mesh.quad(top[0], top[1], ridge[1], ridge[0])
        mesh.quad(top[2], top[3], ridge[0], ridge[1])
        mesh.add([top[1], top[2], ridge[1]], [[0, 1, 2]])
        mesh.add([top[3], top[0], ridge[0]], [[0, 1, 2]])
    elif kind == 2:  # a roof ring around an opening: the mesh has a hole
        inner = rectangle(cx, cy, 0.4 * half_w, 0.4 * half_d, angle)
        for k in range(4):
            a, b = corners[k], corners[(k + 1) % 4]
            c, d = inner[(k + 1) % 4], inner[k]
            mesh.quad([a[0], a[1], z1], [b[0], b[1], z1], [c[0], c[1], z1], [d[0], d[1], z1])
    else:
        mesh.quad(*top)
    return corners


def add_ellipsoid(mesh, centre, radii, rings=8, segments=12):
    """A UV ellipsoid."""
    theta = np.linspace(0.0, math.pi, rings + 1)
    phi = np.linspace(0.0, 2.0 * math.pi, segments + 1)[:-1]
    t, p = np.meshgrid(theta, phi, indexing="ij")
    unit = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], -1).reshape(-1, 3)
    triangles = []
    for r in range(rings):
        for s in range(segments):
            a, b = r * segments + s, r * segments + (s + 1) % segments
            c, d = a + segments, b + segments
            triangles += [[a, c, d], [a, d, b]]
    mesh.add(centre + unit * radii, triangles)


def add_tree(mesh, rng, x, y, ground):
    """A thin trunk (a 10-sided open cylinder) under an ellipsoidal crown."""
    radius, trunk = rng.uniform(0.15, 0.3), rng.uniform(3.0, 6.0)
    angles = np.linspace(0.0, 2.0 * math.pi, 11)[:-1]
    ring = np.stack([x + radius * np.cos(angles), y + radius * np.sin(angles)], 1)
    add_walls(mesh, ring, ground - 0.5, ground + trunk + 1.0)
    crown = rng.uniform(2.0, 5.0)
    add_ellipsoid(mesh, np.array([x, y, ground + trunk + 0.8 * crown]), np.array([crown, crown, 1.2 * crown]))


def add_fence(mesh, rng, x, y, hills):
    """Two vertical sheets 0.2 m apart, 2 m above the terrain, along a random direction."""
    length, angle = rng.uniform(20.0, 60.0), rng.uniform(0.0, math.pi)
    d = np.array([math.cos(angle), math.sin(angle)])
    n = np.array([-d[1], d[0]]) * 0.1
    steps = max(2, int(length / 2.0))
    for side in (-1.0, 1.0):
        for k in range(steps):
            p = np.array([x, y]) + d * (length * k / steps) + side * n
            q = np.array([x, y]) + d * (length * (k + 1) / steps) + side * n
            zp, zq = (float(terrain_height(v[0], v[1], hills)) for v in (p, q))
            mesh.quad([p[0], p[1], zp - 0.5], [q[0], q[1], zq - 0.5], [q[0], q[1], zq + 2.0], [p[0], p[1], zp + 2.0])


def inside_any(x, y, footprints):
    """Whether each (x, y) lies inside one of the convex footprints (counter-clockwise corners)."""
    inside = np.zeros(x.shape, dtype=bool)
    for corners in footprints:
        lo, hi = corners.min(0), corners.max(0)
        box = (x >= lo[0]) & (x <= hi[0]) & (y >= lo[1]) & (y <= hi[1])
        if not box.any():
            continue
        within = box.copy()
        for k in range(4):
            p, q = corners[k], corners[(k + 1) % 4]
            within &= (q[0] - p[0]) * (y - p[1]) - (q[1] - p[1]) * (x - p[0]) >= 0.0
        inside |= within
    return inside


def survey_mesh(extent, seed):
    """The scene's mesh (vertices, triangles) and its object counts."""
    rng = np.random.default_rng(seed)
    area = extent * extent
    hills = [(rng.uniform(0, extent), rng.uniform(0, extent), rng.uniform(5, 20), rng.uniform(0.1, 0.3) * extent)
             for _ in range(6)]
    objects = MeshBuilder()
    footprints = []
    for b in range(int(area / 5000.0)):
        cx, cy = rng.uniform(20.0, extent - 20.0, 2)
        ground = float(terrain_height(cx, cy, hills))
        footprints.append(add_building(objects, rng, cx, cy, ground, [0, 1, 0, 1, 2][b % 5]))
    trees = 0
    for _ in range(int(area / 2000.0)):
        x, y = rng.uniform(5.0, extent - 5.0, 2)
        if not inside_any(np.array([x]), np.array([y]), footprints)[0]:
            add_tree(objects, rng, x, y, float(terrain_height(x, y, hills)))
            trees += 1
    fences = int(area / 40000.0)
    for _ in range(fences):
        add_fence(objects, rng, *rng.uniform(60.0, extent - 60.0, 2), hills)
    terrain = grid_mesh(extent, 2.0, hills, lambda x, y: ~inside_any(x, y, footprints))
    mesh = MeshBuilder()
    mesh.add(*terrain)
    mesh.add(*objects.join())
    counts = {"buildings": len(footprints), "trees": trees, "fences": fences}
    return mesh.join(), counts


def triangle_areas(vertices, triangles):
    a, b, c = (vertices[triangles[:, k]] for k in range(3))
    return 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)


def sample_mesh(vertices, triangles, count, rng, areas=None):
    """count area-uniform samples of the mesh: (points, unit normals)."""
    areas = triangle_areas(vertices, triangles) if areas is None else areas
    cumulative = np.cumsum(areas)
    chosen = np.searchsorted(cumulative, rng.uniform(0.0, cumulative[-1], count), side="right")
    chosen = np.minimum(chosen, len(triangles) - 1)
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1.0
    u[flip], v[flip] = 1.0 - u[flip], 1.0 - v[flip]
    a, b, c = (vertices[triangles[chosen, k]] for k in range(3))
    normals = np.cross(b - a, c - a)
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
    return a + u[:, None] * (b - a) + v[:, None] * (c - a), normals


def write_pcd(path, count, chunks):
    """A binary x y z float32 PCD of count points, from an iterator of (k, 3) chunks."""
    header = ("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
              "TYPE F F F\nCOUNT 1 1 1\nWIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA binary\n"
              % (count, count))
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        for chunk in chunks:
            f.write(np.ascontiguousarray(chunk, dtype="<f4").tobytes())


def write_ply(path, vertices, triangles):
    """The mesh as a binary little-endian PLY (float vertices, int triangles)."""
    header = ("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
              "property float z\nelement face %d\nproperty list uchar int vertex_indices\nend_header\n"
              % (len(vertices), len(triangles)))
    faces = np.zeros(len(triangles), dtype=[("n", "u1"), ("v", "<i4", (3,))])
    faces["n"], faces["v"] = 3, triangles
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        f.write(np.ascontiguousarray(vertices, dtype="<f4").tobytes())
        f.write(faces.tobytes())


def self_test():
    """Seeded (the same bytes twice, others for another seed), area-uniform, and a hole in the roofs
    of kind 2 (no sample inside the opening at roof height)."""
    failures = []
    (vertices, triangles), counts = survey_mesh(200.0, 3)
    a = sample_mesh(vertices, triangles, 50000, np.random.default_rng(4))[0]
    b = sample_mesh(vertices, triangles, 50000, np.random.default_rng(4))[0]
    c = sample_mesh(*survey_mesh(200.0, 5)[0], 50000, np.random.default_rng(4))[0]
    if not np.array_equal(a, b) or np.array_equal(a, c):
        failures.append("the samples do not follow the seed")
    if counts["buildings"] != 8 or counts["trees"] == 0:
        failures.append("unexpected object counts %s" % counts)
    # Area-uniform: the share of the samples left of x = 100 is the share of the area there.
    big = sample_mesh(vertices, triangles, 400000, np.random.default_rng(6))[0]
    area = triangle_areas(vertices, triangles)
    share = area[vertices[triangles].mean(1)[:, 0] < 100.0].sum() / area.sum()
    left = np.count_nonzero(big[:, 0] < 100.0) / len(big)
    if abs(left - share) > 0.01:
        failures.append("the samples are not area-uniform: %.4f of them left, %.4f of the area" % (left, share))
    # A kind-2 building: roof samples (at the roof's height) in the footprint, none in the opening.
    mesh = MeshBuilder()
    corners = add_building(mesh, np.random.default_rng(9), 50.0, 50.0, 0.0, 2)
    samples = sample_mesh(*mesh.join(), 200000, np.random.default_rng(8))[0]
    at_roof = samples[np.abs(samples[:, 2] - samples[:, 2].max()) < 1e-9]
    centre = corners.mean(0)
    opening = (corners - centre) * 0.399 + centre
    if len(at_roof) < 1000 or inside_any(at_roof[:, 0], at_roof[:, 1], [opening]).any():
        failures.append("the kind-2 roof has no opening")
    if not inside_any(at_roof[:, 0], at_roof[:, 1], [(corners - centre) * 1.001 + centre]).all():
        failures.append("roof samples outside the footprint")
    for f in failures:
        print("make_survey self-test: " + f, file=sys.stderr)
    print("make_survey self-test: %s" % ("FAIL" if failures else "pass"))
    return 1 if failures else 0


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out")
    parser.add_argument("--points", type=int, default=20000000)
    parser.add_argument("--extent", type=float, default=1000.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--mesh", default=None)
    args = parser.parse_args()
    if args.points < 1 or not args.extent > 50.0:
        print("make_survey: needs --points >= 1 and --extent > 50", file=sys.stderr)
        return 2
    (vertices, triangles), counts = survey_mesh(args.extent, args.seed)
    areas = triangle_areas(vertices, triangles)
    rng = np.random.default_rng(args.seed + 1)
    sizes = [CHUNK] * (args.points // CHUNK) + ([args.points % CHUNK] if args.points % CHUNK else [])
    write_pcd(args.out, args.points, (sample_mesh(vertices, triangles, k, rng, areas)[0] for k in sizes))
    if args.mesh:
        write_ply(args.mesh, vertices, triangles)
    print("file=%s points=%d extent=%g seed=%d triangles=%d buildings=%d trees=%d fences=%d area=%.0f" % (
        args.out, args.points, args.extent, args.seed, len(triangles), counts["buildings"], counts["trees"],
        counts["fences"], areas.sum()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
