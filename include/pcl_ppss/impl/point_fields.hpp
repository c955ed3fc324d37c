// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file point_fields.hpp
 * \brief Reading orientation hints from, and writing surface points and attributes into, any PCL
 * point type.
 */
#pragma once

#include <pcl_ppss/mls/mls_projection.h>

#include <pcl/point_types.h>
#include <pcl/type_traits.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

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

/** \brief The attribute channels of PointT that live on the surface: r, g, b for a colour (rgb or
 * rgba; alpha is not interpolated), then one for an intensity. */
template <typename PointT>
constexpr std::size_t
attributeChannels ()
{
  return (pcl::traits::has_color_v<PointT> ? 3 : 0) + (pcl::traits::has_intensity_v<PointT> ? 1 : 0);
}

/** \brief \a p's attribute channels (attributeChannels<PointT> () of them) into \a a. */
template <typename PointT>
void
readAttributes (const PointT& p, float* a)
{
  if constexpr (pcl::traits::has_color_v<PointT>)
  {
    *a++ = static_cast<float> (p.r);
    *a++ = static_cast<float> (p.g);
    *a++ = static_cast<float> (p.b);
  }
  if constexpr (pcl::traits::has_intensity_v<PointT>)
    *a = p.intensity;
}

/** \brief An 8-bit colour channel from an interpolated value: rounded, within [0, 255]. */
inline std::uint8_t
colorChannel (float v)
{
  return static_cast<std::uint8_t> (std::clamp (std::lround (v), 0l, 255l));
}

/** \brief \a a (attributeChannels<PointT> () values) into \a p's attribute fields. */
template <typename PointT>
void
writeAttributes (const float* a, PointT& p)
{
  if constexpr (pcl::traits::has_color_v<PointT>)
  {
    p.r = colorChannel (*a++);
    p.g = colorChannel (*a++);
    p.b = colorChannel (*a++);
  }
  if constexpr (pcl::traits::has_intensity_v<PointT>)
    p.intensity = *a;
}

} // namespace detail
} // namespace pcl_ppss
