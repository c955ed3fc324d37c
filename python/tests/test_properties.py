# SPDX-License-Identifier: BSD-3-Clause
"""Property tests (Hypothesis): random shapes, dtypes and values (NaN, inf, huge) and random option
dictionaries against encode, decode (random and mutated bytes), refine, smooth and sample_base. Every
call runs in a child process with a memory limit (sandbox.Sandbox), so that a signal, a hang (a time
limit per call) or a blown memory limit fails the test. A call either works, or fails the documented
way: ValueError or TypeError naming one of the arguments given, within 1 s, or InputError (a
ValueError and a RuntimeError) naming the argument whose data the library refused, with its message. The examples are derandomized and bounded, so that
every run (and CI) tries the same ones."""
import os
import warnings

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from conftest import sphere  # noqa: E402
from sandbox import Sandbox  # noqa: E402

EXAMPLES = settings(max_examples=60, derandomize=True, deadline=None, database=None,
                    suppress_health_check=list(HealthCheck))
CALL_SECONDS = 20.0
SPECIAL = [0.0, -0.0, 1.0, -1.0, 1e-30, 1e30, 3e38, -3e38, 1e300, float("nan"), float("inf"), float("-inf")]


@pytest.fixture(scope="module")
def sandbox():
    box = Sandbox()
    yield box
    box.close()


