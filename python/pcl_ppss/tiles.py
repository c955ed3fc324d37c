# SPDX-License-Identifier: BSD-3-Clause
"""Tiled containers (.ppsst) with Dask: the tiles of a cloud encoded on a Dask cluster.

    python3 -m pcl_ppss.tiles encode IN [IN ...] OUT.ppsst (--tile-size S | --tile-points N)
        [--halo W] [--error E] [--levels L] [--scheduler ADDRESS] [--workers N] [--scratch DIR]
        [--in-memory]

With --tile-size the driver reads the inputs (binary PCD or PLY) in chunks and bins their points into
one scratch file per tile in DIR (a directory the workers share; default a temporary one), as
ppss_tile_encode does out of core: its memory follows a chunk, not the cloud. With --tile-points (or
--in-memory) it loads the cloud, plans the tiles and writes every tile's points (its own, then its
halo's) to a scratch file. Each tile is one task: a worker reads its tile's points from the scratch
files and encodes them. The driver then writes the container in tile order. The result is the same
container as ppss_tile_encode's, byte for byte. Without --scheduler, a LocalCluster of --workers
processes (default 2) runs the tasks. The options (in the tools' limits), the files (regular inputs,
an output in an existing writable directory) and the scheduler (which must answer within 5 s) are
checked before any work.
"""
import argparse
import math
import os
import stat
import shutil
import sys
import tempfile

import numpy as np

from . import _pcl_ppss as core


def plan_tiles(points, tile_size=0.0, tile_points=0, halo=0.0):
    """The plan (boxes, halo) and every tile's (own, halo) index arrays."""
    plan = core.tile_plan(points, tile_size=tile_size, tile_points=tile_points, halo=halo)
    members = core.tile_members(points, plan["boxes"], plan["halo"])
    return plan, members


def write_scratch(points, members, directory):
    """One .npy per tile (own points, then halo points); returns [(path, own_count)]."""
    tasks = []
    for t, (own, halo) in enumerate(members):
        path = os.path.join(directory, "tile_%06d.npy" % t)
        np.save(path, points[np.concatenate([own, halo])])
        tasks.append((path, len(own)))
    return tasks


def encode_tile_file(path, own_count, boxes, halo, tile, diagonal, error, levels):
    """A worker's task: the tile in the scratch file at path, encoded: (entry, stream bytes)."""
    return core.encode_tile(np.load(path), own_count, boxes, halo, tile, diagonal, error=error, levels=levels,
                            threads=1)


def encode_binned_tile(binned, tile, diagonal, error, levels):
    """A worker's task out of core: tile's own and halo points from bin_tiles's scratch files, encoded."""
    points, own_count = core.load_tile(binned, tile)
    return core.encode_tile(points, own_count, binned["boxes"], binned["halo"], tile, diagonal, error=error,
                            levels=levels, threads=1)


def prepare_in_memory(paths, tile_size, tile_points, halo, error, directory):
    """The whole cloud read, planned and written per tile (.npy): (header, tasks, cleanup)."""
    points = np.concatenate([core.read_cloud(p) for p in paths])
    plan, members = plan_tiles(points, tile_size, tile_points, halo)
    header = core.container_header(points, error, plan["halo"])
    tasks = [(encode_tile_file, (path, own, plan["boxes"], plan["halo"], t, header["diagonal"]))
             for t, (path, own) in enumerate(write_scratch(points, members, directory))]
    return header, tasks, lambda: None


def prepare_out_of_core(paths, tile_size, halo, error, directory):
    """The files read in chunks and binned (core.bin_tiles): (header, tasks, cleanup)."""
    binned = core.bin_tiles(paths, tile_size, halo, directory)
    header = {key: binned[key] for key in ("box_min", "box_max", "diagonal", "input_points", "halo")}
    header["error_bound"] = error
    tasks = [(encode_binned_tile, (binned, t, header["diagonal"])) for t in range(len(binned["own_count"]))]
    return header, tasks, lambda: core.remove_tile_files(binned)


SCHEDULER_CONNECT_SECONDS = 5


def check_options(tile_size, tile_points, halo, error, levels, workers):
    """ValueError naming the option (as the command line spells it) for a value out of range, before any
    work; the limits are the library's, the tools' (core.limits)."""
    limits = core.limits
    if not limits["min_error_bound"] <= error <= limits["max_error_bound"]:
        raise ValueError("--error: expected a bound in [%g, %g] (a fraction of the diagonal), got %g"
                         % (limits["min_error_bound"], limits["max_error_bound"], error))
    if not -1 <= levels <= limits["max_encode_levels"]:
        raise ValueError("--levels: expected -1 (derived) or a level count in [0, %d], got %d"
                         % (limits["max_encode_levels"], levels))
    if not (tile_size > 0.0 and math.isfinite(tile_size)) and not tile_points > 0:
        raise ValueError("--tile-size or --tile-points: expected a finite tile size > 0 or a point count > 0, "
                         "got %g and %d" % (tile_size, tile_points))
    if not (halo >= 0.0 and math.isfinite(halo)):
        raise ValueError("--halo: expected a finite width >= 0, got %g" % halo)
    if workers < 1:
        raise ValueError("--workers: expected at least 1 worker, got %d" % workers)


