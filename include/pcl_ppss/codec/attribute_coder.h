// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file attribute_coder.h
 * \brief The attribute chunks of a format-4 stream (docs/FORMAT.md, "Attribute chunk"): colour (in
 * YCoCg-R, codec/color_transform.h) or intensity, quantized per channel and coded as residuals of a
 * prediction, row by row, with adaptive binary models. The prediction is the previous row (DPCM) in
 * the base set and the MLS interpolation of P_i's decoded rows in a level (refine::predictLevelAttributes).
 */
#pragma once

#include <pcl_ppss/codec/detail/range_coder.h>
#include <pcl_ppss/pcl_ppss_export.h>
#include <pcl_ppss/refine/level_attributes.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace codec {

/** \brief Which attribute a stream holds; the value is the header's flags bit of it. */
enum class AttributeKind : std::uint16_t
{
  None = 0,
  Color = 1,    ///< r, g, b (0..255), coded as Y, Co, Cg
  Intensity = 2 ///< one float channel
};

/** \brief Channels of a kind: 3 (colour), 1 (intensity), 0 (none). */
PCL_PPSS_EXPORT std::size_t attributeChannels (AttributeKind kind);

/** \brief The uniform quantizer of one coded channel: colour (integer values) with step 2 e + 1, so
 * that every value is within e levels; intensity with step 2 e (within e). */
struct ChannelQuantizer
{
  double step = 1.0;
  bool integer = true; ///< colour: the value is rounded to an integer first

  /** \brief The index of the lattice point nearest to \a v (ties: towards minus infinity for integers). */
  PCL_PPSS_EXPORT std::int64_t index (double v) const;
  double value (std::int64_t q) const { return static_cast<double> (q) * step; }
};

/** \brief The quantizers of \a kind's coded channels: Y (step 2 \a luma_error + 1), Co and Cg (2
 * \a chroma_error + 1), or the intensity (2 \a intensity_error). */
PCL_PPSS_EXPORT std::vector<ChannelQuantizer> channelQuantizers (AttributeKind kind, unsigned int luma_error,
                                                                 unsigned int chroma_error, double intensity_error);

/** \brief Rows of r, g, b (rounded, clamped to 0..255) as Y, Co, Cg; an intensity table as it is. */
PCL_PPSS_EXPORT refine::AttributeTable toCodedChannels (AttributeKind kind, const refine::AttributeTable& table);

/** \brief The inverse of toCodedChannels: Y, Co, Cg rows as r, g, b, clamped to 0..255. */
PCL_PPSS_EXPORT refine::AttributeTable fromCodedChannels (AttributeKind kind, const refine::AttributeTable& coded);

/** \brief Bytes of an attribute payload before the range coder's: the row count (u32). */
constexpr std::size_t attribute_payload_prefix = 4;

/** \brief How the rows [begin, end) of a table are predicted: from the row before (the base set,
 * the first row from 0) or from the values already in the rows (a level, refine::predictLevelAttributes). */
enum class RowPrediction
{
  Previous,
  InPlace
};

/** \brief Codes the rows [\a begin, \a end) of \a table towards \a targets (coded channels, one row per
 * row of \a table) and replaces them by the decoded values (the closed loop), into \a payload.
 * \a spread (rows end - begin, or null: none) is the rows' spread of refine::predictLevelAttributes,
 * a context of their residuals; the decoder must be given the same. False (\a error set, \a payload
 * empty) when \a quantizers does not hold one quantizer per channel of \a table (and \a targets and
 * \a spread have other channels), or a table has too few rows. */
PCL_PPSS_EXPORT bool encodeAttributeRows (const refine::AttributeTable& targets,
                                          const std::vector<ChannelQuantizer>& quantizers, RowPrediction prediction,
                                          std::size_t begin, std::size_t end, refine::AttributeTable& table,
                                          const refine::AttributeTable* spread, std::vector<std::uint8_t>& payload,
                                          std::string& error,
                                          detail::ModelAdaptation adaptation = detail::ModelAdaptation::WarmUp);

/** \brief Decodes a payload of encodeAttributeRows into the rows [\a begin, \a end) of \a table; false
 * (\a error set) when \a quantizers, \a table and \a spread do not fit as for encodeAttributeRows, or
 * when the payload's row count is not end - begin, or it is corrupt or reads past its end. */
PCL_PPSS_EXPORT bool decodeAttributeRows (const std::uint8_t* payload, std::size_t size,
                                          const std::vector<ChannelQuantizer>& quantizers, RowPrediction prediction,
                                          std::size_t begin, std::size_t end, refine::AttributeTable& table,
                                          const refine::AttributeTable* spread, std::string& error,
                                          detail::ModelAdaptation adaptation = detail::ModelAdaptation::WarmUp);

} // namespace codec
} // namespace pcl_ppss
