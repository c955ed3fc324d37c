// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file attribute_psnr.h
 * \brief Attribute error in the way MPEG's point-cloud tests measure it: each point's attribute
 * against its nearest neighbour's in the other cloud, both ways, the worse of the two, as a PSNR.
 */
#pragma once

#include <pcl_ppss/codec/color_transform.h>
#include <pcl_ppss/pcl_ppss_export.h>

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace pcl_ppss {
namespace eval {

/** \brief Points with attribute channels: positions, and \c channels values per point, point by point. */
struct AttributedPoints
{
  std::vector<Eigen::Vector3d> positions;
  std::size_t channels = 0;
  std::vector<double> values; ///< positions.size () x channels
};

/** \brief Per-channel PSNR in dB, 10 log10 (peak^2 / MSE); +infinity where the MSE is 0. */
struct ChannelPsnr
{
  std::vector<double> symmetric;         ///< min of the two directions (the worse one)
  std::vector<double> test_to_reference; ///< each test point against its nearest reference point
  std::vector<double> reference_to_test; ///< each reference point against its nearest test point
};

/** \brief The symmetric attribute PSNR of \a test against \a reference, channel by channel.
 *
 * For each test point the squared attribute difference to its nearest reference point (by position;
 * PCL's FLANN kd-tree, ties broken as FLANN does, deterministically), averaged over the test points:
 * one MSE per channel; the same from the reference to the test; PSNR from each and the smaller of the
 * two. Both sets need at least one point and the same channels; otherwise the result is empty.
 * \param[in] peak the channel's largest value: 255 for 8-bit colour */
PCL_PPSS_EXPORT ChannelPsnr attributePsnr (const AttributedPoints& test, const AttributedPoints& reference,
                                           double peak);

/** \brief BT.709 luma of an 8-bit colour (codec::luma709). */
using codec::luma709;

/** \brief Channels Y (BT.709), R, G, B from rows of r, g, b: the colour PSNR's four channels. */
PCL_PPSS_EXPORT AttributedPoints lumaAndRgb (const std::vector<Eigen::Vector3d>& positions,
                                             const std::vector<Eigen::Vector3f>& rgb);

} // namespace eval
} // namespace pcl_ppss
