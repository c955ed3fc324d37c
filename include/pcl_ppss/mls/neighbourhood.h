// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file neighbourhood.h
 * \brief The plain data the projection operator works on: the positions of a query's neighbours.
 */
#pragma once

#include <Eigen/Core>
#include <Eigen/StdVector>

#include <vector>

namespace pcl_ppss {
namespace mls {

/** \brief Positions of the points of P near a query point, in double precision.
 *
 * The order of the positions is part of the input: the operator sums in this order, so two calls
 * with the same positions in the same order give bit-identical results.
 */
struct Neighbourhood
{
  std::vector<Eigen::Vector3d> positions;

  std::size_t size () const { return positions.size (); }
  bool empty () const { return positions.empty (); }
  void clear () { positions.clear (); }
};

} // namespace mls
} // namespace pcl_ppss
