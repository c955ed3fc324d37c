# SPDX-License-Identifier: BSD-3-Clause
"""The pcl_ppss Python package: the same streams as the C++ tools, round trips, attributes, the
stages' geometry, errors as exceptions, progress and cancelling, and work without the GIL."""
import os
import subprocess
import tempfile
import threading
import time

import numpy as np
import pytest

import pcl_ppss
from conftest import sphere


def nearest(src, dst):
    """For each row of dst, the index of the nearest row of src (brute force, float64)."""
    d = ((dst[:, None, :].astype(np.float64) - src[None, :, :]) ** 2).sum(axis=2)
    return d.argmin(axis=1)


def tool_stream(data_dir, *flags):
    """The bytes ppss_encode (PCL_PPSS_ENCODE) writes for data/bunny.pcd with `flags`; skips without it."""
    tool = os.environ.get("PCL_PPSS_ENCODE")
    if not tool:
        pytest.skip("PCL_PPSS_ENCODE (the ppss_encode tool) not given")
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "b.ppss")
        subprocess.run([tool, os.path.join(data_dir, "bunny.pcd"), out] + list(flags), check=True,
                       capture_output=True)
        return open(out, "rb").read()


def test_encode_writes_the_tools_bytes(bunny, data_dir):
    expected = tool_stream(data_dir, "-error", "1e-4")
    assert pcl_ppss.encode(bunny, error=1e-4) == expected


def test_reference_surface_points_writes_the_tools_bytes(bunny, data_dir):
    expected = tool_stream(data_dir, "-error", "1e-5", "-reference_surface", "points")
    stream = pcl_ppss.encode(bunny, error=1e-5, reference_surface="points")
    assert stream == expected
    assert stream != pcl_ppss.encode(bunny, error=1e-5)
    with pytest.raises(ValueError, match="reference_surface"):
        pcl_ppss.encode(bunny, reference_surface="mesh")


def test_streams_do_not_depend_on_the_thread_count(unit_sphere):
    assert pcl_ppss.encode(unit_sphere, threads=1) == pcl_ppss.encode(unit_sphere, threads=2)


def test_decode_levels_are_prefixes_and_match_stream_info(bunny):
    stream = pcl_ppss.encode(bunny, error=1e-4)
    info = pcl_ppss.stream_info(stream)
    whole = pcl_ppss.decode(stream)
    counts = [info["base_points"]] + [level["points"] for level in info["levels"]]
    assert np.array_equal(np.bincount(whole["levels"]), counts)
    assert np.all(np.diff(whole["levels"]) >= 0)
    assert whole["points"].shape == (sum(counts), 3) and whole["points"].dtype == np.float32
    assert np.allclose(np.linalg.norm(whole["normals"], axis=1), 1.0, atol=1e-4)
    part = pcl_ppss.decode(stream, max_level=1)
    n = counts[0] + counts[1]
    assert part["levels_decoded"] == 1 and part["points"].shape == (n, 3)
    assert np.array_equal(part["points"], whole["points"][:n])
    assert np.all(whole["displacements"][: counts[0]] == 0)


def test_a_cut_stream_decodes_its_complete_levels(bunny):
    stream = pcl_ppss.encode(bunny, error=1e-4)
    cut = stream[: len(stream) - 100]
    info = pcl_ppss.stream_info(cut)
    assert info["truncated"] and len(info["levels"]) == info["levels_in_stream"] - 1
    decoded = pcl_ppss.decode(cut)
    assert decoded["truncated"] and decoded["levels_decoded"] == len(info["levels"])


def test_colors_round_trip_within_their_bounds(unit_sphere):
    colors = np.stack([127.5 * (1 + unit_sphere[:, 2]), np.full(len(unit_sphere), 40.0),
                       127.5 * (1 - unit_sphere[:, 2])], axis=1).round().astype(np.uint8)
    stream = pcl_ppss.encode(unit_sphere, colors=colors, error=1e-3, color_error=(2, 4))
    assert pcl_ppss.stream_info(stream)["attribute"] == "color"
    decoded = pcl_ppss.decode(stream)
    assert decoded["colors"].shape == (len(decoded["points"]), 3) and decoded["colors"].dtype == np.uint8
    target = colors[nearest(unit_sphere, decoded["points"])].astype(int)
    # YCoCg-R with |dY| <= 2 and |dCo|, |dCg| <= 4: each channel within 2 + 2 x 4 + 1 of the target.
    assert np.abs(decoded["colors"].astype(int) - target).max() <= 11
    lossless = pcl_ppss.decode(pcl_ppss.encode(unit_sphere, colors=colors, error=1e-3, color_error=(0, 0)))
    same = (lossless["colors"].astype(int) == colors[nearest(unit_sphere, lossless["points"])]).all(axis=1)
    assert same.mean() > 0.99
    assert "colors" not in pcl_ppss.decode(stream, geometry_only=True)


