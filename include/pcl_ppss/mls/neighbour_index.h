// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file neighbour_index.h
 * \brief The neighbour search of one point set for its projections and the base sampler's searches: a
 * CellGrid for the compact kernel, PCL's kd-tree for the Gaussian (whose format-1 streams were coded
 * in the kd-tree's order).
 */
#pragma once

#include <pcl_ppss/mls/cell_grid.h>
#include <pcl_ppss/mls/cloud_positions.h>
#include <pcl_ppss/mls/gather_neighbourhood.h>
#include <pcl_ppss/mls/mls_parameters.h>

#include <pcl/point_cloud.h>
#include <pcl/search/kdtree.h>

#include <memory>
#include <vector>

namespace pcl_ppss {
namespace mls {

/** \brief Built once per point set, queried by every projection on it (const, thread-safe). */
template <typename PointT>
class NeighbourIndex
{
public:
  /** \brief Indexes \a cloud (finite points) for queries of radius about \a typical_radius.
   * \param[in] cloud the points
   * \param[in] kernel selects the structure (see the file comment)
   * \param[in] typical_radius the grid's cell size (the usual query radius) */
  NeighbourIndex (const typename pcl::PointCloud<PointT>::ConstPtr& cloud, WeightKernel kernel, double typical_radius)
  {
    if (kernel == WeightKernel::Compact)
      grid_ = std::make_unique<CellGrid> (positionsOf (*cloud), typical_radius); // non-finite: kept, never found
    else
    {
      cloud_ = cloud;
      tree_ = std::make_unique<pcl::search::KdTree<PointT>> (false); // unsorted: one order, no sort cost
      tree_->setInputCloud (cloud);
    }
  }

  /** \brief The points within \a radius of \a x into \a out (cleared first). */
  std::size_t gather (const Eigen::Vector3d& x, double radius, Neighbourhood& out, SearchScratch& scratch) const
  {
    if (grid_)
      return grid_->gather (x, radius, out);
    return gatherNeighbourhood (*tree_, x, radius, out, scratch);
  }

  /** \brief visit(index into the cloud) for every point with |p - x| <= \a radius, in double from the
   * float coordinates (the kd-tree's float search is inflated slightly so that it cannot miss a
   * boundary point; the grid's test is that one already), in the structure's order. */
  template <typename Visit>
  void forEachWithin (const Eigen::Vector3d& x, double radius, SearchScratch& scratch, Visit&& visit) const
  {
    if (grid_)
    {
      grid_->gatherIndices (x, radius, scratch.grid_indices);
      for (const auto k : scratch.grid_indices)
        visit (static_cast<std::size_t> (k));
      return;
    }
    PointT query;
    query.x = static_cast<float> (x.x ());
    query.y = static_cast<float> (x.y ());
    query.z = static_cast<float> (x.z ());
    tree_->radiusSearch (query, radius * (1.0 + 1e-4), scratch.indices, scratch.squared_distances);
    for (const auto index : scratch.indices)
    {
      const PointT& p = (*cloud_)[index];
      if ((Eigen::Vector3d (p.x, p.y, p.z) - x).squaredNorm () <= radius * radius)
        visit (static_cast<std::size_t> (index));
    }
  }

private:
  typename pcl::PointCloud<PointT>::ConstPtr cloud_; ///< the kd-tree's (forEachWithin's distance test)
  std::unique_ptr<CellGrid> grid_;
  std::unique_ptr<pcl::search::KdTree<PointT>> tree_;
};

} // namespace mls
} // namespace pcl_ppss
