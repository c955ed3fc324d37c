// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file point_fields.hpp
 * \brief Reading orientation hints from, and writing surface points into, any PCL point type.
 */
#pragma once

#include <pcl_ppss/mls/mls_projection.h>

#include <pcl/point_types.h>
#include <pcl/type_traits.h>

#include <Eigen/Core>

namespace pcl_ppss {
namespace detail {

/** \brief The input normal of \a p when it has a finite non-zero one, else the direction to \a viewpoint. */
template <typename PointT>
Eigen::Vector3d
normalHintOf (const PointT& p, const Eigen::Vector3d& position, const Eigen::Vector3d& viewpoint)
{
  if constexpr (pcl::traits::has_normal_v<PointT>)
  {
    const Eigen::Vector3d n (p.normal_x, p.normal_y, p.normal_z);
    if (n.allFinite () && n.squaredNorm () > 0.0)
      return n;
  }
  return viewpoint - position;
}

/** \brief xyz, normal and curvature of \a out from a projection (the fields PointOutT has). */
template <typename PointOutT>
void
writeSurfacePoint (const mls::MLSResult& result, double curvature, PointOutT& out)
{
  out.x = static_cast<float> (result.point.x ());
  out.y = static_cast<float> (result.point.y ());
  out.z = static_cast<float> (result.point.z ());
  if constexpr (pcl::traits::has_normal_v<PointOutT>)
  {
    out.normal_x = static_cast<float> (result.geometry.normal.x ());
    out.normal_y = static_cast<float> (result.geometry.normal.y ());
    out.normal_z = static_cast<float> (result.geometry.normal.z ());
  }
  if constexpr (pcl::traits::has_curvature_v<PointOutT>)
    out.curvature = static_cast<float> (curvature);
}

} // namespace detail
} // namespace pcl_ppss
