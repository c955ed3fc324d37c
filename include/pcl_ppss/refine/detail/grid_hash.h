// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file grid_hash.h
 * \brief A uniform grid hash of points for the sequential acceptance pass of the refinement
 * (Sec. 4.1, criterion 1: no accepted point closer than rho).
 * Internal to the refinement, not API: not installed.
 */
#pragma once

#include <pcl_ppss/common/detail/cell_hash.h>
#include <pcl_ppss/pcl_ppss_export.h>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace pcl_ppss {
namespace refine {
namespace detail {

/** \brief Points bucketed in cubic cells of twice a fixed radius; answers "is any point closer than r"
 * for r up to that radius by looking at the 8 cells nearest the query (the shared
 * pcl_ppss::detail::CellChains).
 *
 * Only membership is ever asked, never an iteration order, so the hash table's order cannot leak
 * into any result.
 */
class PCL_PPSS_EXPORT PointGridHash
{
public:
  /** \param[in] cell_size edge of a cell (> 0): the largest radius anyCloserThan() answers for */
  explicit PointGridHash (double cell_size);

  void insert (const Eigen::Vector3d& p);

  /** \brief True when a stored point q has |q - x| < radius. Requires radius <= cell size. */
  bool anyCloserThan (const Eigen::Vector3d& x, double radius) const;

  std::size_t size () const { return points_.size (); }
  double cellSize () const { return cell_size_; }

private:
  /** \brief The key of the cell holding \a p (pcl_ppss::detail::cellKey: cells 2^21 apart share one,
   * which only lengthens a chain; no point so far away is within a query's radius). */
  std::uint64_t keyOf (const Eigen::Vector3d& p) const;

  double cell_size_;
  double inverse_cell_size_;
  pcl_ppss::detail::CellChains cells_;  ///< the points of each cell, by index into points_
  std::vector<Eigen::Vector3d> points_; ///< in insertion order
};

} // namespace detail
} // namespace refine
} // namespace pcl_ppss
