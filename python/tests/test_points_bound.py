# SPDX-License-Identifier: BSD-3-Clause
"""A bound on the input points (encode(bound="points"), format 7): every input point within e D of a
decoded point in max norm, the tool's bytes, the surface on request, and bad arguments."""
import os
import subprocess
import tempfile

import numpy as np
import pytest
from scipy.spatial import cKDTree

import pcl_ppss
from conftest import read_pcd_xyz, sphere, write_pcd_xyz

ERROR = 1e-3


@pytest.fixture(scope="module")
def noisy_sphere():
    return sphere(4000, seed=11, noise=0.01)


@pytest.fixture(scope="module")
def points_stream(noisy_sphere):
    return pcl_ppss.encode(noisy_sphere, error=ERROR, bound="points")


def diagonal(points):
    p = points.astype(np.float64)
    return float(np.linalg.norm(p.max(axis=0) - p.min(axis=0)))


def tool_stream_of(points, *flags):
    """The bytes ppss_encode (PCL_PPSS_ENCODE) writes for `points` saved as a PCD, with `flags`; skips without it."""
    tool = os.environ.get("PCL_PPSS_ENCODE")
    if not tool:
        pytest.skip("PCL_PPSS_ENCODE (the ppss_encode tool) not given")
    with tempfile.TemporaryDirectory() as tmp:
        cloud, out = os.path.join(tmp, "c.pcd"), os.path.join(tmp, "c.ppss")
        write_pcd_xyz(cloud, points)
        assert np.array_equal(read_pcd_xyz(cloud), points)
        subprocess.run([tool, cloud, out] + list(flags), check=True, capture_output=True)
        return open(out, "rb").read()


def test_every_input_point_is_within_the_bound_of_a_decoded_point(noisy_sphere, points_stream):
    decoded = pcl_ppss.decode(points_stream)
    assert decoded["points_layer"] and not decoded["truncated"]
    points = decoded["points"]
    assert points.dtype == np.float32 and points.shape[1] == 3
    # Duplicates merged: one point per occupied cell, at most one per input point.
    assert 0 < len(points) <= len(noisy_sphere) and decoded["points_count"] == len(points)
    assert decoded["points_bytes"] > 0 and decoded["point_step"] == pytest.approx(2 * ERROR * diagonal(noisy_sphere), rel=1e-5)
    distance, _ = cKDTree(points.astype(np.float64)).query(noisy_sphere.astype(np.float64), p=np.inf)
    bound = ERROR * diagonal(noisy_sphere)
    assert distance.max() <= bound * (1 + 1e-6)
    # The points are the last level: one past the surface's, undisplaced, with the surface's unit normals.
    assert np.all(decoded["levels"] == decoded["levels_in_stream"] + 1)
    assert np.all(decoded["displacements"] == 0) and np.all(decoded["curvature"] == 0)
    assert decoded["normals"].shape == points.shape
    assert np.allclose(np.linalg.norm(decoded["normals"], axis=1), 1.0, atol=1e-4)
    info = pcl_ppss.stream_info(points_stream)
    assert info["bound"] == "points" and info["points_bytes"] == decoded["points_bytes"]
    assert info["points_count"] == decoded["points_count"] and info["off_surface_points"] >= 0
    assert info["off_surface_points"] == decoded["off_surface_points"]


def test_keep_duplicates_gives_one_point_per_input_point(noisy_sphere):
    doubled = np.concatenate([noisy_sphere, noisy_sphere[:500]])
    decoded = pcl_ppss.decode(pcl_ppss.encode(doubled, error=ERROR, bound="points", keep_duplicates=True))
    assert len(decoded["points"]) == len(doubled) == decoded["points_count"]
    merged = pcl_ppss.decode(pcl_ppss.encode(doubled, error=ERROR, bound="points"))
    assert len(merged["points"]) <= len(noisy_sphere)


def test_a_grid_cloud_at_its_point_step_decodes_to_its_own_points():
    step = 0.01
    g = np.arange(40) * step
    x, y = np.meshgrid(g, g)
    grid = np.stack([x.ravel(), y.ravel(), np.round(0.05 * np.sin(6 * x.ravel()) / step) * step], axis=1)
    grid = grid.astype(np.float32)
    decoded = pcl_ppss.decode(pcl_ppss.encode(grid, error=ERROR, bound="points", point_step=step))
    distance, _ = cKDTree(decoded["points"].astype(np.float64)).query(grid.astype(np.float64), p=np.inf)
    assert len(decoded["points"]) == len(grid) and distance.max() <= 1e-6


