// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file gather_neighbourhood.h
 * \brief The one bridge between a PCL search structure and the pure projection operator.
 */
#pragma once

#include <pcl_ppss/mls/neighbourhood.h>

#include <pcl/search/search.h>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace pcl_ppss {
namespace mls {

/** \brief Reusable buffers of one thread's radius searches (no allocation per query once warm). */
struct SearchScratch
{
  pcl::Indices indices;
  std::vector<float> squared_distances;
  std::vector<std::uint32_t> grid_indices; ///< a CellGrid's (NeighbourIndex::forEachWithin)
};

/** \brief Fill \a out with the positions of the points of \a search's cloud within \a radius of \a x,
 * in the order the search returns them (sorted by distance for PCL's kd-trees).
 * \param[in] search a search structure whose input cloud is set
 * \param[in] x the query position
 * \param[in] radius the search radius (usually MLSParameters::searchRadius())
 * \param[out] out the neighbourhood (cleared first)
 * \param[in,out] scratch the search's buffers
 * \return the number of neighbours
 */
template <typename PointT>
std::size_t
gatherNeighbourhood (const pcl::search::Search<PointT>& search, const Eigen::Vector3d& x, double radius,
                     Neighbourhood& out, SearchScratch& scratch)
{
  out.clear ();
  PointT query;
  query.x = static_cast<float> (x.x ());
  query.y = static_cast<float> (x.y ());
  query.z = static_cast<float> (x.z ());
  search.radiusSearch (query, radius, scratch.indices, scratch.squared_distances);
  const auto& cloud = *search.getInputCloud ();
  out.positions.reserve (scratch.indices.size ());
  for (const auto index : scratch.indices)
  {
    const PointT& p = cloud[index];
    out.positions.emplace_back (p.x, p.y, p.z);
  }
  return out.positions.size ();
}

} // namespace mls
} // namespace pcl_ppss