def check_files(paths, out, scratch):
    """Every input a regular file (not a directory, device or FIFO, which would block or read forever),
    and out writable in an existing directory: ValueError naming the path, before any work."""
    for path in paths:
        try:
            mode = os.stat(path).st_mode
        except OSError as e:
            raise ValueError("%s: cannot be read (%s)" % (path, e.strerror)) from None
        if not stat.S_ISREG(mode):
            raise ValueError("%s: not a regular file (a directory, device, FIFO or socket)" % path)
        if not os.access(path, os.R_OK):
            raise ValueError("%s: not readable" % path)
    directory = os.path.dirname(os.path.abspath(out))
    if not os.path.isdir(directory):
        raise ValueError("%s: the output's directory %s does not exist" % (out, directory))
    if os.path.isdir(out) or not os.access(directory, os.W_OK):
        raise ValueError("%s: cannot be written (a directory, or its directory is not writable)" % out)
    if scratch is not None and not os.path.isdir(scratch):
        raise ValueError("--scratch %s: not a directory" % scratch)


def connect(scheduler, workers):
    """(client, cluster): a Client of the scheduler at that address (refused within
    SCHEDULER_CONNECT_SECONDS when nothing answers), or of a new LocalCluster of workers processes."""
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            return Client(scheduler, timeout="%ds" % SCHEDULER_CONNECT_SECONDS), None
        except (OSError, TimeoutError) as e:
            raise RuntimeError("--scheduler %s: no Dask scheduler answered within %d s (%s)"
                               % (scheduler, SCHEDULER_CONNECT_SECONDS, e)) from None
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
    return Client(cluster), cluster


def encode_tiles(paths, out, tile_size=0.0, tile_points=0, halo=0.0, error=1e-4, levels=-1, scheduler=None,
                 workers=2, scratch=None, in_memory=False):
    """Encodes the clouds at paths (one cloud) into the container out, on a Dask cluster. With
    tile_size (and not in_memory) the driver reads the files in chunks and bins them into per-tile
    scratch files, as ppss_tile_encode does: its memory follows a chunk, not the cloud. The options,
    the files and the scheduler are checked before any work."""
    check_options(tile_size, tile_points, halo, error, levels, workers)
    check_files(paths, out, scratch)
    client, cluster = connect(scheduler, workers)
    own_scratch = scratch is None
    directory = tempfile.mkdtemp(prefix="ppss_tiles_") if own_scratch else scratch
    cleanup = lambda: None  # noqa: E731
    out_of_core = tile_size > 0.0 and not in_memory
    try:
        if out_of_core:
            header, tasks, cleanup = prepare_out_of_core(paths, tile_size, halo, error, directory)
        else:
            header, tasks, cleanup = prepare_in_memory(paths, tile_size, tile_points, halo, error, directory)
        with client:
            futures = [client.submit(task, *arguments, error, levels, pure=False) for task, arguments in tasks]
            tiles = client.gather(futures)
        container = core.write_container(header, tiles)
        temporary = out + ".part"
        with open(temporary, "wb") as f:
            f.write(container)
        os.replace(temporary, out)
        return {"tiles": len(tiles), "input_points": header["input_points"], "bytes": len(container),
                "out_of_core": int(out_of_core)}
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
        cleanup()
        if own_scratch:
            shutil.rmtree(directory, ignore_errors=True)


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python3 -m pcl_ppss.tiles", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    enc = sub.add_parser("encode", help="encode clouds into a tiled container on a Dask cluster")
    enc.add_argument("paths", nargs="+", metavar="IN... OUT.ppsst")
    size = enc.add_mutually_exclusive_group(required=True)
    size.add_argument("--tile-size", type=float, default=0.0)
    size.add_argument("--tile-points", type=int, default=0)
    enc.add_argument("--halo", type=float, default=0.0)
    enc.add_argument("--error", type=float, default=1e-4)
    enc.add_argument("--levels", type=int, default=-1)
    enc.add_argument("--scheduler", default=None, help="a Dask scheduler's address (default: a LocalCluster)")
    enc.add_argument("--workers", type=int, default=2, help="workers of the LocalCluster (default 2)")
    enc.add_argument("--scratch", default=None, help="a directory every worker can read (default: a temporary one)")
    enc.add_argument("--in-memory", action="store_true",
                     help="with --tile-size, load the whole cloud instead of binning it in chunks (the same container)")
    args = parser.parse_args(argv)
    if len(args.paths) < 2 or not args.paths[-1].endswith(".ppsst"):
        parser.error("expected IN [IN ...] OUT.ppsst")
    try:
        result = encode_tiles(args.paths[:-1], args.paths[-1], args.tile_size, args.tile_points, args.halo,
                              args.error, args.levels, args.scheduler, args.workers, args.scratch, args.in_memory)
    except (RuntimeError, ValueError, OSError) as e:
        print("pcl_ppss.tiles: %s" % e, file=sys.stderr)
        return 1
    print(" ".join("%s=%s" % kv for kv in result.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
