# SPDX-License-Identifier: BSD-3-Clause
"""Tiled containers (.ppsst) with Dask: the tiles of a cloud encoded on a Dask cluster.

    python3 -m pcl_ppss.tiles encode IN [IN ...] OUT.ppsst (--tile-size S | --tile-points N)
        [--halo W] [--error E] [--levels L] [--scheduler ADDRESS] [--workers N] [--scratch DIR]

The driver reads the inputs (one cloud), plans the tiles and writes every tile's points (its own,
then its halo's) to a scratch file in DIR (a directory the workers share; default a temporary
one). Each tile is one task: a worker reads its scratch file and encodes it. The driver then writes
the container in tile order. The result is the same container as ppss_tile_encode's, byte for byte.
Without --scheduler, a LocalCluster of --workers processes (default 2) runs the tasks.
"""
import argparse
import os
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


def encode_tiles(paths, out, tile_size=0.0, tile_points=0, halo=0.0, error=1e-4, levels=-1, scheduler=None,
                 workers=2, scratch=None):
    """Encodes the clouds at paths (one cloud) into the container out, on a Dask cluster."""
    from distributed import Client, LocalCluster

    points = np.concatenate([core.read_cloud(p) for p in paths])
    plan, members = plan_tiles(points, tile_size, tile_points, halo)
    header = core.container_header(points, error, plan["halo"])
    own_scratch = scratch is None
    directory = tempfile.mkdtemp(prefix="ppss_tiles_") if own_scratch else scratch
    cluster = None
    try:
        tasks = write_scratch(points, members, directory)
        del points
        if scheduler:
            client = Client(scheduler)
        else:
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
            client = Client(cluster)
        with client:
            futures = [client.submit(encode_tile_file, path, own, plan["boxes"], plan["halo"], t,
                                     header["diagonal"], error, levels, pure=False)
                       for t, (path, own) in enumerate(tasks)]
            tiles = client.gather(futures)
        container = core.write_container(header, tiles)
        temporary = out + ".part"
        with open(temporary, "wb") as f:
            f.write(container)
        os.replace(temporary, out)
        return {"tiles": len(tiles), "input_points": header["input_points"], "bytes": len(container)}
    finally:
        if cluster is not None:
            cluster.close()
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
    args = parser.parse_args(argv)
    if len(args.paths) < 2 or not args.paths[-1].endswith(".ppsst"):
        parser.error("expected IN [IN ...] OUT.ppsst")
    try:
        result = encode_tiles(args.paths[:-1], args.paths[-1], args.tile_size, args.tile_points, args.halo,
                              args.error, args.levels, args.scheduler, args.workers, args.scratch)
    except (RuntimeError, ValueError, OSError) as e:
        print("pcl_ppss.tiles: %s" % e, file=sys.stderr)
        return 1
    print(" ".join("%s=%s" % kv for kv in result.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
