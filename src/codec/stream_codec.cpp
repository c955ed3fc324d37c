// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/detail/local_schedule.h>
#include <pcl_ppss/codec/detail/points_chunk.h>
#include <pcl_ppss/codec/detail/stream_attributes.h>
#include <pcl_ppss/codec/detail/stream_common.h>
#include <pcl_ppss/codec/detail/stream_decoder.h>
#include <pcl_ppss/codec/detail/stream_encoder.h>
#include <pcl_ppss/codec/detail/stream_format.h>
#include <pcl_ppss/codec/detail/stream_parts.h>
#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/mls/fit_residuals.h>
#include <pcl_ppss/mls/point_spacing.h>
#include <pcl_ppss/refine/band_filter.h>
#include <pcl_ppss/refine/coverage.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace pcl_ppss {
namespace codec {

using detail::AttributeChunks;
using detail::AttributePayloads;
using detail::baseScaleOf;
using detail::baseWidthOf;
using detail::checkAnnouncedPoints;
using detail::ChunkView;
using detail::decodeAttributes;
using detail::decodeBaseSet;
using detail::decodeLevels;
using detail::DecodePlan;
using detail::describeHeader;
using detail::encodeAttributes;
using detail::encodeLevels;
using detail::filterDecoded;
using detail::finishRates;
using detail::fixSchedule;
using detail::interpolateAdaptiveAttributes;
using detail::keepBaseWithinRegion;
using detail::LevelEncoders;
using detail::LevelPayload;
using detail::moveBack;
using detail::noiseFit;
using detail::PreparedReference;
using detail::prepareReference;
using detail::quantizeBaseSet;
using detail::ReadStatus;
using detail::readStreamParts;
using detail::refineDecodedAdaptively;
using detail::sampleBaseSet;
using detail::writeStream;

namespace {

using Clock = std::chrono::steady_clock;

double
secondsSince (Clock::time_point start)
{
  return std::chrono::duration<double> (Clock::now () - start).count ();
}

} // namespace

double
narrowestReferenceWidth (double noise)
{
  const double widening = 6.0, widest = 3.0;
  return std::clamp (narrowest_reference_width_over_spacing + widening * (noise - clean_relative_noise),
                     narrowest_reference_width_over_spacing, widest);
}

double
referenceWidthFor (double error_abs, double spacing, double noise)
{
  const double narrow = narrowestReferenceWidth (noise), wide = std::max (mls::default_h_over_spacing, narrow);
  const double fine = 0.02, coarse = 0.2; // e D / s where the ladder ends
  const double r = error_abs / spacing;
  const double t = std::clamp (std::log10 (r / fine) / std::log10 (coarse / fine), 0.0, 1.0);
  return (narrow + t * (wide - narrow)) * spacing;
}

bool
encodePointSet (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference, const EncoderOptions& options,
                std::vector<std::uint8_t>& stream, refine::Hierarchy& reconstruction, CodecStatistics& statistics,
                std::string& error)
{
  DecodedAttributes attributes;
  return encodePointSet (reference, options, stream, reconstruction, attributes, statistics, error);
}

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

/** \brief encodePointSet's outputs, emptied for an encoding. */
void
clearOutputs (std::vector<std::uint8_t>& stream, refine::Hierarchy& reconstruction,
              DecodedAttributes& reconstruction_attributes, CodecStatistics& statistics)
{
  stream.clear ();
  reconstruction.clear ();
  reconstruction_attributes = DecodedAttributes ();
  statistics = CodecStatistics ();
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

/** \brief One encoding of R (\a prepared from \a reference) at the base scale of \a options
 * (encodePointSet); with \a measure_coverage (the local schedule only), the reconstruction's coverage
 * of R in \a statistics. With \a may_retry, a reconstruction that falls short, and whose base grid kept at
 * least least_kept_base_share of the sampled base points, stops there, before its attributes and its
 * stream (\a retry set: the caller encodes again finer and discards this one). */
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

/** \brief The encoder chooses the base scale (EncoderOptions::base_scale): the local schedule with
 * its derived levels, no refine region, and a derived base width or rho_0. */
bool
choosesBaseScale (const EncoderOptions& options)
{
  return options.base_scale == 0.0 && options.schedule == LevelSchedule::Local &&
         options.kernel == mls::WeightKernel::Compact && options.levels < 0 && !options.refine_region &&
         (options.base_width == 0.0 || options.sampling_interval == 0.0);
}

} // namespace

namespace {

/** \brief The fewest base points surfaceOptionsOf aims at. */
constexpr double least_points_base_points = 64.0;

/** \brief The options the surface levels are coded with: in ErrorBound::Points, their own bound, one
 * level and a base scale of default_points_base_scale, less where R (\a points) is too small for that
 * to leave about least_points_base_points base points (a base set at scale 1 holds about 1/17 of R's
 * points on a scan, a LiDAR tile and an RGB-D frame; at scale s, 1/s^2 of that). */
EncoderOptions
surfaceOptionsOf (const EncoderOptions& options, std::size_t points)
{
  EncoderOptions surface = options;
  if (options.bound != ErrorBound::Points)
    return surface;
  surface.error_bound = options.surface_error_bound > 0.0
                          ? options.surface_error_bound
                          : std::max (options.error_bound, default_points_surface_error_bound);
  if (options.levels < 0)
    surface.levels = default_points_surface_levels;
  if (options.base_scale == 0.0)
    surface.base_scale = std::clamp (std::sqrt (static_cast<double> (points) / (17.0 * least_points_base_points)), 1.0,
                                     default_points_base_scale);
  return surface;
}

/** \brief R's points measured by offSurfaceOf: every k-th, at most this many (0.2 s on a LiDAR tile;
 * all of them cost 2.8 s). */
constexpr std::size_t off_surface_samples = 32768;

/** \brief R's points where its MLS fit does not represent it: mls::summarizeResiduals of the distances
 * to S_R at the noise measure's width (the noise at least a clean scan's) of an even stride of R's
 * points, scaled to all of R; 0 without R's grid. */
std::size_t
offSurfaceOf (const PreparedReference& prepared, unsigned int threads)
{
  if (!prepared.grid)
    return 0;
  const pcl::PointCloud<pcl::PointXYZ>& cloud = *prepared.cloud;
  const std::size_t stride = (cloud.size () + off_surface_samples - 1) / off_surface_samples;
  std::vector<Eigen::Vector3f> sample;
  for (std::size_t i = 0; i < cloud.size (); i += stride)
    sample.push_back (cloud[i].getVector3fMap ());
  const std::vector<double> residuals =
    mls::fitResiduals (sample, *prepared.grid, noiseFit (prepared.spacing), threads);
  const std::size_t off = mls::summarizeResiduals (residuals, clean_relative_noise * prepared.spacing).off_surface;
  return static_cast<std::size_t> (std::llround (static_cast<double> (off) * static_cast<double> (cloud.size ()) /
                                                 static_cast<double> (sample.size ())));
}

/** \brief ErrorBound::Points: the points chunk after the surface's, on a grid of step 2 e D (or
 * EncoderOptions::point_step). */
bool
appendPoints (const pcl::PointCloud<pcl::PointXYZ>& reference, const PreparedReference& prepared,
              const EncoderOptions& options, const refine::Hierarchy& reconstruction, std::vector<std::uint8_t>& stream,
              CodecStatistics& statistics, std::string& error)
{
  const StreamHeader& header = prepared.header;
  const double step = options.point_step > 0.0 ? options.point_step : 2.0 * options.error_bound * header.diagonal ();
  if (!detail::appendPointsChunk (reference, reconstruction, header, options, step, statistics.off_surface_points,
                                  stream, statistics, error))
    return false;
  statistics.total_bytes = stream.size ();
  finishRates (statistics);
  return true;
}

} // namespace

bool
encodePointSet (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference, const EncoderOptions& requested,
                std::vector<std::uint8_t>& stream, refine::Hierarchy& reconstruction,
                DecodedAttributes& reconstruction_attributes, CodecStatistics& statistics, std::string& error)
{
  const auto start = Clock::now ();
  clearOutputs (stream, reconstruction, reconstruction_attributes, statistics);
  const EncoderOptions options = surfaceOptionsOf (requested, reference ? reference->size () : 0);
  const bool chooses = choosesBaseScale (options);
  PreparedReference prepared;
  if (!prepareReference (reference, options, chooses, prepared, error))
    return false;
  EncoderOptions at_scale = options;
  if (chooses)
    at_scale.base_scale = 1.0;
  for (int step = 0;; ++step)
  {
    bool retry = false;
    if (!encodeAtScale (prepared, reference, at_scale, chooses, chooses && step < max_base_scale_steps, stream,
                        reconstruction, reconstruction_attributes, statistics, retry, error))
      return false;
    if (!retry)
      break;
    at_scale.base_scale *= std::exp2 (-1.0 / 3.0);
  }
  statistics.off_surface_points = offSurfaceOf (prepared, options.threads);
  if (requested.bound == ErrorBound::Points &&
      !appendPoints (*reference, prepared, requested, reconstruction, stream, statistics, error))
    return false;
  statistics.seconds = secondsSince (start);
  return true;
}

bool
decodePointSet (const std::uint8_t* data, std::size_t size, const DecoderOptions& options, refine::Hierarchy& result,
                CodecStatistics& statistics, std::string& error)
{
  DecodedAttributes attributes;
  DecoderOptions geometry = options;
  geometry.geometry_only = true;
  return decodePointSet (data, size, geometry, result, attributes, statistics, error);
}

bool
decodePointSet (const std::uint8_t* data, std::size_t size, const DecoderOptions& options, refine::Hierarchy& result,
                DecodedAttributes& attributes, CodecStatistics& statistics, std::string& error)
{
  DecodedPoints points;
  DecoderOptions surface = options;
  surface.points_layer = false;
  return decodePointSet (data, size, surface, result, attributes, points, statistics, error);
}

namespace {

/** \brief Empty when \a options can decode a points chunk, else why not (the chunk is coded against
 * the unfiltered surface with its final normals). */
std::string
checkPointsDecoding (const DecoderOptions& options)
{
  if (!refine::isIdentityGains (options.level_gains) || options.adaptive_levels > 0)
    return "a stream's points (format 7) are decoded without level gains or adaptive levels; decode its "
           "surface only (ppss_decode -surface; DecoderOptions::points_layer false) to filter or refine it";
  return {};
}

} // namespace

bool
decodePointSet (const std::uint8_t* data, std::size_t size, const DecoderOptions& requested, refine::Hierarchy& result,
                DecodedAttributes& attributes, DecodedPoints& points, CodecStatistics& statistics, std::string& error)
{
  const auto start = Clock::now ();
  result.clear ();
  attributes = DecodedAttributes ();
  points = DecodedPoints ();
  statistics = CodecStatistics ();
  DecoderOptions options = requested;
  const std::size_t wanted = options.max_level < 0 ? max_stream_levels : static_cast<std::size_t> (options.max_level);
  StreamHeader header;
  const std::uint8_t* base_payload = nullptr;
  std::size_t base_size = 0;
  std::vector<LevelPayload> levels;
  ChunkView spacing_chunk;
  AttributeChunks attribute_chunks;
  attribute_chunks.skip = options.geometry_only;
  if (!readStreamParts (data, size, wanted, header, base_payload, base_size, spacing_chunk, levels, attribute_chunks,
                        statistics, error))
    return false;
  const bool with_points = options.points_layer && header.hasPointsLayer () && !statistics.truncated &&
                           levels.size () == header.schedule.size ();
  if (with_points)
  {
    if (error = checkPointsDecoding (options); !error.empty ())
      return false;
    options.final_geometry = true; // the points' contexts see the final normals, as the encoder's did
    options.final_pass = false;
  }
  if (const std::string refused = checkAnnouncedPoints (header, levels, options); !refused.empty ())
  {
    error = refused;
    return false;
  }
  pcl::PointCloud<pcl::PointXYZ>::Ptr base;
  refine::SpacingMap spacing_map;
  if (!decodeBaseSet (header, base_payload, base_size, spacing_chunk, options.threads, base, spacing_map, error))
    return false;

  DecodePlan plan;
  plan.adaptive = options.adaptive_levels > 0;
  // Format 3 filters after moveBack, so that its result is filterHierarchy of the encoder's reconstruction.
  plan.filter_after = header.localSchedule () && !refine::isIdentityGains (options.level_gains);
  refine::Hierarchy decoded;
  refine::RefinementRun run;
  if (!decodeLevels (base, spacing_map, header, levels, options, plan, decoded, run, error))
    return false;
  if (header.localSchedule ())
    moveBack (decoded, header.box_min);
  if (header.hasAttributes () && !options.geometry_only &&
      !decodeAttributes (decoded, header, attribute_chunks, options.threads, attributes, error))
    return false;
  if (with_points && !detail::readPointsChunk (data, size, statistics.total_bytes, header, decoded, options.max_points,
                                               options.threads, points, statistics, error))
    return false;
  if (points.present && attributes.values.size () == decoded.points.size ())
    points.attributes = detail::rowsAt (attributes.values, points.nearest);
  if (plan.filter_after && !filterDecoded (decoded, header, options, plan, run.final_width, error))
    return false;
  if (plan.adaptive)
  {
    if (!refineDecodedAdaptively (decoded, header, options, run.final_width, result, error))
      return false;
    interpolateAdaptiveAttributes (result, header, levels.size (), options.threads, attributes);
  }
  else
    result = std::move (decoded);
  finishRates (statistics);
  statistics.seconds = secondsSince (start);
  return true;
}

bool
describeStream (const std::uint8_t* data, std::size_t size, StreamHeader& header, CodecStatistics& statistics,
                std::string& error)
{
  statistics = CodecStatistics ();
  const std::uint8_t* base_payload = nullptr;
  std::size_t base_size = 0;
  std::vector<LevelPayload> levels;
  ChunkView spacing_chunk;
  AttributeChunks attribute_chunks;
  if (!readStreamParts (data, size, max_stream_levels, header, base_payload, base_size, spacing_chunk, levels,
                        attribute_chunks, statistics, error))
    return false;
  if (header.hasPointsLayer () && !statistics.truncated && levels.size () == header.schedule.size ())
  {
    const ReadStatus status =
      detail::describePointsChunk (data, size, statistics.total_bytes, header, statistics, error);
    if (status == ReadStatus::Invalid)
    {
      error = "points chunk: " + error;
      return false;
    }
    if (status == ReadStatus::Truncated)
    {
      error.clear ();
      statistics.truncated = true;
    }
    else
      statistics.total_bytes += statistics.points_bytes;
  }
  finishRates (statistics);
  return true;
}

} // namespace codec
} // namespace pcl_ppss