def test_points_bound_writes_the_tools_bytes(noisy_sphere, points_stream):
    assert points_stream == tool_stream_of(noisy_sphere, "-bound", "points", "-error", "1e-3")
    options = dict(point_step=0.004, surface_error=2e-3, keep_duplicates=True)
    flags = ["-point_step", "0.004", "-surface_error", "2e-3", "-keep_duplicates"]
    assert (pcl_ppss.encode(noisy_sphere, error=ERROR, bound="points", **options) ==
            tool_stream_of(noisy_sphere, "-bound", "points", "-error", "1e-3", *flags))


def tool_decoded(stream, *flags):
    """The fields of the PCD ppss_decode (PCL_PPSS_DECODE) writes for `stream`, by name; skips without it."""
    tool = os.environ.get("PCL_PPSS_DECODE")
    if not tool:
        pytest.skip("PCL_PPSS_DECODE (the ppss_decode tool) not given")
    with tempfile.TemporaryDirectory() as tmp:
        path, out = os.path.join(tmp, "s.ppss"), os.path.join(tmp, "s.pcd")
        open(path, "wb").write(stream)
        subprocess.run([tool, path, out] + list(flags), check=True, capture_output=True)
        with open(out, "rb") as f:
            header = {}
            while "DATA" not in header:
                words = f.readline().decode("ascii").split()
                if words and not words[0].startswith("#"):
                    header[words[0]] = words[1:]
            assert header["DATA"] == ["binary"] and set(header["TYPE"]) == {"F"} and set(header["SIZE"]) == {"4"}
            n, fields = int(header["POINTS"][0]), header["FIELDS"]
            table = np.frombuffer(f.read(4 * n * len(fields)), dtype=np.float32).reshape(n, len(fields))
        return {name: table[:, k] for k, name in enumerate(fields)}


@pytest.mark.parametrize("surface", [False, True])
def test_decode_gives_what_ppss_decode_writes(points_stream, surface):
    ours = pcl_ppss.decode(points_stream, surface=surface)
    theirs = tool_decoded(points_stream, *(["-surface"] if surface else []))
    assert np.array_equal(ours["points"], np.stack([theirs["x"], theirs["y"], theirs["z"]], axis=1))
    assert np.array_equal(ours["normals"], np.stack([theirs[f"normal_{a}"] for a in "xyz"], axis=1))
    assert np.array_equal(ours["levels"], theirs["level"]) and np.array_equal(ours["displacements"],
                                                                              theirs["displacement"])


def test_surface_true_gives_the_surface_levels(noisy_sphere, points_stream):
    surface = pcl_ppss.decode(points_stream, surface=True)
    info = pcl_ppss.stream_info(points_stream)
    assert not surface["points_layer"] and surface["points_bytes"] == 0
    counts = [info["base_points"]] + [level["points"] for level in info["levels"]]
    assert np.array_equal(np.bincount(surface["levels"], minlength=len(counts)), counts)
    assert surface["levels"].max() <= surface["levels_in_stream"]
    # The surface of a noisy sphere lies near the unit sphere; the points keep the noise.
    assert np.abs(np.linalg.norm(surface["points"], axis=1) - 1).mean() < 0.02
    # A prefix of the levels is a surface too, as is a stream cut inside its points chunk.
    assert not pcl_ppss.decode(points_stream, max_level=0)["points_layer"]
    cut = pcl_ppss.decode(points_stream[:-10])
    assert cut["truncated"] and not cut["points_layer"] and cut["levels_decoded"] == cut["levels_in_stream"]
    assert np.array_equal(cut["points"], surface["points"])
    # The band filter needs the surface.
    with pytest.raises(RuntimeError, match="surface"):
        pcl_ppss.decode(points_stream, gains=[0.0])
    assert pcl_ppss.decode(points_stream, gains=[0.0], surface=True)["points"].shape[1] == 3


def test_a_surface_stream_decodes_as_before(noisy_sphere):
    stream = pcl_ppss.encode(noisy_sphere, error=ERROR)
    assert stream == pcl_ppss.encode(noisy_sphere, error=ERROR, bound="surface", point_step=0.5)
    decoded = pcl_ppss.decode(stream)
    assert not decoded["points_layer"] and decoded["points_bytes"] == decoded["points_count"] == 0
    assert pcl_ppss.stream_info(stream)["bound"] == "surface"
    assert np.array_equal(decoded["points"], pcl_ppss.decode(stream, surface=True)["points"])


