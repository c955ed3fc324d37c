// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/detail/stream_attributes.h>
#include <pcl_ppss/codec/color_transform.h>
#include <pcl_ppss/codec/detail/stream_common.h>
#include <pcl_ppss/refine/level_attributes.h>

#include <pcl/kdtree/kdtree_flann.h>

#include <algorithm>
#include <cmath>
#include <iterator>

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

/** \brief The index of the nearest point of \a to (its kd-tree) of every point of \a from, in order. */
std::vector<std::size_t>
nearestOfEach (const pcl::KdTreeFLANN<pcl::PointXYZ>& to, const pcl::PointCloud<pcl::PointXYZ>& from)
{
  std::vector<std::size_t> out (from.size ());
  pcl::Indices nearest (1);
  std::vector<float> distances (1);
  for (std::size_t k = 0; k < from.size (); ++k)
  {
    to.nearestKSearch (from[k], 1, nearest, distances);
    out[k] = static_cast<std::size_t> (nearest[0]);
  }
  return out;
}

/** \brief The nearest-point relations between R and the (moved back) reconstruction, both ways: the
 * targets' and the colour loss's. Both searches run point by point in order: nothing depends on the
 * thread count. */
struct Matches
{
  std::vector<std::size_t> to_reference; ///< per reconstructed point: its nearest point of R
  std::vector<std::size_t> to_decoded;   ///< per point of R: its nearest reconstructed point (when needed)
};

Matches
matchesOf (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference, const refine::Hierarchy& reconstruction,
           bool both_ways)
{
  Matches m;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (reference);
  m.to_reference = nearestOfEach (tree, reconstruction.points);
  if (both_ways && !reconstruction.points.empty ())
  {
    pcl::KdTreeFLANN<pcl::PointXYZ> decoded;
    decoded.setInputCloud (pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> (reconstruction.points));
    m.to_decoded = nearestOfEach (decoded, *reference);
  }
  return m;
}

/** \brief The encoder's target of every reconstructed point, in coded channels: R's row at its nearest
 * point of R; with \a blended, the mean of that row and the rows of the points of R whose nearest
 * reconstructed point it is (recolouring, EncoderOptions::blend_attribute_targets). */
refine::AttributeTable
attributeTargets (const refine::AttributeTable& input, const Matches& matches, bool blended)
{
  const std::size_t channels = input.channels;
  refine::AttributeTable targets;
  targets.channels = channels;
  targets.values.resize (channels * matches.to_reference.size ());
  for (std::size_t k = 0; k < matches.to_reference.size (); ++k)
  {
    const float* row = input.row (matches.to_reference[k]);
    std::copy (row, row + channels, targets.row (k));
  }
  if (!blended || matches.to_reference.empty ())
    return targets;
  std::vector<double> sums (targets.values.begin (), targets.values.end ());
  std::vector<double> counts (matches.to_reference.size (), 1.0);
  for (std::size_t i = 0; i < matches.to_decoded.size (); ++i)
  {
    const std::size_t k = matches.to_decoded[i];
    counts[k] += 1.0;
    for (std::size_t c = 0; c < channels; ++c)
      sums[k * channels + c] += static_cast<double> (input.row (i)[c]);
  }
  for (std::size_t k = 0; k < counts.size (); ++k)
    for (std::size_t c = 0; c < channels; ++c)
      targets.row (k)[c] = static_cast<float> (sums[k * channels + c] / counts[k]);
  return targets;
}

