// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file base_scale.h
 * \brief One encoding of R at a base scale (codec/stream_codec.h's encodePointSet runs it, finer while
 * the base-scale search asks): the base set sampled and quantized, the levels, the coverage check,
 * the attributes and the stream.
 * Internal to the codec, not API: not installed.
 */
#pragma once

#include <pcl_ppss/codec/detail/stream_encoder.h>
#include <pcl_ppss/codec/stream_codec.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace codec {
namespace detail {

/** \brief encodePointSet's outputs, emptied for an encoding. */
void clearOutputs (std::vector<std::uint8_t>& stream, refine::Hierarchy& reconstruction,
                   DecodedAttributes& reconstruction_attributes, CodecStatistics& statistics);

/** \brief One encoding of R (\a prepared from \a reference) at the base scale of \a options
 * (encodePointSet); with \a measure_coverage (the local schedule only), the reconstruction's coverage
 * of R in \a statistics. With \a may_retry, a reconstruction that falls short, and whose base grid kept at
 * least least_kept_base_share of the sampled base points, stops there, before its attributes and its
 * stream (\a retry set: the caller encodes again finer and discards this one). */
bool encodeAtScale (const PreparedReference& prepared, const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference,
                    const EncoderOptions& options, bool measure_coverage, bool may_retry,
                    std::vector<std::uint8_t>& stream, refine::Hierarchy& reconstruction,
                    DecodedAttributes& reconstruction_attributes, CodecStatistics& statistics, bool& retry,
                    std::string& error);

/** \brief The encoder chooses the base scale (EncoderOptions::base_scale): the local schedule with
 * its derived levels, no refine region, and a derived base width or rho_0. */
bool choosesBaseScale (const EncoderOptions& options);

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
