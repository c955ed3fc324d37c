// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file attribute_fields.h
 * \brief The tools' reading of a cloud's colour (rgb or rgba) and intensity fields, for the attribute
 * measures of ppss_error.
 */
#pragma once

#include <pcl_ppss/eval/attribute_psnr.h>

#include <pcl/PCLPointCloud2.h>

namespace pcl_ppss {
namespace tools {

/** \brief The attributes a cloud carries, at its finite points. */
struct CloudAttributes
{
  bool has_color = false;
  bool has_intensity = false;
  eval::AttributedPoints color;     ///< channels Y (BT.709), R, G, B (eval::lumaAndRgb)
  eval::AttributedPoints intensity; ///< one channel
};

/** \brief The rgb/rgba and intensity fields of \a blob (as loadCloud read it, its blob_out), at its
 * points with finite x, y, z (any numeric coordinate type; rgb packed in 4 bytes, as PCL writes it). */
CloudAttributes attributesOf (const pcl::PCLPointCloud2& blob);

} // namespace tools
} // namespace pcl_ppss
