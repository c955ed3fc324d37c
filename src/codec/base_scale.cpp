// SPDX-License-Identifier: BSD-3-Clause
// One encoding at a base scale (detail/base_scale.h): the base set sampled and quantized on its grid,
// the levels, the coverage check of the base-scale search, the attributes and the stream.
#include <pcl_ppss/codec/detail/base_scale.h>
#include <pcl_ppss/codec/detail/local_schedule.h>
#include <pcl_ppss/codec/detail/stream_attributes.h>
#include <pcl_ppss/codec/detail/stream_common.h>
#include <pcl_ppss/codec/detail/stream_encoder.h>
#include <pcl_ppss/refine/coverage.h>

#include <algorithm>
#include <cmath>

namespace pcl_ppss {
namespace codec {
namespace detail {

namespace {

/** \brief statistics.point_ratio and hole_share of the reconstruction over R (refine::measureCoverage),
 * both relative to the box's corner. */
void
measureReconstruction (const refine::CoverageSites& reference, const refine::Hierarchy& reconstruction,
                       CodecStatistics& statistics)
{
  const refine::Coverage coverage = refine::measureCoverage (reference, reconstruction.points);
  statistics.point_ratio = coverage.point_ratio;
  statistics.hole_share = coverage.hole_share;
}

/** \brief The measured reconstruction falls short of R (least_point_ratio, most_hole_share). */
bool
fallsShort (const CodecStatistics& statistics)
{
  return statistics.point_ratio < least_point_ratio || statistics.hole_share > most_hole_share;
}

/** \brief A derived base grid step beyond this many base sampler widths puts hundreds of base points
 * in one cell: the error bound's grid (e D) is then coarser than a whole part of the cloud. Real
 * scans, RGB-D frames and LiDAR tiles stay below 8 at bounds up to 1e-2 (measured: docs/DESIGN.md). */
constexpr double most_base_step_over_width = 16.0;

/** \brief The step of a base grid whose cell diagonal is the base sampler's width (no two base points
 * share a cell), or the finest the grid holds (2^21 cells per axis). */
double
fineBaseStep (const PreparedReference& prepared, const EncoderOptions& options)
{
  const StreamHeader& header = prepared.header;
  const double finest = (header.box_max - header.box_min).maxCoeff () * 0x1p-20;
  return std::max (baseWidthOf (options, prepared.spacing) / std::sqrt (3.0), finest);
}

/** \brief The base set quantized and the schedule fixed (quantizeBaseSet, fixSchedule). A derived base
 * bound whose grid (e D) is coarser than most_base_step_over_width base widths, or whose schedule
 * cannot be coded, takes instead a grid whose cell diagonal is the base sampler's width, which no two
 * base points share (at most 2^21 cells per axis): in a cloud of parts far apart, or with far
 * outliers, D dwarfs each part and e D would merge its base set into a few points. The displacements
 * keep e D. */
bool
quantizeWithSchedule (const PreparedReference& prepared, const std::vector<std::size_t>& base_indices,
                      const EncoderOptions& options, StreamHeader& header, std::vector<std::uint64_t>& cells,
                      pcl::PointCloud<pcl::PointXYZ>::Ptr& base, SpacingCodes& spacing_codes,
                      refine::SpacingMap& spacing_map, std::string& error)
{
  const auto attempt = [&] (StreamHeader& h) {
    return quantizeBaseSet (*prepared.cloud, base_indices, prepared.origin, h, cells, base, error) &&
           fixSchedule (*base, prepared.grid.get (), prepared.spacing, options, prepared.local, h, spacing_codes,
                        spacing_map, error);
  };
  const double width = baseWidthOf (options, prepared.spacing);
  const double fine_step = fineBaseStep (prepared, options);
  const bool derived = !(options.base_error_bound > 0.0);
  if (derived && header.grid_step > most_base_step_over_width * width && fine_step < header.grid_step)
    header.grid_step = fine_step;
  StreamHeader first = header;
  const bool coded = attempt (first);
  if (coded || !derived || !(fine_step < header.grid_step))
  {
    header = first;
    return coded;
  }
  error.clear ();
  header.grid_step = fine_step;
  return attempt (header);
}

/** \brief The base grid of \a header (kept: the base points it left of those \a sampled) limits the base
 * set: it merged more than 1 - least_kept_base_share of them but kept least_limited_base_share, and no
 * scale the search can still reach has a base width narrow enough for quantizeWithSchedule to take
 * the fine grid instead. A finer scale would only merge more of its base points. A grid that keeps
 * fewer has collapsed whole parts (parts far apart: 33 of 578), and the search's finer scales reach
 * the fine grid, where the schedule of the collapsed one cannot be coded. */
bool
gridLimitsBase (const PreparedReference& prepared, const EncoderOptions& options, const StreamHeader& header,
                std::size_t sampled, std::size_t kept)
{
  const double share = static_cast<double> (kept) / static_cast<double> (std::max<std::size_t> (sampled, 1));
  if (!(share < least_kept_base_share) || share < least_limited_base_share)
    return false;
  EncoderOptions finest = options;
  finest.base_scale = std::exp2 (-max_base_scale_steps / 3.0);
  return !(header.grid_step > most_base_step_over_width * baseWidthOf (finest, prepared.spacing));
}

} // namespace

void
clearOutputs (std::vector<std::uint8_t>& stream, refine::Hierarchy& reconstruction,
              DecodedAttributes& reconstruction_attributes, CodecStatistics& statistics)
{
  stream.clear ();
  reconstruction.clear ();
  reconstruction_attributes = DecodedAttributes ();
  statistics = CodecStatistics ();
}

bool
encodeAtScale (const PreparedReference& prepared, const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference,
               const EncoderOptions& options, bool measure_coverage, bool may_retry, std::vector<std::uint8_t>& stream,
               refine::Hierarchy& reconstruction, DecodedAttributes& reconstruction_attributes,
               CodecStatistics& statistics, bool& retry, std::string& error)
{
  retry = false;
  clearOutputs (stream, reconstruction, reconstruction_attributes, statistics);
  const bool local = prepared.local;
  const pcl::PointCloud<pcl::PointXYZ>& cloud = *prepared.cloud;
  StreamHeader header = prepared.header;
  // The base set: sampled from R, quantized, and from here on only its decoded form is used.
  std::vector<std::size_t> base_indices;
  std::vector<std::uint64_t> cells;
  pcl::PointCloud<pcl::PointXYZ>::Ptr base;
  if (!sampleBaseSet (prepared.cloud, options, prepared.spacing, base_indices, error))
    return false;
  keepBaseWithinRegion (cloud, options, prepared.spacing, prepared.origin, base_indices);
  SpacingCodes spacing_codes;
  refine::SpacingMap spacing_map;
  if (!quantizeWithSchedule (prepared, base_indices, options, header, cells, base, spacing_codes, spacing_map, error))
    return false;

  const bool grid_limited = gridLimitsBase (prepared, options, header, base_indices.size (), base->size ());
  LevelEncoders coders (header);
  if (!encodeLevels (base, prepared, spacing_map, options, header, coders, reconstruction, statistics, error))
    return false;
  if (measure_coverage && local)
  {
    measureReconstruction (prepared.coverage, reconstruction, statistics);
    retry = may_retry && fallsShort (statistics) && !grid_limited;
    if (retry)
      return true;
  }
  if (local)
    moveBack (reconstruction, prepared.origin);
  AttributePayloads attributes;
  if (header.hasAttributes () &&
      !encodeAttributes (reference, options, header, reconstruction, attributes, reconstruction_attributes, error))
    return false;
  writeStream (header, cells, local ? &spacing_codes : nullptr, coders, header.hasAttributes () ? &attributes : nullptr,
               stream, statistics);
  describeHeader (header, statistics);
  statistics.total_bytes = stream.size ();
  finishRates (statistics);
  statistics.base_scale = baseScaleOf (options);
  return true;
}

bool
choosesBaseScale (const EncoderOptions& options)
{
  return options.base_scale == 0.0 && options.schedule == LevelSchedule::Local &&
         options.kernel == mls::WeightKernel::Compact && options.levels < 0 && !options.refine_region &&
         (options.base_width == 0.0 || options.sampling_interval == 0.0);
}

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
