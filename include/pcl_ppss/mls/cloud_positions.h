// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file cloud_positions.h
 * \brief A PCL cloud's coordinates as the float positions a CellGrid is built from.
 *
 * The grids differ in their non-finite points, and each keeps what it had: base selection's (whose
 * indices must be R's), coverage's, the encoder's reference grid and NeighbourIndex's take
 * positionsOf, which keeps them (a CellGrid never finds them); MLSSurface's grid, which returns only
 * positions, takes finitePositionsOf.
 */
#pragma once

#include <pcl/common/point_tests.h>
#include <pcl/point_cloud.h>

#include <Eigen/Core>

#include <vector>

namespace pcl_ppss {
namespace mls {

/** \brief The x, y, z of every point of \a cloud, in order: index k is the cloud's point k, so a
 * CellGrid's gatherIndices indexes the cloud. Non-finite points are kept (a CellGrid keeps them but
 * never finds them). */
template <typename PointT>
std::vector<Eigen::Vector3f>
positionsOf (const pcl::PointCloud<PointT>& cloud)
{
  std::vector<Eigen::Vector3f> positions;
  positions.reserve (cloud.size ());
  for (const auto& p : cloud)
    positions.emplace_back (p.x, p.y, p.z);
  return positions;
}

/** \brief The x, y, z of the finite points of \a cloud (pcl::isFinite), in order: the indices are not
 * the cloud's once a point is dropped. */
template <typename PointT>
std::vector<Eigen::Vector3f>
finitePositionsOf (const pcl::PointCloud<PointT>& cloud)
{
  std::vector<Eigen::Vector3f> positions;
  positions.reserve (cloud.size ());
  for (const auto& p : cloud)
    if (pcl::isFinite (p))
      positions.emplace_back (p.x, p.y, p.z);
  return positions;
}

} // namespace mls
} // namespace pcl_ppss
