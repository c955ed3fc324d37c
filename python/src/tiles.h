// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file tiles.h
 * \brief The Python module's tile functions (codec/tiling.h, codec/tile_container.h), in pieces that
 * a scheduler can spread: a plan, each tile's members, one tile's encoding (from its own points and
 * its halo's), and the container of the encoded tiles. Plain values cross between them (arrays,
 * dicts, bytes), so they pickle to Dask's workers.
 */
#pragma once

#include "arrays.h"

#include <pybind11/pybind11.h>

#include <string>
#include <vector>

namespace pcl_ppss {
namespace python {

/** \brief The finite x, y, z of a PCD or PLY file, as an (N, 3) float32 array: io::loadCloud, the
 * tools' guarded reader (its refusals raise RuntimeError: a header that promises more than the file
 * holds, no x, y or z, no finite point, a coordinate beyond 1e15, ...). */
py::array_t<float> readCloud (const std::string& path);

/** \brief codec::planTiles: a dict of boxes ((T, 4) float64: min x, min y, max x, max y) and halo. */
py::dict tilePlan (const PointArray& points, double tile_size, std::size_t tile_points, double halo);

/** \brief codec::tileMembers: for every tile, (own, halo) int64 index arrays into \a points. */
py::list tileMembers (const PointArray& points, const py::array_t<double>& boxes, double halo);

/** \brief codec::encodeTile of a tile whose points are \a points: its \a own_count own points, then its
 * halo's: (entry dict, stream bytes). */
py::tuple encodeTile (const PointArray& points, std::size_t own_count, const py::array_t<double>& boxes, double halo,
                      std::uint32_t tile, double diagonal, double error, int levels, long long threads);

/** \brief codec::binTiles of the files at \a paths (io::FileChunks) into \a directory: a dict of the
 * plan (boxes, halo), own_count, directory, the container's box_min, box_max, diagonal, input_points, and
 * whether every file was read in chunks (streamed). */
py::dict binTiles (const std::vector<std::string>& paths, double tile_size, double halo, const std::string& directory);

/** \brief codec::loadTile of a binTiles dict: (points (N, 3) float32: own, then halo; own_count). */
py::tuple loadTile (const py::dict& binned, std::uint32_t tile);

/** \brief codec::removeTileFiles of a binTiles dict. */
void removeTileFiles (const py::dict& binned);

/** \brief The container header of \a points (io::containerHeader, as ppss_tile_encode's): box_min,
 * box_max, diagonal, error_bound, halo, input_points. */
py::dict containerHeader (const PointArray& points, double error, double halo);

/** \brief codec::writeContainer of encoded tiles (encodeTile's tuples, in plan order). */
py::bytes writeContainer (const py::dict& header, const py::list& tiles);

/** \brief Registers the functions above in \a m. */
void defineTiles (py::module_& m);

} // namespace python
} // namespace pcl_ppss
