// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/detail/base_scale.h>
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
using detail::checkAnnouncedPoints;
using detail::choosesBaseScale;
using detail::ChunkView;
using detail::clearOutputs;
using detail::decodeAttributes;
using detail::decodeBaseSet;
using detail::decodeLevels;
using detail::DecodePlan;
using detail::encodeAtScale;
using detail::filterDecoded;
using detail::finishRates;
using detail::interpolateAdaptiveAttributes;
using detail::LevelPayload;
using detail::moveBack;
using detail::noiseFit;
using detail::PreparedReference;
using detail::prepareReference;
using detail::ReadStatus;
using detail::readStreamParts;
using detail::refineDecodedAdaptively;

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
