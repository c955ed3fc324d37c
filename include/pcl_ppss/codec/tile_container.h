// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file tile_container.h
 * \brief The tiled container (.ppsst, docs/FORMAT.md "Tiled container"): a header; a directory of the
 * tiles' boxes; one entry per tile with its own points' z range, its stream's byte range, and per level
 * the points it owns and the byte length of the stream prefix that holds that level; then every tile's
 * .ppss stream. Each tile is encoded with its halo (codec/tiling.h) and decodes to the points it owns,
 * so a reader fetches only the directory, and the entries, tiles and levels that a region or a view
 * needs (codec/container_reader.h).
 */
#pragma once

#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/codec/tiling.h>
#include <pcl_ppss/pcl_ppss_export.h>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace codec {

/** \brief The container's format version that writeContainer writes by default (3: a directory, then
 * per-tile entries, as varints); it also writes version 2 (the same fields at fixed widths), and
 * readers also read version 1 (one index of whole entries). */
constexpr std::uint16_t container_version = 3;
/** \brief How many times encodeTile halves the base scale of a tile the codec refuses. */
constexpr int tile_finer_base_steps = 4;
/** \brief Bytes of the container's header, CRC included. */
constexpr std::size_t container_header_bytes = 104;

/** \brief One level of a tile: what a decoder of the prefix [0, prefix_bytes) of its stream keeps. */
struct TileLevel
{
  std::uint64_t prefix_bytes = 0; ///< the stream's bytes up to and with this level's chunks
  std::uint64_t points = 0;       ///< the tile's own points of P_level (decoded, cumulative)
  double spacing = 0.0;           ///< about the points' spacing at this level (1.6 rho_0, then 0.8 rho_k)
};

/** \brief A tile of the index. */
struct TileEntry
{
  TileBox box;
  double z_min = 0.0, z_max = 0.0; ///< of its own input points
  std::uint64_t input_points = 0;  ///< its own input points (not its halo's)
  std::uint64_t halo_points = 0;
  std::uint64_t offset = 0; ///< of its stream, from the container's first byte
  std::uint64_t size = 0;   ///< of its stream
  std::vector<TileLevel> levels;
  /** \brief Whether the fields past the box are read (versions 2 and 3 read an entry only when it is
   * needed; version 1 reads all at once). */
  bool loaded = false;
};

/** \brief The header and the index of a container. */
struct ContainerIndex
{
  std::uint16_t version = container_version; ///< read: the container's; written: the one to write
  double error_bound = 0.0; ///< e: every tile's displacements within e D (D: the whole cloud's diagonal)
  double diagonal = 0.0;
  double halo = 0.0;
  Eigen::Vector3d box_min = Eigen::Vector3d::Zero (), box_max = Eigen::Vector3d::Zero ();
  std::uint64_t input_points = 0;
  std::vector<TileEntry> tiles;
  /** \brief Of the index (version 1) or of the directory (versions 2, 3), with its CRC (from the header). */
  std::uint64_t index_bytes = 0;
  std::uint32_t tile_count = 0; ///< tiles the header announces (tiles is filled by the index or directory)
  /** \brief Versions 2 and 3: where every tile's entry starts, from the container's first byte; one more
   * for the end of the last. */
  std::vector<std::uint64_t> entry_offsets;

  /** \brief The plan the tiles were cut by (boxes, halo and neighbours), for ownerOf. */
  TilePlan plan () const;
};

/** \brief What the container's header records of the whole cloud, gathered chunk by chunk (binTiles'
 * first pass) or from the cloud at once: the box of its points (their float coordinates' min and
 * max, as pcl::getMinMax3D) and their count. A non-finite point is counted but does not widen the box. */
struct PCL_PPSS_EXPORT CloudExtent
{
  Eigen::Vector3f min = Eigen::Vector3f::Constant (std::numeric_limits<float>::max ());
  Eigen::Vector3f max = Eigen::Vector3f::Constant (std::numeric_limits<float>::lowest ());
  std::uint64_t points = 0;

  /** \brief Widens the box by the points of \a chunk and counts them. */
  void add (const pcl::PointCloud<pcl::PointXYZ>& chunk);
};

/** \brief Sets \a header's box_min, box_max, input_points, and diagonal (the box's), from a box and a
 * count (of a cloud binned out of core: BinnedTiles). */
PCL_PPSS_EXPORT void setExtent (ContainerIndex& header, const Eigen::Vector3d& box_min, const Eigen::Vector3d& box_max,
                                std::uint64_t input_points);

/** \brief setExtent of the box and count of \a extent (a zero box when it holds no finite point). */
PCL_PPSS_EXPORT void setExtent (ContainerIndex& header, const CloudExtent& extent);

