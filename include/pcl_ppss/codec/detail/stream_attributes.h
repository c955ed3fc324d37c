// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file stream_attributes.h
 * \brief A format-4 stream's attributes (codec/stream_codec.h): the encoder's attribute chunks, and the
 * decoder's rows from them.
 * Internal to the codec, not API: not installed.
 */
#pragma once

#include <pcl_ppss/codec/detail/stream_parts.h>
#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/codec/stream_header.h>
#include <pcl_ppss/refine/hierarchy.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace codec {
namespace detail {

/** \brief The attribute chunks' payloads of a format-4 stream: the base set's, then one per level. */
struct AttributePayloads
{
  std::vector<std::uint8_t> base;
  std::vector<std::vector<std::uint8_t>> levels;
};

/** \brief The encoder's attribute chunks towards its targets (R's rows at the nearest points, or their
 * blend): the base rows are coded in order from the previous one, each level's from P_i's decoded rows
 * (refine::predictLevelAttributes), as the decoder will. With EncoderOptions::color_loss, the colour
 * bounds are chosen here and written into \a header. */
bool encodeAttributes (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference, const EncoderOptions& options,
                       StreamHeader& header, const refine::Hierarchy& reconstruction, AttributePayloads& payloads,
                       DecodedAttributes& decoded, std::string& error);

/** \brief The attributes of the decoded (moved back, unfiltered) hierarchy: the base set's rows, then
 * level by level the rows predicted from P_i's decoded rows plus the decoded residuals, for the levels
 * whose attribute chunks were read; \a out covers the prefix of those levels. */
bool decodeAttributes (const refine::Hierarchy& decoded, const StreamHeader& header, const AttributeChunks& chunks,
                       unsigned int threads, DecodedAttributes& out, std::string& error);

/** \brief The rows of the adaptive levels' points, interpolated from the decoded ones (when every coded
 * level's rows were decoded). */
void interpolateAdaptiveAttributes (const refine::Hierarchy& result, const StreamHeader& header,
                                    std::size_t coded_levels, unsigned int threads, DecodedAttributes& attributes);

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