@st.composite
def point_arrays(draw):
    """An array of points: mostly (N, 3) on a sphere, sometimes another shape, dtype or hostile values."""
    shape = draw(st.sampled_from([(400, 3)] * 6 + [(60, 3)] * 2 + [(0, 3), (1, 3), (4, 3), (10,), (10, 2), (10, 4),
                                                                   (2, 3, 3), (0,)]))
    dtype = draw(st.sampled_from([np.float32] * 6 + [np.float64] * 2 + [np.int32, np.int64, np.float16, np.bool_,
                                                                        np.uint8, np.complex64, object]))
    count = int(np.prod(shape))
    values = sphere(max(1, count // 3 + 1), seed=draw(st.integers(0, 3))).astype(np.float64).reshape(-1)[:count] * draw(
        st.sampled_from([1.0, 100.0, 1e-6, 1e12]))
    for _ in range(draw(st.sampled_from([0, 0, 0, 1, 2, 3]))):
        if count:
            values[draw(st.integers(0, count - 1))] = draw(st.sampled_from(SPECIAL))
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return np.asarray(values.reshape(shape)).astype(dtype)


def option_values():
    return st.one_of(st.sampled_from(SPECIAL + [-1, 0, 1, 2, 3, 17, 99, 2**31, 2**63, -(2**63)]),
                     st.integers(-10, 300), st.floats(allow_nan=True, allow_infinity=True),
                     st.sampled_from(["", "mls", "points", "surface", "no", None, True, False, [], [1.0], [0, 0, 1],
                                      [float("nan")] * 3, (3, 8), (-1, 500), [1e39], [1.0, 2.0, 3.0]]))


def options(names):
    return st.dictionaries(st.sampled_from(names), option_values(), max_size=2)


def check(sandbox, name, args, kwargs):
    """The call works or fails the documented way (the module docstring's rules)."""
    status, type_name, message, value, seconds = sandbox.call(name, *args, timeout=CALL_SECONDS, **kwargs)
    if os.environ.get("PCL_PPSS_PROPERTY_LOG"):
        with open(os.environ["PCL_PPSS_PROPERTY_LOG"], "a") as log:
            log.write("%s\t%s\t%s\t%.3f\t%s\n" % (name, status, type_name, seconds, message[:90].replace("\n", " ")))
    if status == "ok":
        return value
    what = "%s: %s" % (type_name, message)
    assert type_name in ("ValueError", "TypeError", "InputError"), what
    if type_name == "InputError":  # the library refused the data: "argument: its message"
        assert message.split(":")[0] in ("points", "data", "base"), what
    else:
        named = ["points", "data", "base", "reference", "colors", "intensity"] + list(kwargs)
        # pybind11's own TypeError for a value of the wrong type lists the signature, every name with it.
        assert "incompatible function arguments" in message or any(n in message for n in named), what
        assert seconds < 1.0, (what, seconds)
    return None


ENCODE = ["error", "levels", "color_error", "intensity_error", "threads", "reference_surface", "bound", "point_step",
          "surface_error", "keep_duplicates", "progress"]
REFINE = ["levels", "rho", "width", "reference_width", "gains", "target_spacing", "view_point", "view_angle",
          "threads", "progress"]


@EXAMPLES
@given(points=point_arrays(), kwargs=options(ENCODE), attribute=st.sampled_from([None, "colors", "intensity"]),
       attribute_value=st.sampled_from([0, 12, 255, 255.5, -1, 1e10, float("nan")]))
def test_encode_holds_against_random_input(sandbox, points, kwargs, attribute, attribute_value):
    if attribute:
        rows = len(points) if points.ndim else 0
        kwargs[attribute] = np.full((rows, 3) if attribute == "colors" else (rows,), attribute_value, np.float64)
    check(sandbox, "encode", (points,), kwargs)


@EXAMPLES
@given(points=point_arrays(), kwargs=options(REFINE), with_reference=st.booleans())
def test_refine_holds_against_random_input(sandbox, points, kwargs, with_reference):
    args = (points[:100], points) if with_reference else (points[:100],)
    check(sandbox, "refine", args, kwargs)


@EXAMPLES
@given(points=point_arrays(), kwargs=options(["width", "order", "threads"]))
def test_smooth_holds_against_random_input(sandbox, points, kwargs):
    check(sandbox, "smooth", (points,), kwargs)


@EXAMPLES
@given(points=point_arrays(), kwargs=options(["width", "max_normal_deviation", "seed", "threads"]))
def test_sample_base_holds_against_random_input(sandbox, points, kwargs):
    check(sandbox, "sample_base", (points,), kwargs)


@pytest.fixture(scope="module")
def streams(sandbox):
    """Small streams of every kind to mutate: surface, with colour, with intensity, with a points bound."""
    points = sphere(400, seed=5)
    out = []
    for kwargs in ({}, {"colors": np.full((400, 3), 7, np.uint8)}, {"intensity": np.linspace(0, 1, 400)},
                   {"bound": "points"}):
        status, _, message, value, _ = sandbox.call("encode", points, error=1e-3, **kwargs)
        assert status == "ok", message
        out.append(value)
    return out


@st.composite
def mutated_streams(draw, streams):
    data = bytearray(streams[draw(st.integers(0, len(streams) - 1))])
    kind = draw(st.sampled_from(["intact", "flip", "flip", "truncate", "truncate", "insert", "random", "overwrite"]))
    if kind == "random":
        return draw(st.binary(max_size=300))
    for _ in range(draw(st.integers(1, 4)) if kind != "intact" else 0):
        at = min(len(data) - 1, int(draw(st.floats(0.0, 1.0)) * len(data)))
        if kind == "flip":
            data[at] ^= 1 << draw(st.integers(0, 7))
        elif kind == "truncate":
            del data[at:]
            break
        elif kind == "insert":
            data[at:at] = draw(st.binary(min_size=1, max_size=8))
        else:
            data[at:at + 4] = draw(st.sampled_from([b"\xff\xff\xff\xff", b"\x00\x00\x00\x00", b"\x7f\xff\xff\xff"]))
    return bytes(data)


def test_decode_holds_against_random_and_mutated_bytes(sandbox, streams):
    @EXAMPLES
    @given(data=mutated_streams(streams), kwargs=options(["max_level", "gains", "geometry_only", "surface",
                                                          "threads"]))
    def one(data, kwargs):
        check(sandbox, "decode", (data,), kwargs)
        check(sandbox, "stream_info", (data,), {})

    one()