/** \brief A tile encoded: its entry (offset not yet set) and its stream. */
struct EncodedTile
{
  TileEntry entry;
  std::vector<std::uint8_t> stream;
};

/** \brief Encodes tile \a t of \a plan: its own points \a own and its halo \a halo (indices into
 * \a cloud) as one stream, \a options.error_bound taken relative to \a diagonal (the whole cloud's).
 * A tile too small for the default base set to give the levels a width (its base set of fewer than 9
 * points) is coded at a finer base scale (EncoderOptions::base_scale halved, up to
 * tile_finer_base_steps times), so that a small tile does not fail the container. False (\a error
 * set, naming the tile and its points) when the codec still fails, or \a diagonal is not > 0. */
PCL_PPSS_EXPORT bool encodeTile (const pcl::PointCloud<pcl::PointXYZ>& cloud, const TilePlan& plan, std::uint32_t t,
                                 const std::vector<std::uint32_t>& own, const std::vector<std::uint32_t>& halo,
                                 double diagonal, const EncoderOptions& options, EncodedTile& tile, std::string& error);

/** \brief encodeTile of a tile whose \a points are its own \a own_count points, then its halo's (as
 * loadTile reads them, or a scheduler's worker receives them). */
PCL_PPSS_EXPORT bool encodeTile (const pcl::PointCloud<pcl::PointXYZ>& points, std::size_t own_count,
                                 const TilePlan& plan, std::uint32_t t, double diagonal, const EncoderOptions& options,
                                 EncodedTile& tile, std::string& error);

/** \brief The container of \a tiles (in plan order): header, index, streams, in format version
 * header.version (2 or 3; container_version unless set). Throws std::invalid_argument for another
 * version, and (version 3) for a tile whose level table shrinks from one level to the next or names
 * bytes beyond its stream. */
PCL_PPSS_EXPORT std::vector<std::uint8_t> writeContainer (const ContainerIndex& header,
                                                          const std::vector<EncodedTile>& tiles);

/** \brief The header at \a data (container_header_bytes) into \a index: version, tile count and the
 * bytes of the index (version 1) or directory (versions 2, 3) that follows; false (\a error set) when it is
 * not a container header, is corrupt or of a version this build does not read. */
PCL_PPSS_EXPORT bool readContainerHeader (const std::uint8_t* data, std::size_t size, ContainerIndex& index,
                                          std::string& error);

/** \brief Version 1: the index that follows the header (its index_bytes bytes at \a data), every entry
 * whole, into \a index; false (\a error set) when it is corrupt or does not fit a container of
 * \a container_size bytes. */
PCL_PPSS_EXPORT bool readContainerIndex (const std::uint8_t* data, std::size_t size, std::size_t container_size,
                                         ContainerIndex& index, std::string& error);

/** \brief Versions 2 and 3: the directory that follows the header (its index_bytes bytes at \a data):
 * every tile's box (and, version 2, level count), and where its entry lies (index.entry_offsets); false (\a error set)
 * when it is corrupt or its entries do not fit a container of \a container_size bytes. */
PCL_PPSS_EXPORT bool readContainerDirectory (const std::uint8_t* data, std::size_t size, std::size_t container_size,
                                             ContainerIndex& index, std::string& error);

/** \brief Versions 2 and 3: tile \a t's entry (the bytes [entry_offsets[t], entry_offsets[t + 1]) at \a data)
 * into index.tiles[t]; false (\a error set) when it is corrupt or names bytes beyond the container. */
PCL_PPSS_EXPORT bool readTileEntry (const std::uint8_t* data, std::size_t size, std::size_t container_size,
                                    std::uint32_t t, ContainerIndex& index, std::string& error);

/** \brief Whether what a decoder or describeStream read of tile \a t's stream (\a s, asked for levels
 * 0..\a level) is what its entry \a e names: the levels complete (not cut short: a corrupt chunk length
 * or a forged prefix size reads as a cut), and every level's prefix bytes those of the entry. False
 * (\a error set, naming the tile and the level) otherwise. */
PCL_PPSS_EXPORT bool matchesEntry (const TileEntry& e, std::uint32_t t, std::size_t level, const CodecStatistics& s,
                                   std::string& error);

/** \brief The points of a decoded tile stream (\a hierarchy, P_level of tile \a t) that the tile owns. */
PCL_PPSS_EXPORT std::vector<std::uint32_t> ownedPoints (const TilePlan& plan, std::uint32_t t,
                                                        const refine::Hierarchy& hierarchy, std::size_t count);

} // namespace codec
} // namespace pcl_ppss
