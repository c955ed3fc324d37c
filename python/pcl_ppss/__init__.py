# SPDX-License-Identifier: BSD-3-Clause
"""Progressive point set surfaces (Fleishman, Cohen-Or, Alexa, Silva 2003) on numpy arrays.

    import numpy as np, pcl_ppss
    points = np.loadtxt("cloud.xyz", dtype=np.float32)           # (N, 3)
    stream = pcl_ppss.encode(points, error=1e-4)                  # bytes
    print(pcl_ppss.stream_info(stream)["levels"])                 # per-level sizes
    coarse = pcl_ppss.decode(stream, max_level=1)["points"]       # levels 0..1
    exact = pcl_ppss.encode(points, error=1e-4, bound="points")   # every point within 1e-4 D
    close = pcl_ppss.decode(exact)["points"]                      # of one of these (max norm)
    live = pcl_ppss.StreamDecoder()                               # as the bytes arrive:
    for level in live.append(stream[:4096]): print(level["level"], level["points"].shape)

Every function takes keyword options, releases the GIL during its work, calls progress(done, total)
now and then when given one (returning False cancels), and raises ValueError (or TypeError) naming
the argument on a bad one. Data the library refuses (too few points, a corrupt stream) raises
InputError, both a ValueError and a RuntimeError, "argument: the library's message".
"""
from ._pcl_ppss import InputError, StreamDecoder, decode, encode, refine, sample_base, smooth, stream_info

__all__ = ["smooth", "sample_base", "refine", "encode", "decode", "stream_info", "StreamDecoder", "InputError"]
__version__ = "@PROJECT_VERSION@"
