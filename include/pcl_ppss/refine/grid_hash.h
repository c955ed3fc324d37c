// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file grid_hash.h
 * \brief A uniform grid hash of points for the sequential acceptance pass of the refinement
 * (Sec. 4.1, criterion 1: no accepted point closer than rho).
 */
#pragma once

#include <pcl_ppss/pcl_ppss_export.h>

#include <Eigen/Core>

#include <cstdint>
#include <unordered_map>
#include <vector>

namespace pcl_ppss {
namespace refine {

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
    std::int64_t x, y, z;
    bool operator== (const Cell& o) const { return x == o.x && y == o.y && z == o.z; }
  };
  struct CellHash
  {
    std::size_t operator() (const Cell& c) const;
  };
  Cell cellOf (const Eigen::Vector3d& p) const;

  double cell_size_;
  double inverse_cell_size_;
  std::size_t size_ = 0;
  std::unordered_map<Cell, std::vector<Eigen::Vector3d>, CellHash> cells_;
};

} // namespace refine
} // namespace pcl_ppss
