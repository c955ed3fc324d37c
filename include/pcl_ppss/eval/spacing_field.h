// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file spacing_field.h
 * \brief How the point spacing of a cloud varies over space: the measure behind adaptive refinement's
 * targets (density near a viewpoint against far from it, no seam between neighbouring regions).
 */
#pragma once

#include <pcl_ppss/pcl_ppss_export.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace pcl_ppss {
namespace eval {

/** \brief Neighbours whose distance measures a point's local spacing. */
constexpr int spacing_neighbours = 8;

/** \brief One occupied cell of a regular grid. */
struct SpacingCell
{
  Eigen::Vector3i key = Eigen::Vector3i::Zero ();      ///< integer cell coordinates
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero (); ///< of the cell's points
  std::size_t points = 0;                              ///< interior points (those that measured the spacing)
  /** \brief Median over the cell's interior points of sqrt(pi r^2 / k), r the distance to the k-th
   * nearest neighbour (any cell), k = spacing_neighbours: the side of the square each point covers.
   * Points on the cloud's border (their k neighbours' centroid farther than r / 4 from them) are left
   * out: their r is too large. */
  double spacing = 0.0;
};

/** \brief The spacing of a cloud cell by cell. */
struct SpacingField
{
  double cell_size = 0.0;
  std::vector<SpacingCell> cells; ///< cells with at least min_points points, in key order
  /** \brief Largest spacing ratio (>= 1) between two cells that touch (26-neighbourhood): a seam
   * between a region and one refined k levels further shows as about 2^k. */
  double max_neighbour_ratio = 1.0;
  Eigen::Vector3d worst_place = Eigen::Vector3d::Zero (); ///< midpoint of the two cells' centroids
};

/** \brief Measures \a cloud's spacing on a grid of cells of \a cell_size (finite points only; cells
 * with fewer than \a min_points interior points are left out). Deterministic. */
PCL_PPSS_EXPORT SpacingField measureSpacingField (const pcl::PointCloud<pcl::PointXYZ>& cloud, double cell_size,
                                                  std::size_t min_points = 8);

/** \brief Median spacings of the \a fraction of cells nearest to \a eye and of the \a fraction farthest
 * from it (both 0 without cells). */
struct NearFarSpacing
{
  double near = 0.0;
  double far = 0.0;
};
PCL_PPSS_EXPORT NearFarSpacing nearFarSpacing (const SpacingField& field, const Eigen::Vector3d& eye,
                                               double fraction = 0.1);

/** \brief Density ratio near \a eye against far from it: (s_far / s_near)^2 of nearFarSpacing. */
PCL_PPSS_EXPORT double nearFarDensityRatio (const SpacingField& field, const Eigen::Vector3d& eye,
                                            double fraction = 0.1);

} // namespace eval
} // namespace pcl_ppss
