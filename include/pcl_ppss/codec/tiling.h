// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file tiling.h
 * \brief Cutting a cloud into tiles for a tiled container (docs/FORMAT.md, "Tiled container"): boxes
 * in x and y, either a grid of a fixed size or a median split to a point budget; each tile's points
 * with a halo of its neighbours' (so that its surface continues past its border); and the rule that
 * gives every place of the plane exactly one owning tile, so that decoded neighbouring tiles neither
 * gap nor overlap at their seam.
 */
#pragma once

#include <pcl_ppss/pcl_ppss_export.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace codec {

/** \brief A tile's box in x and y: [min, max) on each axis. */
struct TileBox
{
  Eigen::Vector2d min = Eigen::Vector2d::Zero ();
  Eigen::Vector2d max = Eigen::Vector2d::Zero ();

  /** \brief Distance in x and y from (x, y) to the box (0 inside). */
  double distance (double x, double y) const;
};

/** \brief How a cloud is cut: by a fixed size, or by a budget of points per tile (one of the two). */
struct TilingOptions
{
  double tile_size = 0.0;      ///< > 0: square cells of this side in x and y, from the cloud's box corner
  std::size_t tile_points = 0; ///< > 0: median splits (of the longer side) until no tile holds more
  /** \brief Width of every tile's halo, in x and y; 0: defaultHalo (from the fullest tile's spacing). */
  double halo = 0.0;
};

/** \brief A default halo, in units of the point spacing: 2.5 rho_0 (rho_0 = 3.2 spacings), half the
 * support of the first level's fits. Measured (tests/codec/test_tiles.cpp, the seam test): seams keep
 * the interior's density, coverage and accuracy from 6 spacings on, and open below 1; the halo's
 * points cost bits (docs/DESIGN.md 5.2), so this keeps a margin and no more. */
constexpr double halo_over_spacing = 8.0;
/** \brief The refine region of a tile's stream (EncoderOptions::refine_region): its own box, widened
 * at each step by this x the step's rho. The fine levels, which hold most of the points, stop at the
 * margin; the base set keeps only its points within this x rho_0 (where the first step adds points),
 * so that no point of the stream lies farther; the halo's points beyond are R only, for the fits.
 * About the width of the next step's fits: h_{i+1} = h_i / 2 = 1.4 rho_i with the default schedule
 * (h_0 = 2 base spacings, rho_0 = 3.2 spacings of R: 1.38 on the horse, 1.40 on the LiDAR tile), so
 * that step i's points reach one such width past the box. The seam test holds down to 1. */
constexpr double region_margin_over_rho = 1.5;

/** \brief The tiles of a cloud: their boxes (tiles without points left out), in order of their lower
 * corner (y, then x), with each tile's neighbours (the tiles whose boxes lie within 2 halo of it). */
struct TilePlan
{
  std::vector<TileBox> boxes;
  std::vector<std::vector<std::uint32_t>> neighbours;
  double halo = 0.0;
};

/** \brief The plan of \a cloud (finite points); false (\a error set) on an empty cloud or options that
 * are not exactly one of the two. */
PCL_PPSS_EXPORT bool planTiles (const pcl::PointCloud<pcl::PointXYZ>& cloud, const TilingOptions& options,
                                TilePlan& plan, std::string& error);

/** \brief A grid of square cells of side \a size from \a origin, \a columns x \a rows of them. */
struct TileGrid
{
  Eigen::Vector2d origin = Eigen::Vector2d::Zero ();
  double size = 1.0;
  std::uint64_t columns = 1, rows = 1;

  /** \brief The cell of (x, y) (row x columns + column), clamped to the grid. */
  std::uint64_t cellOf (double x, double y) const;
  /** \brief The box of cell \a c. */
  TileBox boxOf (std::uint64_t c) const;
};

/** \brief The grid of side \a size over the box [\a min, \a max]; false (\a error set) beyond 10^7 cells. */
PCL_PPSS_EXPORT bool tileGrid (const Eigen::Vector2d& min, const Eigen::Vector2d& max, double size, TileGrid& grid,
                               std::string& error);

/** \brief The default halo: halo_over_spacing x the spacing (mls::estimatePointSpacing) of the own points
 * of the tile that has the most (the first of them on a tie); \a fullest is that tile's points. */
PCL_PPSS_EXPORT double defaultHalo (const pcl::PointCloud<pcl::PointXYZ>& fullest);

/** \brief Fills plan.neighbours from its boxes and halo (planTiles does; a reader of a container's
 * index too, and gets the same lists). */
PCL_PPSS_EXPORT void linkNeighbours (TilePlan& plan);

/** \brief The tile that owns (x, y): the nearest box (0 inside it), ties to the lower index; among
 * tile \a t and its neighbours, which contain the owner of every place within the halo of t's box.
 * The same answer from every tile that asks (the decoders of neighbouring tiles agree). */
PCL_PPSS_EXPORT std::uint32_t ownerOf (const TilePlan& plan, std::uint32_t t, double x, double y);

/** \brief Whether tile \a t owns a place of the closed box [\a lo, \a hi] (in x and y) within its halo,
 * that is, whether a decoded point of its stream may belong to the cloud there. Exact where a box of
 * t or of its neighbours holds the place (the lowest index of those that hold it owns it); true where
 * none does (ownership by distance, outside the plan's boxes). A region reader reads only these tiles. */
PCL_PPSS_EXPORT bool ownsPartOf (const TilePlan& plan, std::uint32_t t, const Eigen::Vector2d& lo,
                                 const Eigen::Vector2d& hi);

/** \brief For every tile, the indices of \a cloud's points in its box (its own, \a own) and then those
 * within the halo of it (sorted indices each). */
PCL_PPSS_EXPORT void tileMembers (const pcl::PointCloud<pcl::PointXYZ>& cloud, const TilePlan& plan,
                                  std::vector<std::vector<std::uint32_t>>& own,
                                  std::vector<std::vector<std::uint32_t>>& halo);

} // namespace codec
} // namespace pcl_ppss
