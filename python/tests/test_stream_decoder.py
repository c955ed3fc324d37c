# SPDX-License-Identifier: BSD-3-Clause
"""pcl_ppss.StreamDecoder: a stream decoded as its bytes arrive gives each level as decode(max_level=k)
does, as soon as the level's bytes are in; a bad stream raises InputError."""
import numpy as np
import pytest

import pcl_ppss


@pytest.fixture(scope="module")
def stream():
    from conftest import sphere
    return pcl_ppss.encode(sphere(3000), error=3e-4, threads=2)


def feed(data, chunk, **options):
    decoder = pcl_ppss.StreamDecoder(**options)
    levels, received = {}, {}
    for at in range(0, len(data), chunk):
        for level in decoder.append(data[at:at + chunk]):
            levels[level["level"]] = level
            received[level["level"]] = min(at + chunk, len(data))
    return decoder, levels, received


@pytest.mark.parametrize("chunk", [1, 4096, None])
def test_levels_are_the_whole_decodes(stream, chunk):
    decoder, levels, _ = feed(stream, chunk or len(stream))
    assert decoder.complete and decoder.skipped == ""
    assert sorted(levels) == list(range(decoder.levels_ready))
    assert decoder.levels_ready == pcl_ppss.stream_info(stream)["levels_in_stream"] + 1
    for k, got in levels.items():
        whole = pcl_ppss.decode(stream, max_level=k)
        for key in ("points", "normals", "curvature", "levels"):
            assert np.array_equal(got[key], whole[key]), (k, key)


def test_a_level_is_ready_with_the_last_byte_of_its_chunk(stream):
    info = pcl_ppss.stream_info(stream)
    _, _, received = feed(stream, 1)
    ends = np.cumsum([len(stream) - sum(level["bytes"] for level in info["levels"])] +
                     [level["bytes"] for level in info["levels"]])
    assert [received[k] for k in sorted(received)] == list(ends)
    assert ends[-1] == len(stream)


def test_max_level_and_threads(stream):
    one, levels_one, _ = feed(stream, 4096, max_level=1, threads=1)
    _, levels_two, _ = feed(stream, 999, max_level=1, threads=2)
    assert one.complete and one.levels_ready == 2 and one.levels_wanted == 1
    assert np.array_equal(levels_one[1]["points"], levels_two[1]["points"])
    assert np.array_equal(one.level(0)["points"], levels_one[0]["points"])  # P_0 again, later


def test_bad_streams_raise(stream):
    decoder = pcl_ppss.StreamDecoder()
    with pytest.raises(pcl_ppss.InputError, match="PPSS"):
        decoder.append(b"not a stream at all")
    with pytest.raises(pcl_ppss.InputError):
        decoder.append(stream)  # refused for good
    corrupt = bytearray(stream)
    corrupt[len(stream) - 10] ^= 0xFF
    decoder = pcl_ppss.StreamDecoder()
    with pytest.raises(pcl_ppss.InputError, match="level"):
        decoder.append(bytes(corrupt))
    cut = pcl_ppss.StreamDecoder()
    assert cut.append(stream[:50]) == [] and cut.levels_ready == 0
    with pytest.raises(pcl_ppss.InputError, match="no level"):
        cut.level()
    with pytest.raises(ValueError):
        pcl_ppss.StreamDecoder(threads=-1)
