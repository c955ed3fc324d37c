// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file stream_common.h
 * \brief What the stream's encoder and decoder share (codec/stream_codec.h): the refinement both run, the
 * decoded base set's cloud, the move to and from the box's corner (format 3 and later), the
 * statistics' header share and rates.
 * Internal to the codec, not API: not installed.
 */
#pragma once

#include <pcl_ppss/codec/base_set_coder.h>
#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/codec/stream_header.h>
#include <pcl_ppss/refine/hierarchy.h>
#include <pcl_ppss/refine/refinement.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pcl_ppss {
namespace codec {
namespace detail {

/** \brief Fills the rates of \a statistics from its byte and point counts. */
void finishRates (CodecStatistics& statistics);

/** \brief The refinement both sides run: same schedule, fits and final pass; only the hook and the
 * reference differ. */
refine::RefinementSettings refinementSettingsOf (const StreamHeader& header, std::size_t levels, unsigned int threads);

/** \brief The decoded base set: the cells' grid points, in Morton order. */
pcl::PointCloud<pcl::PointXYZ>::Ptr cellsToCloud (const std::vector<std::uint64_t>& codes,
                                                  const QuantizationGrid& grid);

/** \brief \a cloud moved by -\a origin (float: exact for points near the origin's own floats). */
pcl::PointCloud<pcl::PointXYZ>::Ptr shiftedCloud (const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                                  const Eigen::Vector3d& origin);

/** \brief Format 3 works relative to the box's corner, so that a cloud at UTM-like coordinates is coded
 * exactly as the same cloud at the origin (float levels there would be rounded to the offset's float
 * step at every level); its points are moved back once, at the end. */
void moveBack (refine::Hierarchy& hierarchy, const Eigen::Vector3d& origin);

/** \brief The header's share of the statistics (sizes and rates come later). */
void describeHeader (const StreamHeader& header, CodecStatistics& statistics);

/** \brief The direction each base normal should agree with: towards the cloud's sensor origin (zero),
 * as PPSSRefiner takes it for points without normals. */
std::vector<Eigen::Vector3f> viewpointHints (const pcl::PointCloud<pcl::PointXYZ>& base);

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
