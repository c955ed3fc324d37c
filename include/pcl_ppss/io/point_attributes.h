// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file point_attributes.h
 * \brief The attribute writer: a cloud's colour or intensity rows (refine::AttributeTable: r, g, b in
 * 0..255, or one intensity) into a PCL point type's fields, as PPSSCodec writes decoded attributes
 * (impl/point_fields.hpp): colour channels rounded and clamped to 8 bits, alpha left at PCL's 255.
 * For the encoders' inputs (ppss_encode, the Python module's encode) and the decoders' outputs.
 */
#pragma once

#include <pcl_ppss/impl/point_fields.hpp>
#include <pcl_ppss/refine/level_attributes.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <cstdint>

namespace pcl_ppss {
namespace io {

/** \brief An 8-bit colour channel from an attribute value (decoded or interpolated): rounded, within
 * [0, 255]. */
inline std::uint8_t
colorChannel (float value)
{
  return detail::colorChannel (value);
}

/** \brief The r, g, b of \a rgb (three attribute values) packed as PCL's rgb field holds them:
 * 0x00RRGGBB, each channel colorChannel's. */
inline std::uint32_t
packedColor (const float* rgb)
{
  return (std::uint32_t{colorChannel (rgb[0])} << 16) | (std::uint32_t{colorChannel (rgb[1])} << 8) |
         std::uint32_t{colorChannel (rgb[2])};
}

/** \brief The points of \a xyz with row i of \a rows in point i's attribute fields (PointT's r, g, b
 * or intensity: detail::attributeChannels<PointT> () values a row), as wide and high as \a xyz (an
 * organized frame stays organized).
 * \pre rows.size () >= xyz.size () and rows.channels == detail::attributeChannels<PointT> () */
template <typename PointT>
pcl::PointCloud<PointT>
withAttributes (const pcl::PointCloud<pcl::PointXYZ>& xyz, const refine::AttributeTable& rows)
{
  pcl::PointCloud<PointT> out;
  out.resize (xyz.size ());
  for (std::size_t i = 0; i < xyz.size (); ++i)
  {
    out[i].getVector3fMap () = xyz[i].getVector3fMap ();
    detail::writeAttributes (rows.row (i), out[i]);
  }
  out.width = xyz.width;
  out.height = xyz.height;
  return out;
}

} // namespace io
} // namespace pcl_ppss