/** \brief The attribute chunks towards \a targets with \a header's bounds, and the decoded rows. */
bool
encodeTowards (const refine::AttributeTable& targets, const EncoderOptions& options, const StreamHeader& header,
               const refine::Hierarchy& reconstruction, AttributePayloads& payloads, DecodedAttributes& decoded,
               std::string& error)
{
  const AttributeKind kind = attributeKindOf (header);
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

/** \brief The symmetric luma MSE of \a rgb (a row per reconstructed point) against R's lumas \a luma:
 * the larger of the two directions' means, as eval::attributePsnr measures it. */
double
symmetricLumaMse (const std::vector<double>& luma, const Matches& matches, const refine::AttributeTable& rgb)
{
  const auto lumaOf = [&] (std::size_t k) {
    const float* c = rgb.row (k);
    return luma709 (c[0], c[1], c[2]);
  };
  double forward = 0.0, backward = 0.0;
  for (std::size_t k = 0; k < matches.to_reference.size (); ++k)
    forward += std::pow (lumaOf (k) - luma[matches.to_reference[k]], 2);
  for (std::size_t i = 0; i < matches.to_decoded.size (); ++i)
    backward += std::pow (luma[i] - lumaOf (matches.to_decoded[i]), 2);
  return std::max (forward / static_cast<double> (std::max<std::size_t> (1, matches.to_reference.size ())),
                   backward / static_cast<double> (std::max<std::size_t> (1, matches.to_decoded.size ())));
}

/** \brief EncoderOptions::color_loss: the coarsest pair of color_bound_ladder whose luma loss against
 * the ceiling is within it, found by bisection (the pairs tighten componentwise, so the loss falls
 * along the ladder), or the finest pair; its chunks and decoded rows, and \a header's bounds set to it. */
bool
chooseColorBounds (const EncoderOptions& options, const Matches& matches, const refine::AttributeTable& targets,
                   StreamHeader& header, const refine::Hierarchy& reconstruction, AttributePayloads& payloads,
                   DecodedAttributes& decoded, std::string& error)
{
  const refine::AttributeTable& rgb = options.attributes;
  std::vector<double> luma (rgb.size ());
  for (std::size_t i = 0; i < luma.size (); ++i)
    luma[i] = luma709 (rgb.row (i)[0], rgb.row (i)[1], rgb.row (i)[2]);
  refine::AttributeTable ceiling; // R's colours at the nearest points
  ceiling.channels = rgb.channels;
  for (const std::size_t i : matches.to_reference)
    ceiling.values.insert (ceiling.values.end (), rgb.row (i), rgb.row (i) + rgb.channels);
  const double allowed = symmetricLumaMse (luma, matches, ceiling) * std::pow (10.0, options.color_loss / 10.0);
  const std::size_t rungs = std::size (color_bound_ladder);
  std::size_t lo = 0, hi = rungs - 1, kept = rungs; // the answer lies in [lo, hi]
  const auto tryRung = [&] (std::size_t r, bool& passes) {
    header.luma_error = static_cast<std::uint8_t> (color_bound_ladder[r][0]);
    header.chroma_error = static_cast<std::uint8_t> (color_bound_ladder[r][1]);
    AttributePayloads p;
    DecodedAttributes d;
    if (!encodeTowards (targets, options, header, reconstruction, p, d, error))
      return false;
    passes = symmetricLumaMse (luma, matches, d.values) <= allowed;
    if (passes || r == rungs - 1)
    {
      payloads = std::move (p);
      decoded = std::move (d);
      kept = r;
    }
    return true;
  };
  while (lo < hi)
  {
    const std::size_t mid = (lo + hi) / 2;
    bool passes = false;
    if (!tryRung (mid, passes))
      return false;
    if (passes)
      hi = mid;
    else
      lo = mid + 1;
  }
  bool passes = false;
  if (kept != lo && !tryRung (lo, passes))
    return false;
  header.luma_error = static_cast<std::uint8_t> (color_bound_ladder[lo][0]);
  header.chroma_error = static_cast<std::uint8_t> (color_bound_ladder[lo][1]);
  return true;
}

} // namespace

bool
encodeAttributes (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference, const EncoderOptions& options,
                  StreamHeader& header, const refine::Hierarchy& reconstruction, AttributePayloads& payloads,
                  DecodedAttributes& decoded, std::string& error)
{
  const AttributeKind kind = attributeKindOf (header);
  if (reconstruction.statistics.size () != header.schedule.size ())
  {
    error = "the reconstruction does not hold every level of the schedule";
    return false;
  }
  const bool chooses = kind == AttributeKind::Color && options.color_loss > 0.0;
  const Matches matches = matchesOf (reference, reconstruction, options.blend_attribute_targets || chooses);
  const refine::AttributeTable targets =
    attributeTargets (toCodedChannels (kind, options.attributes), matches, options.blend_attribute_targets);
  if (!chooses)
    return encodeTowards (targets, options, header, reconstruction, payloads, decoded, error);
  return chooseColorBounds (options, matches, targets, header, reconstruction, payloads, decoded, error);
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
