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
#include <pcl_ppss/codec/displacement_coder.h>
#include <pcl_ppss/codec/displacement_predictor.h>
#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/codec/stream_header.h>
#include <pcl_ppss/refine/hierarchy.h>
#include <pcl_ppss/refine/refinement.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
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

/** \brief Empty when \a cloud (R, called \a what in the message) holds at least 16 points, all finite,
 * else why not, with \a remedy after the non-finite one: the encoder's and the PCL classes' check of R. */
std::string checkReferencePoints (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud, const std::string& what,
                                  const std::string& remedy = std::string ());

/** \brief The points \a indices of \a cloud as a cloud, in that order. */
pcl::PointCloud<pcl::PointXYZ>::Ptr pointsAt (const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                              const std::vector<std::size_t>& indices);

/** \brief Both sides' end of one coded displacement, in the same order (the decoder repeats the
 * encoder's predictor): \a symbol recorded in the predictor and counted in \a symbols; a skip places
 * no point (NaN), any other symbol is counted in \a points and placed at its quantized value. */
inline double
recordDisplacement (DisplacementPredictor& predictor, const refine::InsertionContext& insertion,
                    const CodedDisplacement& symbol, const DisplacementPrediction& prediction,
                    const DisplacementQuantizer& quantizer, std::uint32_t& symbols, std::uint32_t& points)
{
  predictor.record (insertion, symbol, prediction);
  ++symbols;
  if (symbol.skip)
    return std::numeric_limits<double>::quiet_NaN ();
  ++points;
  return quantizer.value (symbol.k);
}

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
