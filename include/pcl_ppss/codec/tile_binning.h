// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file tile_binning.h
 * \brief Tiles out of core: a cloud read in chunks (three passes) is binned into one scratch file of
 * its own points per grid tile, and a tile's points with its halo are read back from its file and its
 * neighbours'. Memory is bounded by a tile and its neighbours, not by the cloud. The tiles, their
 * points and their order are those of planTiles and tileMembers on the whole cloud in memory, so the
 * container is the same byte for byte.
 */
#pragma once

#include <pcl_ppss/codec/tiling.h>
#include <pcl_ppss/common/progress.h>
#include <pcl_ppss/pcl_ppss_export.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace codec {

/** \brief A cloud's points in chunks, in the same order on every pass. */
class PointChunks
{
public:
  virtual ~PointChunks () = default;
  /** \brief Back to the first point; false (\a error set) when that fails. */
  virtual bool rewind (std::string& error) = 0;
  /** \brief The next chunk of finite points into \a chunk (replaced); false at the end (\a chunk
   * empty, \a error empty) or on a read error (\a error set). */
  virtual bool next (pcl::PointCloud<pcl::PointXYZ>& chunk, std::string& error) = 0;
};

/** \brief The scratch files of a binned cloud, and what the container's header needs. */
struct BinnedTiles
{
  TilePlan plan;
  std::string directory;                ///< tile_NNNNNN.bin: u64 input index, 3 f32 x y z per own point
  std::vector<std::uint64_t> own_count; ///< own points of every tile
  Eigen::Vector3d box_min = Eigen::Vector3d::Zero (), box_max = Eigen::Vector3d::Zero ();
  std::uint64_t points = 0;
};

/** \brief Bins \a source into square tiles of side \a tile_size (as planTiles with
 * TilingOptions::tile_size) in \a directory (which must exist); \a halo 0 derives it as planTiles
 * does. \a progress gets (pass, 3). False (\a error set) on a read or write error, an empty cloud
 * or too many cells. */
PCL_PPSS_EXPORT bool binTiles (PointChunks& source, double tile_size, double halo, const std::string& directory,
                               BinnedTiles& binned, std::string& error, const ProgressCallback& progress = {});

/** \brief Tile \a t's own points (in input order), then its halo's (in input order: as tileMembers),
 * read from the scratch files of it and its neighbours. */
PCL_PPSS_EXPORT bool loadTile (const BinnedTiles& binned, std::uint32_t t, pcl::PointCloud<pcl::PointXYZ>& points,
                               std::size_t& own_count, std::string& error);

/** \brief Removes the scratch files of \a binned (not the directory). */
PCL_PPSS_EXPORT void removeTileFiles (const BinnedTiles& binned);

} // namespace codec
} // namespace pcl_ppss