def test_colour_bounds_are_chosen_per_cloud_unless_given(unit_sphere):
    smooth = np.stack([127.5 * (1 + unit_sphere[:, 2]), np.full(len(unit_sphere), 40.0),
                       127.5 * (1 - unit_sphere[:, 2])], axis=1).round().astype(np.uint8)
    noise = np.random.default_rng(5).integers(0, 256, (len(unit_sphere), 3)).astype(np.uint8)
    by_default = pcl_ppss.encode(unit_sphere, colors=noise, error=1e-3)
    # A noise texture loses nothing to coarse bounds: the default takes fewer bytes than (3, 8), and a
    # tighter loss never fewer than a looser one.
    given = pcl_ppss.encode(unit_sphere, colors=noise, error=1e-3, color_error=(3, 8))
    assert len(by_default) < len(given)
    tight = pcl_ppss.encode(unit_sphere, colors=smooth, error=1e-3, color_loss=0.1)
    loose = pcl_ppss.encode(unit_sphere, colors=smooth, error=1e-3, color_loss=3.0)
    assert len(tight) >= len(loose)
    with pytest.raises(ValueError, match="give one of the two"):
        pcl_ppss.encode(unit_sphere, colors=smooth, color_error=(2, 4), color_loss=1.0)
    for bad in (-1.0, 25.0, float("nan")):
        with pytest.raises(ValueError, match="^color_loss: "):
            pcl_ppss.encode(unit_sphere, colors=smooth, color_loss=bad)


def test_intensity_round_trips_within_its_bound(unit_sphere):
    intensity = (500 + 100 * unit_sphere[:, 0]).astype(np.float32)
    decoded = pcl_ppss.decode(pcl_ppss.encode(unit_sphere, intensity=intensity, error=1e-3, intensity_error=0.5))
    target = intensity[nearest(unit_sphere, decoded["points"])]
    assert np.abs(decoded["intensity"] - target).max() <= 0.5 + 1e-4


def test_smoothing_moves_noisy_points_onto_the_sphere():
    noisy = sphere(4000, seed=9, noise=0.01)
    result = pcl_ppss.smooth(noisy)
    radius = np.linalg.norm(result["points"], axis=1)
    assert np.abs(radius - 1).mean() < 0.5 * np.abs(np.linalg.norm(noisy, axis=1) - 1).mean()
    radial = np.abs((result["normals"] * result["points"]).sum(axis=1)) / radius
    assert radial.min() > 0.99
    assert np.array_equal(np.sort(result["indices"]), result["indices"])


def test_base_set_and_refinement(unit_sphere):
    base = pcl_ppss.sample_base(unit_sphere)
    assert len(np.unique(base)) == len(base) and 0 < len(base) < len(unit_sphere)
    assert base.min() >= 0 and base.max() < len(unit_sphere)
    levels = pcl_ppss.refine(unit_sphere[base], unit_sphere, levels=2)
    assert np.array_equal(levels["points"][: len(base)], unit_sphere[base])
    assert np.bincount(levels["levels"])[0] == len(base) and levels["levels"].max() == 2
    # Inserted points lie on the unit sphere (they are displaced onto the reference's surface).
    inserted = levels["points"][levels["levels"] > 0]
    assert np.abs(np.linalg.norm(inserted, axis=1) - 1).max() < 0.01
    flat = pcl_ppss.refine(unit_sphere[base], unit_sphere, levels=2, gains=[0.0, 0.0])
    assert np.all(flat["displacements"][flat["levels"] > 0] == 0)


def test_errors_are_exceptions_with_the_message(unit_sphere):
    with pytest.raises(ValueError, match="N, 3"):
        pcl_ppss.encode(unit_sphere[:, :2])
    with pytest.raises(ValueError, match="one attribute"):
        pcl_ppss.encode(unit_sphere, colors=np.zeros((len(unit_sphere), 3)), intensity=np.zeros(len(unit_sphere)))
    with pytest.raises(ValueError, match="colors"):
        pcl_ppss.encode(unit_sphere, colors=np.zeros((5, 3)))
    with pytest.raises(RuntimeError, match="not a ppss stream"):
        pcl_ppss.decode(b"this is not a stream")
    with pytest.raises(RuntimeError, match="truncated"):
        pcl_ppss.stream_info(b"")
    with pytest.raises(RuntimeError):
        pcl_ppss.encode(np.zeros((0, 3), dtype=np.float32))


def test_progress_is_monotone_and_cancels(unit_sphere):
    seen = []
    pcl_ppss.encode(unit_sphere, progress=lambda done, total: seen.append((done, total)))
    assert seen and all(d <= t for d, t in seen)
    assert all(a[0] <= b[0] for a, b in zip(seen, seen[1:]))
    with pytest.raises(RuntimeError, match="cancelled"):
        pcl_ppss.encode(unit_sphere, progress=lambda done, total: False)

    def boom(done, total):
        raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        pcl_ppss.decode(pcl_ppss.encode(unit_sphere), progress=boom)


def test_long_work_releases_the_gil(bunny):
    ticks = []
    worker = threading.Thread(target=lambda: pcl_ppss.encode(bunny, error=1e-4, threads=1))
    start = time.monotonic()
    worker.start()
    while worker.is_alive():
        ticks.append(time.monotonic())
        time.sleep(0.002)
    worker.join()
    elapsed = time.monotonic() - start
    # Holding the GIL, the encoder would let this loop tick only once or twice in all.
    assert elapsed > 0.2 and len(ticks) > 20
