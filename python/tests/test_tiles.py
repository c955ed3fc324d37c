# SPDX-License-Identifier: BSD-3-Clause
"""Tiles from Python: plans that partition the points, the out-of-core binning, and the Dask path (a
LocalCluster of 2 workers) writing the same container as ppss_tile_encode, byte for byte, in memory
and out of core."""
import os
import subprocess
import sys
import tempfile

import numpy as np
import pytest

import pcl_ppss
from pcl_ppss import _pcl_ppss as core
from pcl_ppss import tiles


def wavy_plane(n=90, step=0.05, seed=4):
    rng = np.random.default_rng(seed)
    x, y = np.meshgrid(np.arange(n) * step, np.arange(n) * step)
    x = x.ravel() + rng.uniform(-0.3, 0.3, x.size) * step
    y = y.ravel() + rng.uniform(-0.3, 0.3, y.size) * step
    return np.stack([500.0 + x, 700.0 + y, 0.2 * np.sin(2 * x)], axis=1).astype(np.float32)


def write_pcd(path, points):
    with open(path, "wb") as f:
        f.write(("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH %d\nHEIGHT 1\n"
                 "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA binary\n" % (len(points), len(points))).encode("ascii"))
        f.write(np.ascontiguousarray(points, dtype="<f4").tobytes())


def test_plans_partition_the_points_and_tiles_encode():
    points = wavy_plane()
    plan, members = tiles.plan_tiles(points, tile_points=2000)
    own = np.concatenate([o for o, _ in members])
    assert np.array_equal(np.sort(own), np.arange(len(points)))
    assert max(len(o) for o, _ in members) <= 2000 and plan["boxes"].shape == (len(members), 4)
    header = core.container_header(points, 1e-4, plan["halo"])
    o, h = members[0]
    entry, stream = core.encode_tile(points[np.concatenate([o, h])], len(o), plan["boxes"], plan["halo"], 0,
                                     header["diagonal"])
    assert entry["input_points"] == len(o) and entry["halo_points"] == len(h)
    prefixes = [level[0] for level in entry["levels"]]
    assert prefixes == sorted(prefixes) and prefixes[-1] == len(stream)
    assert pcl_ppss.stream_info(stream)["input_points"] == len(o) + len(h)
    with pytest.raises(ValueError, match="exactly one"):
        core.tile_plan(points, tile_size=1.0, tile_points=100)


def test_dask_writes_the_tools_container_byte_for_byte():
    tool = os.environ.get("PCL_PPSS_TILE_ENCODE")
    if not tool:
        pytest.skip("PCL_PPSS_TILE_ENCODE (the ppss_tile_encode tool) not given")
    pytest.importorskip("distributed")
    points = wavy_plane()
    with tempfile.TemporaryDirectory() as tmp:
        # Two input files are one cloud.
        a, b = os.path.join(tmp, "a.pcd"), os.path.join(tmp, "b.pcd")
        write_pcd(a, points[:4000])
        write_pcd(b, points[4000:])
        expected, got = os.path.join(tmp, "tool.ppsst"), os.path.join(tmp, "dask.ppsst")
        subprocess.run([tool, a, b, expected, "-tile_points", "2500"], check=True, capture_output=True)
        scratch = os.path.join(tmp, "scratch")
        os.mkdir(scratch)
        run = subprocess.run([sys.executable, "-m", "pcl_ppss.tiles", "encode", a, b, got, "--tile-points", "2500",
                              "--workers", "2", "--scratch", scratch], capture_output=True, text=True, timeout=300)
        assert run.returncode == 0, run.stderr
        assert "tiles=" in run.stdout
        assert len(os.listdir(scratch)) >= 3  # the workers read the tiles' scratch files
        assert open(got, "rb").read() == open(expected, "rb").read()
        bad = subprocess.run([sys.executable, "-m", "pcl_ppss.tiles", "encode", a, os.path.join(tmp, "x.ppsst"),
                              "--tile-size", "1e-9"], capture_output=True, text=True, timeout=300)
        assert bad.returncode == 1 and "10^7" in bad.stderr


def test_binned_tiles_hold_what_tile_members_selects():
    points = wavy_plane()
    with tempfile.TemporaryDirectory() as tmp:
        a, b = os.path.join(tmp, "a.pcd"), os.path.join(tmp, "b.pcd")
        write_pcd(a, points[:3000])
        write_pcd(b, points[3000:])
        binned = core.bin_tiles([a, b], 1.5, 0.0, tmp)
        plan, members = tiles.plan_tiles(points, tile_size=1.5)
        assert np.array_equal(binned["boxes"], plan["boxes"]) and binned["halo"] == plan["halo"]
        assert binned["input_points"] == len(points) and binned["streamed"]
        assert binned["diagonal"] == core.container_header(points, 1e-4, plan["halo"])["diagonal"]
        for t, (own, halo) in enumerate(members):
            loaded, own_count = core.load_tile(binned, t)
            assert own_count == len(own) == binned["own_count"][t]
            assert np.array_equal(loaded, points[np.concatenate([own, halo])])
        core.remove_tile_files(binned)
        assert sorted(os.listdir(tmp)) == ["a.pcd", "b.pcd"]
        with pytest.raises(RuntimeError):
            core.bin_tiles([os.path.join(tmp, "missing.pcd")], 1.5, 0.0, tmp)
        with pytest.raises(ValueError):
            core.load_tile(binned, len(members))


def test_dask_out_of_core_writes_the_tools_container_byte_for_byte():
    tool = os.environ.get("PCL_PPSS_TILE_ENCODE")
    if not tool:
        pytest.skip("PCL_PPSS_TILE_ENCODE (the ppss_tile_encode tool) not given")
    pytest.importorskip("distributed")
    points = wavy_plane()
    with tempfile.TemporaryDirectory() as tmp:
        a, b = os.path.join(tmp, "a.pcd"), os.path.join(tmp, "b.pcd")
        write_pcd(a, points[:4000])
        write_pcd(b, points[4000:])
        expected, got = os.path.join(tmp, "tool.ppsst"), os.path.join(tmp, "dask.ppsst")
        subprocess.run([tool, a, b, expected, "-tile_size", "1.5"], check=True, capture_output=True)
        scratch = os.path.join(tmp, "scratch")
        os.mkdir(scratch)
        run = subprocess.run([sys.executable, "-m", "pcl_ppss.tiles", "encode", a, b, got, "--tile-size", "1.5",
                              "--workers", "2", "--scratch", scratch], capture_output=True, text=True, timeout=300)
        assert run.returncode == 0, run.stderr
        assert "out_of_core=1" in run.stdout
        assert os.listdir(scratch) == []  # the binned files are removed after the container is written
        assert open(got, "rb").read() == open(expected, "rb").read()