def test_colors_of_the_points_are_their_surface_points(noisy_sphere):
    colors = np.stack([127.5 * (1 + noisy_sphere[:, 2]), np.full(len(noisy_sphere), 40.0),
                       127.5 * (1 - noisy_sphere[:, 2])], axis=1).round().astype(np.uint8)
    stream = pcl_ppss.encode(noisy_sphere, colors=colors, error=ERROR, bound="points", color_error=(0, 0))
    decoded = pcl_ppss.decode(stream)
    assert decoded["points_layer"] and decoded["colors"].shape == (len(decoded["points"]), 3)
    assert decoded["colors"].dtype == np.uint8
    # Each point's colour is its nearest surface point's (the surface of a lossless colour stream has
    # its input points' colours); its normal is its own neighbours' plane's, oriented like that point's.
    surface = pcl_ppss.decode(stream, surface=True)
    _, source = cKDTree(noisy_sphere.astype(np.float64)).query(surface["points"].astype(np.float64))
    assert np.array_equal(surface["colors"], colors[source])
    _, index = cKDTree(surface["points"].astype(np.float64)).query(decoded["points"].astype(np.float64))
    assert np.array_equal(decoded["colors"], surface["colors"][index])
    assert np.allclose(np.linalg.norm(decoded["normals"], axis=1), 1.0, atol=1e-4)
    assert np.all(np.einsum("ij,ij->i", decoded["normals"], surface["normals"][index]) > 0)
    assert "colors" not in pcl_ppss.decode(stream, geometry_only=True)


def test_intensity_of_the_points_is_their_surface_points(noisy_sphere):
    intensity = (500 + 100 * noisy_sphere[:, 0]).astype(np.float32)
    stream = pcl_ppss.encode(noisy_sphere, intensity=intensity, error=ERROR, bound="points", intensity_error=0.5)
    decoded, surface = pcl_ppss.decode(stream), pcl_ppss.decode(stream, surface=True)
    assert decoded["points_layer"] and decoded["intensity"].shape == (len(decoded["points"]),)
    _, index = cKDTree(surface["points"].astype(np.float64)).query(decoded["points"].astype(np.float64))
    assert np.array_equal(decoded["intensity"], surface["intensity"][index])


@pytest.mark.parametrize("options, message", [
    (dict(bound="input"), "bound"),
    (dict(bound="points", point_step=-1.0), "point_step"),
    (dict(bound="points", point_step=float("inf")), "point_step"),
    (dict(bound="points", point_step=float("nan")), "point_step"),
    (dict(bound="points", surface_error=0.6), "surface_error"),
    (dict(bound="points", surface_error=-1e-3), "surface_error"),
    (dict(bound="points", surface_error=float("nan")), "surface_error"),
])
def test_bad_arguments_raise_value_error(noisy_sphere, options, message):
    with pytest.raises(ValueError, match=message):
        pcl_ppss.encode(noisy_sphere, error=ERROR, **options)


def pinhole_frame():
    """A 120 x 160 frame of a pinhole camera (fx = fy = 131.25) looking at the plane z = 1 + 0.3 x, its
    depths on 1 mm steps as a sensor's, NaN in a corner where there is no depth."""
    v, u = np.mgrid[0:120, 0:160].astype(np.float64)
    rx, ry = (u - 79.5) / 131.25, (v - 59.5) / 131.25
    z = np.round(1.0 / (1.0 - 0.3 * rx) / 1e-3) * 1e-3
    frame = np.stack([rx * z, ry * z, z], axis=2).astype(np.float32)
    frame[:20, :30] = np.nan
    return frame


def test_an_organized_frame_is_coded_as_its_depth_image_within_the_bound():
    frame = pinhole_frame()
    finite = frame.reshape(-1, 3)[np.isfinite(frame.reshape(-1, 3)).all(axis=1)]
    stream = pcl_ppss.encode(frame, error=ERROR, bound="points")
    info = pcl_ppss.stream_info(stream)
    assert info["points_coding"] == "image"
    unorganized = pcl_ppss.stream_info(pcl_ppss.encode(finite, error=ERROR, bound="points"))
    assert unorganized["points_coding"] == "octree"
    assert info["points_bytes"] < unorganized["points_bytes"]
    decoded = pcl_ppss.decode(stream)["points"]
    distance, _ = cKDTree(decoded).query(finite, p=np.inf)
    assert distance.max() <= ERROR * diagonal(finite) * (1 + 1e-6)
