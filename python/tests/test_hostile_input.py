# SPDX-License-Identifier: BSD-3-Clause
"""Hostile arguments to the Python module and the Dask driver: each is refused before any work, within
a second, by ValueError or TypeError naming the argument (the driver: exit 1 and one message naming
the option), with the tools' limits and words where a tool has the same option. The calls that used
to crash or run away run in a child process (sandbox.Sandbox), so that they fail the test, not pytest."""
import os
import re
import subprocess
import sys
import tempfile
import time

import numpy as np
import pytest

import pcl_ppss
from pcl_ppss import _pcl_ppss as core
from conftest import write_pcd_xyz
from sandbox import Sandbox


@pytest.fixture(scope="module")
def p(bunny):
    """A 3,000-point subset of the bunny."""
    return np.ascontiguousarray(bunny[:: max(1, len(bunny) // 3000)][:3000])


@pytest.fixture(scope="module")
def sandbox():
    box = Sandbox()
    yield box
    box.close()


@pytest.fixture(scope="module")
def stream(p):
    return pcl_ppss.encode(p, error=1e-3)


def refused_quickly(sandbox, name, *args, names, kind="ValueError", **kwargs):
    """core.name(*args, **kwargs) in the sandbox raises kind, whose message names names, within 1 s."""
    status, type_name, message, _, seconds = sandbox.call(name, *args, **kwargs)
    assert (status, type_name) == ("raised", kind), (status, type_name, message)
    assert re.search(names, message), message
    assert seconds < 1.0, seconds
    return message


def test_thread_counts_beyond_the_limit_are_refused(p, sandbox, stream):
    limit = core.limits["max_threads"]
    for threads in (10**6, limit + 1):
        for name, args in (("encode", (p,)), ("smooth", (p,)), ("sample_base", (p,)), ("decode", (stream,))):
            message = refused_quickly(sandbox, name, *args, names=r"^threads: .*\[0, %d\]" % limit, threads=threads)
        refused_quickly(sandbox, "refine", p[:300], names="^threads", threads=threads)
    assert message == "threads: expected a thread count in [0, %d] (0: one per core), got %d" % (limit, limit + 1)
    refused_quickly(sandbox, "smooth", p, names="^threads", threads=-1)
    assert pcl_ppss.smooth(p[:500], threads=limit)["points"].shape == (500, 3)


def test_refine_levels_and_rho_beyond_memory_are_refused_at_once(p, sandbox):
    base = p[pcl_ppss.sample_base(p)]
    message = refused_quickly(sandbox, "refine", base, p, names=r"^levels 3 with rho 1e-07: about .* points.*"
                              r"give levels [0-9]+ or fewer, or a larger rho", rho=1e-7)
    assert "budget" in message
    refused_quickly(sandbox, "refine", base, p, names=r"^levels 12: about .* points.*give levels [0-9]+ or fewer",
                    levels=12)
    for levels in (16, 99, -1):
        refused_quickly(sandbox, "refine", base, p, names=r"^levels: expected a level count in \[0, 12\], got",
                        levels=levels)
    refused_quickly(sandbox, "encode", p, names=r"^levels: .*\[-1, 16\]", levels=17)
    refused_quickly(sandbox, "decode", pcl_ppss.encode(p[:500]), names=r"^max_level: ", max_level=99)


def tool(name):
    encode = os.environ.get("PCL_PPSS_ENCODE")
    if not encode:
        pytest.skip("PCL_PPSS_ENCODE (the tools' directory) not given")
    return os.path.join(os.path.dirname(encode), name)


def test_the_tools_and_python_refuse_with_the_same_words(p, stream):
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "s.ppss")
        with open(path, "wb") as f:
            f.write(stream)
        run = subprocess.run([tool("ppss_decode"), path, os.path.join(tmp, "o.pcd"), "-gains", "1,1e39"],
                             capture_output=True, text=True, timeout=60)
        with pytest.raises(ValueError) as python:
            pcl_ppss.decode(stream, gains=[1, 1e39])
        assert run.returncode == 1 and str(python.value).startswith("gains: 1e+39 is beyond the limit 1000")
        assert run.stderr.strip().endswith("-" + str(python.value) + "."), run.stderr
        write_pcd_xyz(os.path.join(tmp, "b.pcd"), p[:300])
        run = subprocess.run([tool("ppss_smooth"), os.path.join(tmp, "b.pcd"), os.path.join(tmp, "o.pcd"),
                              "-threads", "1000"], capture_output=True, text=True, timeout=60)
        with pytest.raises(ValueError) as python:
            pcl_ppss.smooth(p, threads=1000)
        assert run.returncode == 1 and run.stderr.strip().endswith("-" + str(python.value) + "."), run.stderr
        run = subprocess.run([tool("ppss_refine"), os.path.join(tmp, "b.pcd"), os.path.join(tmp, "o.pcd"), "-rho",
                              "1e-7"], capture_output=True, text=True, timeout=60)
        assert run.returncode == 1 and re.search(r"-levels 3 with -rho 1e-07: about .*, or a larger -rho", run.stderr)


def test_gains_beyond_the_limit_are_refused(stream, p):
    for gains in ([1e39], [1, -1e4], [float("nan")], [float("inf")]):
        with pytest.raises(ValueError, match="^gains: "):
            pcl_ppss.decode(stream, gains=gains)
        with pytest.raises(ValueError, match="^gains: "):
            pcl_ppss.refine(p[:300], gains=gains)
    decoded = pcl_ppss.decode(stream, gains=[1000, 1000, 1000])["points"]
    assert np.isfinite(decoded).all()


def test_attribute_bounds_and_values_are_checked(p):
    for bad in (-1.0, float("nan"), float("inf"), 1e-13):
        with pytest.raises(ValueError, match="^intensity_error: "):
            pcl_ppss.encode(p, intensity=np.ones(len(p), np.float32), intensity_error=bad)
    with pytest.raises(ValueError, match="^intensity: "):
        pcl_ppss.encode(p, intensity=np.full(len(p), np.nan, np.float32))
    for bad in ((-1, 3), (3, 128)):
        with pytest.raises(ValueError, match="^color_error: "):
            pcl_ppss.encode(p, colors=np.zeros((len(p), 3), np.uint8), color_error=bad)
    for value in (0.9, 300.0, float("nan"), -5.0, 2.0**40, 12.5):
        colors = np.zeros((len(p), 3), np.float64)
        colors[7, 1] = value
        with pytest.raises(ValueError, match="^colors: .*at row 7"):
            pcl_ppss.encode(p, colors=colors)
    big = np.zeros((len(p), 3), np.int64)
    big[0, 0] = 2**40
    with pytest.raises(ValueError, match="^colors: "):
        pcl_ppss.encode(p, colors=big)
    # Whole numbers given as floats are accepted: they are those numbers.
    colors = (np.arange(3 * len(p)).reshape(-1, 3) % 256).astype(np.float64)
    decoded = pcl_ppss.decode(pcl_ppss.encode(p, colors=colors, color_error=(0, 0)))
    assert decoded["colors"].dtype == np.uint8 and set(np.unique(decoded["colors"])) <= set(range(256))
    assert decoded["colors"].max() > 200


def test_refine_targets_and_widths_are_checked(p):
    base = p[:300]
    for kwargs, name in ((dict(view_point=[float("nan")] * 3), "view_point"),
                         (dict(view_point=[0, 0, float("inf")]), "view_point"),
                         (dict(view_point=[0, 0, 1], view_angle=0.0), "view_angle"),
                         (dict(view_point=[0, 0, 1], view_angle=float("nan")), "view_angle"),
                         (dict(target_spacing=-1), "target_spacing"),
                         (dict(target_spacing=float("nan")), "target_spacing"),
                         (dict(rho=-1), "rho"), (dict(rho=float("inf")), "rho"), (dict(width=-1), "width"),
                         (dict(reference_width=float("nan")), "reference_width")):
        with pytest.raises(ValueError, match="^%s: " % name):
            pcl_ppss.refine(base, **kwargs)
    for kwargs, name in ((dict(width=float("nan")), "width"), (dict(order=0), "order"), (dict(order=9), "order")):
        with pytest.raises(ValueError, match="^%s: " % name):
            pcl_ppss.smooth(base, **kwargs)
    with pytest.raises(ValueError, match="^max_normal_deviation: "):
        pcl_ppss.sample_base(base, max_normal_deviation=-1)
    with pytest.raises(ValueError, match="^error: "):
        pcl_ppss.encode(base, error=-1)


class RaisingBool:
    def __bool__(self):
        raise KeyError("from __bool__")


def test_the_progress_callback_contract(p):
    points = p[:1000]
    for answer in (None, True, np.True_):
        assert len(pcl_ppss.smooth(points, progress=lambda done, total, a=answer: a)["points"]) == 1000
    for answer in (False, np.False_):
        with pytest.raises(RuntimeError, match="cancelled"):
            pcl_ppss.smooth(points, progress=lambda done, total, a=answer: a)
    for answer in ("no", float("nan"), 0, 1, RaisingBool(), [False]):
        with pytest.raises(TypeError, match="^progress: the callback must return None or True"):
            pcl_ppss.smooth(points, progress=lambda done, total, a=answer: a)
        with pytest.raises(TypeError, match="^progress: "):
            pcl_ppss.encode(points, progress=lambda done, total, a=answer: a)

    def raising(done, total):
        raise KeyError("the callback's own")

    with pytest.raises(KeyError, match="the callback's own"):
        pcl_ppss.smooth(points, progress=raising)
    with pytest.raises(TypeError, match="^progress: expected None or a callable"):
        pcl_ppss.smooth(points, progress=5)


# ------------------------------------------------------------------------------------------ the Dask driver


def driver(*arguments, timeout=60):
    """(returncode, stderr, seconds) of python3 -m pcl_ppss.tiles encode ARGUMENTS."""
    start = time.monotonic()
    run = subprocess.run([sys.executable, "-m", "pcl_ppss.tiles", "encode", *arguments], capture_output=True,
                         text=True, timeout=timeout)
    return run.returncode, run.stderr, time.monotonic() - start


@pytest.fixture(scope="module")
def cloud_file(p):
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "p.pcd")
        write_pcd_xyz(path, p)
        yield path


def test_the_driver_refuses_bad_options_before_any_work(cloud_file):
    out = os.path.join(os.path.dirname(cloud_file), "o.ppsst")
    for options, pattern in ((["--workers", "0"], "--workers: .* got 0"), (["--workers", "-1"], "--workers: "),
                             (["--error", "-1"], r"--error: .*got -1$"), (["--error", "nan"], "--error: "),
                             (["--levels", "99"], "--levels: "), (["--halo", "-1"], "--halo: ")):
        rc, stderr, seconds = driver(cloud_file, out, "--tile-size", "300", *options, timeout=30)
        assert rc == 1 and re.search(pattern, stderr.strip()), (options, stderr)
        assert seconds < 10 and not os.path.exists(out)
    rc, stderr, _ = driver(cloud_file, out, "--tile-size", "nan", timeout=30)
    assert rc == 1 and "--tile-size" in stderr


def test_the_driver_refuses_files_that_are_not_regular(cloud_file):
    tmp = os.path.dirname(cloud_file)
    fifo = os.path.join(tmp, "fifo.pcd")
    if not os.path.exists(fifo):
        os.mkfifo(fifo)
    out = os.path.join(tmp, "o.ppsst")
    for path in ("/dev/zero", fifo, tmp):
        for mode in (["--tile-size", "300"], ["--tile-points", "1000"]):
            rc, stderr, seconds = driver(path, out, *mode, timeout=30)
            assert rc == 1 and "not a regular file" in stderr and path in stderr, stderr
            assert seconds < 10
    rc, stderr, seconds = driver(cloud_file, os.path.join(tmp, "missing", "o.ppsst"), "--tile-size", "300")
    assert rc == 1 and "does not exist" in stderr and ".part" not in stderr and seconds < 10, stderr


def test_the_driver_gives_up_on_a_scheduler_that_does_not_answer(cloud_file):
    pytest.importorskip("distributed")
    out = os.path.join(os.path.dirname(cloud_file), "o.ppsst")
    rc, stderr, seconds = driver(cloud_file, out, "--tile-size", "300", "--scheduler", "tcp://127.0.0.1:1")
    assert rc == 1 and "--scheduler tcp://127.0.0.1:1: no Dask scheduler answered" in stderr, stderr
    assert seconds < 15


def test_data_the_library_refuses_is_a_value_error_naming_the_argument(p):
    # Too few points, and bytes that are no stream: the library's message, as a ValueError that is
    # also the RuntimeError it always was.
    m = pcl_ppss
    for call, name in ((lambda: m.encode(p[:5]), "points"), (lambda: m.decode(b"not a stream at all"), "data"),
                       (lambda: m.stream_info(b"\x00" * 40), "data"), (lambda: m.smooth(p[:3]), "points")):
        with pytest.raises(m.InputError) as raised:
            call()
        assert isinstance(raised.value, ValueError) and isinstance(raised.value, RuntimeError)
        assert str(raised.value).startswith(name + ": "), str(raised.value)


def test_read_cloud_reads_and_refuses_as_the_tools_do(sandbox):
    """read_cloud is the tools' guarded reader (pcl_ppss_io): a file PCL would crash on, a header that
    promises more than the file holds, points without z are refused with the tools' words; double
    coordinates read as their values (PCL's conversion gave zeros)."""
    with tempfile.TemporaryDirectory() as tmp:
        def path(name, content):
            with open(os.path.join(tmp, name), "wb") as f:
                f.write(content)
            return os.path.join(tmp, name)

        header = ("VERSION 0.7\nFIELDS %s\nSIZE %s\nTYPE %s\nCOUNT %s\nWIDTH %d\nHEIGHT 1\n"
                  "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA binary\n")
        xyz = np.arange(30, dtype=np.float64).reshape(10, 3) / 7.0
        cases = {
            path("text.pcd", b"0 0 0\n1 1 1\n"): r"text.pcd: not a readable pcd file \(no PCD header",
            path("cut.pcd", (header % ("x y z", "4 4 4", "F F F", "1 1 1", 1000, 1000)).encode()
                 + xyz.astype(np.float32).tobytes()): r"cut.pcd: the header declares 1000 points, more than",
            path("xy.pcd", (header % ("x y", "4 4", "F F", "1 1", 10, 10)).encode()
                 + xyz[:, :2].astype(np.float32).tobytes()): r"xy.pcd: the points have no z coordinate \(fields: x y\)",
            path("cloud.xyz", b"0 0 0\n"): r"cloud.xyz: unsupported file type",
        }
        for file, words in cases.items():
            refused_quickly(sandbox, "read_cloud", file, names=words, kind="RuntimeError")
        doubles = path("double.pcd", (header % ("x y z", "8 8 8", "F F F", "1 1 1", 10, 10)).encode() + xyz.tobytes())
        assert np.array_equal(core.read_cloud(doubles), xyz.astype(np.float32))
