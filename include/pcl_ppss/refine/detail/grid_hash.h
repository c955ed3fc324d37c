// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file grid_hash.h
 * \brief A uniform grid hash of points for the sequential acceptance pass of the refinement
 * (Sec. 4.1, criterion 1: no accepted point closer than rho).
 * Internal to the refinement, not API: not installed.
 */
#pragma once

#include <pcl_ppss/pcl_ppss_export.h>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace pcl_ppss {
namespace refine {
namespace detail {

/** \brief Points bucketed in cubic cells of a fixed size; answers "is any point closer than r"
 * for r up to the cell size by looking at the 27 cells around the query.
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

  std::size_t size () const { return size_; }
  double cellSize () const { return cell_size_; }

private:
  struct Cell
  {
    std::int64_t x = 0, y = 0, z = 0;
    bool operator== (const Cell& o) const { return x == o.x && y == o.y && z == o.z; }
  };
  /** \brief An open-addressing slot: a cell and the newest of its points (-1: empty slot). */
  struct Slot
  {
    Cell cell;
    std::int64_t head = -1;
  };
  Cell cellOf (const Eigen::Vector3d& p) const;
  std::size_t slotOf (const Cell& c) const; ///< c's slot, or the empty one where it would go
  void grow ();

  double cell_size_;
  double inverse_cell_size_;
  std::size_t size_ = 0;
  std::size_t cells_ = 0;
  std::vector<Slot> slots_; ///< power-of-two size, at most half full
  std::size_t mask_;
  std::vector<Eigen::Vector3d> points_; ///< in insertion order
  std::vector<std::int64_t> next_;      ///< the cell's previous point, -1 at its first
};

} // namespace detail
} // namespace refine
} // namespace pcl_ppss
