// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file cell_grid.h
 * \brief A uniform cell grid over a point set, built once and shared by every radius query on it:
 * the neighbour search of the compact kernel's projections.
 */
#pragma once

#include <pcl_ppss/common/detail/cell_hash.h>
#include <pcl_ppss/mls/neighbourhood.h>
#include <pcl_ppss/pcl_ppss_export.h>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace pcl_ppss {
namespace mls {

/** \brief Points bucketed by cubic cells of one size, cells found by an open-addressing hash.
 *
 * A query visits the cells that overlap the ball's bounding box, z then y then x, and in each cell
 * the points in their input order (a box of at most 16 cells per point is stored densely, each row
 * of cells one range; a larger one in an open-addressing hash of its occupied cells): the neighbour order is a function of the point set, the cell
 * size and the query alone (never of threads), so the projections that sum over it are repeatable
 * bit for bit. Queries are const and thread-safe.
 */
class PCL_PPSS_EXPORT CellGrid
{
public:
  CellGrid () = default;
  /** \brief Buckets \a points into cells of edge \a cell_size (> 0). Non-finite points are kept
   * but never found (no distance to them is within a radius). */
  CellGrid (const std::vector<Eigen::Vector3f>& points, double cell_size);

  /** \brief Appends to \a out (cleared first) the points within \a radius of \a x, in grid order.
   * \return the number of neighbours */
  std::size_t gather (const Eigen::Vector3d& x, double radius, Neighbourhood& out) const;

  /** \brief Indices (into the input) of the points within \a radius of \a x, in grid order. */
  void gatherIndices (const Eigen::Vector3d& x, double radius, std::vector<std::uint32_t>& out) const;

  std::size_t size () const { return positions_.size (); }
  double cellSize () const { return cell_size_; }

private:
  /** \brief A cell's range in positions_ (empty cells are not stored). */
  struct Range
  {
    std::uint32_t begin = 0, end = 0;
  };
  /** \brief An occupied cell of the hash layout. */
  struct Cell
  {
    std::uint64_t key = 0;
    Range range;
  };
  std::size_t denseIndex (std::uint64_t key) const; ///< the cell's index in starts_
  template <typename Visit>
  void visit (const Eigen::Vector3d& x, double radius, Visit&& visit_point) const;

  double cell_size_ = 1.0;
  double inverse_cell_ = 1.0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero ();
  std::vector<Eigen::Vector3f> positions_; ///< sorted by cell, input order within a cell
  std::vector<std::uint32_t> indices_;     ///< input index of each sorted position
  std::int64_t extent_[3] = {0, 0, 0};     ///< cells per axis of the box (dense layout)
  /** \brief Dense layout (boxes of at most 16 cells per point): the first sorted position of every
   * cell, x fastest, and one past the end; empty: the hash table below is used. */
  std::vector<std::uint32_t> starts_;
  /** \brief Hash layout: the occupied cells by key (pcl_ppss::detail::cellKey of the cell's x, y, z). */
  pcl_ppss::detail::CellTable<Range> table_;
  std::vector<Cell> cells_; ///< the hash's occupied cells in key order (for queries wider than the grid)
};

} // namespace mls
} // namespace pcl_ppss
