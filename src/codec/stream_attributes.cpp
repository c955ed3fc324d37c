// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/detail/stream_attributes.h>
#include <pcl_ppss/codec/detail/stream_common.h>
#include <pcl_ppss/refine/level_attributes.h>

#include <pcl/kdtree/kdtree_flann.h>

#include <algorithm>

namespace pcl_ppss {
namespace codec {
namespace detail {

namespace {

/** \brief The attribute a format-4 header announces. */
AttributeKind
attributeKindOf (const StreamHeader& header)
{
  return header.hasAttributes () ? static_cast<AttributeKind> (header.attributeFlags ()) : AttributeKind::None;
}

std::vector<ChannelQuantizer>
quantizersOf (const StreamHeader& header)
{
  return channelQuantizers (attributeKindOf (header), header.luma_error, header.chroma_error, header.intensity_error);
}

/** \brief The encoder's target of every point of the (moved back) reconstruction, in coded channels:
 * R's row at its nearest point of R; with \a blended, the mean of that row and the rows of the points
 * of R whose nearest reconstructed point it is (recolouring, EncoderOptions::blend_attribute_targets).
 * Both searches run point by point in order: the targets do not depend on the thread count. */
refine::AttributeTable
attributeTargets (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference, const refine::AttributeTable& input,
                  const refine::Hierarchy& reconstruction, bool blended)
{
  const std::size_t channels = input.channels;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (reference);
  refine::AttributeTable targets;
  targets.channels = channels;
  targets.values.resize (channels * reconstruction.points.size ());
  pcl::Indices nearest (1);
  std::vector<float> distances (1);
  for (std::size_t k = 0; k < reconstruction.points.size (); ++k)
  {
    tree.nearestKSearch (reconstruction.points[k], 1, nearest, distances);
    const float* row = input.row (static_cast<std::size_t> (nearest[0]));
    std::copy (row, row + channels, targets.row (k));
  }
  if (!blended || reconstruction.points.empty ())
    return targets;
  std::vector<double> sums (targets.values.begin (), targets.values.end ());
  std::vector<double> counts (reconstruction.points.size (), 1.0);
  pcl::KdTreeFLANN<pcl::PointXYZ> decoded;
  decoded.setInputCloud (pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> (reconstruction.points));
  for (std::size_t i = 0; i < reference->size (); ++i)
  {
    decoded.nearestKSearch ((*reference)[i], 1, nearest, distances);
    const auto k = static_cast<std::size_t> (nearest[0]);
    counts[k] += 1.0;
    for (std::size_t c = 0; c < channels; ++c)
      sums[k * channels + c] += static_cast<double> (input.row (i)[c]);
  }
  for (std::size_t k = 0; k < counts.size (); ++k)
    for (std::size_t c = 0; c < channels; ++c)
      targets.row (k)[c] = static_cast<float> (sums[k * channels + c] / counts[k]);
  return targets;
}

} // namespace

bool
encodeAttributes (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference, const EncoderOptions& options,
                  const StreamHeader& header, const refine::Hierarchy& reconstruction, AttributePayloads& payloads,
                  DecodedAttributes& decoded, std::string& error)
{
  const AttributeKind kind = attributeKindOf (header);
  if (reconstruction.statistics.size () != header.schedule.size ())
  {
    error = "the reconstruction does not hold every level of the schedule";
    return false;
  }
  const refine::AttributeTable targets = attributeTargets (reference, toCodedChannels (kind, options.attributes),
                                                           reconstruction, options.blend_attribute_targets);
  refine::AttributeTable table;
  table.channels = targets.channels;
  table.values.assign (targets.values.size (), 0.0f);
  const std::vector<ChannelQuantizer> quantizers = quantizersOf (header);
  const auto& offsets = reconstruction.level_offsets;
  if (!encodeAttributeRows (targets, quantizers, RowPrediction::Previous, 0, offsets[1], table, nullptr, payloads.base,
                            error, header.adaptation ()))
    return false;
  const mls::MLSParameters fits = refinementSettingsOf (header, 0, options.threads).mls;
  payloads.levels.resize (reconstruction.statistics.size ());
  for (std::size_t step = 0; step < reconstruction.statistics.size (); ++step)
  {
    refine::AttributeTable spread;
    refine::predictLevelAttributes (reconstruction, step, fits, options.threads, table, &spread);
    if (!encodeAttributeRows (targets, quantizers, RowPrediction::InPlace, offsets[step + 1], offsets[step + 2], table,
                              &spread, payloads.levels[step], error, header.adaptation ()))
      return false;
  }
  decoded.kind = kind;
  decoded.values = fromCodedChannels (kind, table);
  decoded.levels = static_cast<int> (reconstruction.statistics.size ());
  return true;
}

bool
decodeAttributes (const refine::Hierarchy& decoded, const StreamHeader& header, const AttributeChunks& chunks,
                  unsigned int threads, DecodedAttributes& out, std::string& error)
{
  const AttributeKind kind = attributeKindOf (header);
  const std::vector<ChannelQuantizer> quantizers = quantizersOf (header);
  refine::AttributeTable table;
  table.channels = attributeChannels (kind);
  table.values.assign (table.channels * decoded.points.size (), 0.0f);
  const auto& offsets = decoded.level_offsets;
  if (!decodeAttributeRows (chunks.base.data, chunks.base.size, quantizers, RowPrediction::Previous, 0, offsets[1],
                            table, nullptr, error, header.adaptation ()))
  {
    error = "base set attributes: " + error;
    return false;
  }
  const mls::MLSParameters fits = refinementSettingsOf (header, 0, threads).mls;
  std::size_t levels = 0;
  for (; levels < chunks.levels.size () && levels < decoded.statistics.size (); ++levels)
  {
    refine::AttributeTable spread;
    refine::predictLevelAttributes (decoded, levels, fits, threads, table, &spread);
    const ChunkView& chunk = chunks.levels[levels];
    if (!decodeAttributeRows (chunk.data, chunk.size, quantizers, RowPrediction::InPlace, offsets[levels + 1],
                              offsets[levels + 2], table, &spread, error, header.adaptation ()))
    {
      error = "level " + std::to_string (levels + 1) + " attributes: " + error;
      return false;
    }
  }
  table.values.resize (table.channels * offsets[levels + 1]);
  out.kind = kind;
  out.values = fromCodedChannels (kind, table);
  out.levels = static_cast<int> (levels);
  return true;
}

void
interpolateAdaptiveAttributes (const refine::Hierarchy& result, const StreamHeader& header, std::size_t coded_levels,
                               unsigned int threads, DecodedAttributes& attributes)
{
  if (attributes.kind == AttributeKind::None || attributes.levels != static_cast<int> (coded_levels))
    return;
  attributes.values.values.resize (attributes.values.channels * result.points.size (), 0.0f);
  const mls::MLSParameters fits = refinementSettingsOf (header, 0, threads).mls;
  for (std::size_t step = coded_levels; step < result.statistics.size (); ++step)
    refine::predictLevelAttributes (result, step, fits, threads, attributes.values);
}

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
