// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/base_set_coder.h>
#include <pcl_ppss/codec/local_hierarchy.h>
#include <pcl_ppss/codec/detail/byte_io.h>
#include <pcl_ppss/codec/detail/local_schedule.h>
#include <pcl_ppss/codec/detail/stream_common.h>
#include <pcl_ppss/codec/detail/stream_encoder.h>
#include <pcl_ppss/codec/detail/stream_format.h>
#include <pcl_ppss/mls/point_spacing.h>
#include <pcl_ppss/refine/base_selection.h>
#include <pcl_ppss/refine/level_schedule.h>
#include <pcl_ppss/refine/refinement.h>

#include <pcl/common/common.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

namespace pcl_ppss {
namespace codec {
namespace detail {

namespace {

/** \brief Empty when the attributes of \a options can be coded with \a reference, else why not. */
std::string
checkAttributeInput (const pcl::PointCloud<pcl::PointXYZ>& reference, const EncoderOptions& options)
{
  if (options.attribute_kind == AttributeKind::None)
    return {};
  if (options.attribute_kind != AttributeKind::Color && options.attribute_kind != AttributeKind::Intensity)
    return "unknown attribute kind";
  if (options.schedule != LevelSchedule::Local || options.kernel != mls::WeightKernel::Compact)
    return "attributes are coded with the local schedule and the compact kernel only (format 4)";
  if (options.attributes.channels != attributeChannels (options.attribute_kind) ||
      options.attributes.size () != reference.size ())
    return "the attribute table needs " + std::to_string (attributeChannels (options.attribute_kind)) +
           " channels and one row per point of the cloud (" + std::to_string (reference.size ()) + ")";
  for (const double bound : {options.color_error, options.chroma_error})
    if (!(bound >= 0.0 && bound <= 127.0) || bound != std::floor (bound))
      return "the colour bounds must be integers in 0..127";
  if (!(options.color_loss >= 0.0 && options.color_loss <= 20.0))
    return "the colour loss must be in 0..20 dB";
  if (options.attribute_kind == AttributeKind::Color)
    return {};
  if (!(std::isfinite (options.intensity_error) && options.intensity_error > 0.0 && options.intensity_error <= 1e20))
    return "the intensity bound must be in (0, 1e20]";
  for (const float v : options.attributes.values)
    if (!std::isfinite (v) || std::abs (static_cast<double> (v)) / (2.0 * options.intensity_error) > 0x1p38)
      return "an intensity is not finite or too large for its bound (|v| / (2 e) above 2^38)";
  return {};
}

/** \brief Empty when \a reference and \a options can be encoded, else why not. */
std::string
checkEncoderInput (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference, const EncoderOptions& options)
{
  if (std::string refused = checkReferencePoints (reference, "the cloud to encode", " (remove them first)");
      !refused.empty ())
    return refused;
  if (!(options.error_bound > 0.0 && options.error_bound < 1.0) ||
      !(options.base_error_bound >= 0.0 && options.base_error_bound < 1.0))
    return "the error bound must be in (0, 1) (a fraction of the bounding-box diagonal); got " +
           std::to_string (options.error_bound);
  if (options.max_rounds < 0 || options.max_rounds > 64)
    return "the plane rounds must be in 0..64; got " + std::to_string (options.max_rounds);
  if (options.levels < -1 || options.levels > static_cast<int> (max_stream_levels))
    return "the number of levels must be in 0.." + std::to_string (max_stream_levels) + " (or -1: derived)";
  if (!(std::isfinite (options.base_scale) && options.base_scale >= 0.0 && options.base_scale <= 16.0))
    return "the base scale must be in (0, 16] (or 0: chosen by the encoder)";
  if (options.bound == ErrorBound::Points &&
      (options.schedule != LevelSchedule::Local || options.kernel != mls::WeightKernel::Compact))
    return "a bound on the points needs the local schedule and the compact kernel (format 7)";
  if (!(std::isfinite (options.point_step) && options.point_step >= 0.0) ||
      !(options.surface_error_bound >= 0.0 && options.surface_error_bound < 1.0))
    return "the points grid's step must be finite and >= 0, the surface's error bound in [0, 1)";
  if (const auto& r = options.refine_region)
  {
    if (options.schedule != LevelSchedule::Local || options.kernel != mls::WeightKernel::Compact)
      return "a refine region needs the local schedule and the compact kernel (format 5)";
    if (const std::string region = detail::checkRefineRegion (*r); !region.empty ())
      return region;
  }
  return checkAttributeInput (*reference, options);
}

/** \brief The header's fields that R and the options fix (the base set and the schedule come later).
 * \return false (\a error set) when R has no extent */
bool
startHeader (const pcl::PointCloud<pcl::PointXYZ>& reference, const EncoderOptions& options, bool local,
             StreamHeader& header, std::string& error)
{
  header.input_points = reference.size ();
  pcl::PointXYZ lo, hi;
  pcl::getMinMax3D (reference, lo, hi);
  header.box_min = lo.getVector3fMap ().cast<double> ();
  header.box_max = hi.getVector3fMap ().cast<double> ();
  const double diagonal = header.diagonal ();
  if (!(diagonal > 0.0))
  {
    error = "the cloud to encode has no extent (all points equal)";
    return false;
  }
  header.error_bound = options.error_bound;
  header.displacement_step = 2.0 * options.error_bound * diagonal;
  const double base_bound = options.base_error_bound > 0.0 ? options.base_error_bound : options.error_bound;
  header.grid_step = 2.0 * base_bound * diagonal / std::sqrt (3.0);
  header.polynomial_order = static_cast<std::uint8_t> (options.polynomial_order);
  header.max_rounds = static_cast<std::uint8_t> (std::min (std::max (options.max_rounds, 0), 255));
  header.context_mode = options.context_mode;
  header.cutoff = options.cutoff;
  header.version =
    options.kernel == mls::WeightKernel::Compact ? (local ? stream_version : std::uint16_t{2}) : oldest_stream_version;
  header.final_h = 0.0;
  if (options.attribute_kind != AttributeKind::None)
  {
    header.version = stream_version; // attributes come with the local schedule and the compact kernel
    header.flags = static_cast<std::uint16_t> (options.attribute_kind);
    if (options.attribute_kind == AttributeKind::Color)
    {
      header.luma_error = static_cast<std::uint8_t> (options.color_error);
      header.chroma_error = static_cast<std::uint8_t> (options.chroma_error);
    }
    else
      header.intensity_error = options.intensity_error;
  }
  if (options.refine_region)
  {
    header.flags |= refine_region_flag;
    header.region = *options.refine_region;
  }
  if (options.bound == ErrorBound::Points)
    header.flags |= points_layer_flag; // the local schedule's version, 8, holds it
  return true;
}

/** \brief R's points measureReconstruction samples: a hole share of 2% is then known within about
 * +-0.14% (one standard error), in about 0.03 s on the bunny (20,000: 0.06 s). */
constexpr std::size_t coverage_samples = 10000;

/** \brief What to change when the schedule cannot be coded: a base grid (error bound x D) coarser
 * than the cloud's spacing merges the base set into a few points, whose spacing then gives h_0 (a
 * cloud of parts far apart, whose D dwarfs its detail); else rho_0 and h_0 themselves. */
std::string
scheduleRemedy (double grid_step, double spacing, double error_bound)
{
  char text[256];
  if (grid_step > 0.5 * spacing)
    std::snprintf (text, sizeof text,
                   "the base grid step %g (the error bound x D) is coarser than the cloud's spacing %g: give a "
                   "smaller error bound (ppss_encode -error %.1g or less)",
                   grid_step, spacing, error_bound * 0.5 * spacing / grid_step);
  else
    std::snprintf (text, sizeof text,
                   "give the sampling interval rho_0 and the base width (ppss_encode -rho, -base_width) or fewer "
                   "levels");
  return text;
}

/** \brief rho_0 of the encoder's schedule: the option, or default_rho0_over_spacing x R's spacing. */
double
firstInterval (const EncoderOptions& options, double spacing)
{
  return options.sampling_interval > 0.0 ? options.sampling_interval
                                         : localFirstInterval (spacing, baseScaleOf (options));
}

} // namespace

double
baseScaleOf (const EncoderOptions& options)
{
  return options.base_scale > 0.0 ? options.base_scale : 1.0;
}

bool
prepareReference (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference, const EncoderOptions& options,
                  bool measure_coverage, PreparedReference& prepared, std::string& error)
{
  if (const std::string invalid = checkEncoderInput (reference, options); !invalid.empty ())
  {
    error = invalid;
    return false;
  }
  prepared.local = options.schedule == LevelSchedule::Local && options.kernel == mls::WeightKernel::Compact;
  if (!startHeader (*reference, options, prepared.local, prepared.header, error))
    return false;
  prepared.origin = prepared.local ? prepared.header.box_min : Eigen::Vector3d::Zero ();
  prepared.cloud = prepared.local ? shiftedCloud (*reference, prepared.origin) : reference;
  prepared.spacing = mls::estimateSurfaceSpacing (*prepared.cloud, options.threads);
  if (!(prepared.spacing > 0.0))
  {
    error = "cannot estimate the point spacing of the cloud to encode";
    return false;
  }
  const bool noise = !(options.reference_width > 0.0);
  if (prepared.local || noise)
    prepared.grid = std::make_unique<mls::CellGrid> (referenceGridOf (*prepared.cloud, prepared.spacing));
  if (noise)
    prepared.noise = relativeNoise (*prepared.cloud, *prepared.grid, prepared.spacing);
  if (measure_coverage && prepared.local)
    prepared.coverage = refine::coverageSitesOf (*prepared.cloud, prepared.spacing, coverage_samples);
  return true;
}

double
baseWidthOf (const EncoderOptions& options, double spacing)
{
  return options.base_width > 0.0 ? options.base_width : localBaseWidth (spacing, baseScaleOf (options));
}

std::vector<std::size_t>
firstPointPerCube (const pcl::PointCloud<pcl::PointXYZ>& cloud, double side)
{
  struct Entry
  {
    std::array<std::int64_t, 3> cube;
    std::size_t index;
  };
  std::vector<Entry> entries (cloud.size ());
  for (std::size_t i = 0; i < cloud.size (); ++i)
  {
    const Eigen::Vector3d p = cloud[i].getVector3fMap ().cast<double> () / side;
    entries[i] = {{static_cast<std::int64_t> (std::floor (p.x ())), static_cast<std::int64_t> (std::floor (p.y ())),
                   static_cast<std::int64_t> (std::floor (p.z ()))},
                  i};
  }
  std::sort (entries.begin (), entries.end (),
             [] (const Entry& a, const Entry& b) { return a.cube != b.cube ? a.cube < b.cube : a.index < b.index; });
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < entries.size (); ++i)
    if (i == 0 || entries[i].cube != entries[i - 1].cube)
      kept.push_back (entries[i].index);
  std::sort (kept.begin (), kept.end ());
  return kept;
}

namespace {

/** \brief The points the base sampler tests: R itself up to
 * largest_undecimated_base_scale, else the first point per cube of side R's \a spacing x (scale /
 * that): the plane tests then hold as many points as at that scale instead of growing with the width's
 * square (a preview's scale 11 gathered 13x the points of scale 3, 4 minutes on a 112K-point room).
 * \a subset receives the kept points' indices in R (empty: all of R). */
pcl::PointCloud<pcl::PointXYZ>::ConstPtr
samplingCloudOf (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud, const EncoderOptions& options, double spacing,
                 std::vector<std::size_t>& subset)
{
  subset.clear ();
  if (!(spacing > 0.0))
    return cloud;
  // The scale as given (a width's quotient would put scale 3 a rounding error above 3).
  const double scale =
    options.base_width > 0.0 ? options.base_width / (default_base_width_over_spacing * spacing) : baseScaleOf (options);
  if (!(scale > largest_undecimated_base_scale * (1.0 + 1e-9)))
    return cloud;
  subset = firstPointPerCube (*cloud, spacing * scale / largest_undecimated_base_scale);
  return pointsAt (*cloud, subset);
}

} // namespace

bool
sampleBaseSet (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud, const EncoderOptions& options, double spacing,
               std::vector<std::size_t>& base_indices, std::string& error)
{
  refine::BaseSelectionOptions sampler;
  sampler.h = baseWidthOf (options, spacing);
  std::vector<std::size_t> subset;
  const pcl::PointCloud<pcl::PointXYZ>::ConstPtr tested = samplingCloudOf (cloud, options, spacing, subset);
  sampler.max_normal_deviation = options.max_normal_deviation;
  sampler.seed = options.seed;
  sampler.cutoff = options.cutoff;
  sampler.kernel = options.kernel;
  sampler.threads = options.threads;
  sampler.progress = ProgressSpan (options.progress, 0, 150).callback ();
  refine::BaseSelectionStatistics sampled;
  if (refine::selectBaseSet (tested, sampler, base_indices, sampled, error) != refine::BaseSelectionStatus::Ok)
  {
    error = "the base set cannot be sampled: " + error;
    return false;
  }
  if (!subset.empty ())
    for (std::size_t& i : base_indices)
      i = subset[i];
  std::sort (base_indices.begin (), base_indices.end ());
  if (base_indices.size () < 3)
  {
    error = "the base sampler kept " + std::to_string (base_indices.size ()) + " points (at least 3 are needed)";
    return false;
  }
  return true;
}

void
keepBaseWithinRegion (const pcl::PointCloud<pcl::PointXYZ>& cloud, const EncoderOptions& options, double spacing,
                      const Eigen::Vector3d& origin, std::vector<std::size_t>& base_indices)
{
  if (!options.refine_region)
    return;
  const RefineRegion& region = *options.refine_region;
  const double reach = region.margin * firstInterval (options, spacing);
  const Eigen::Vector2d lo = region.min - origin.head<2> (), hi = region.max - origin.head<2> ();
  std::vector<std::size_t> kept;
  kept.reserve (base_indices.size ());
  for (const auto index : base_indices)
  {
    const Eigen::Vector2d p (cloud[index].x, cloud[index].y);
    if ((lo - p).maxCoeff () <= reach && (p - hi).maxCoeff () <= reach)
      kept.push_back (index);
  }
  if (kept.size () >= 3)
    base_indices.swap (kept);
}

bool
quantizeBaseSet (const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<std::size_t>& base_indices,
                 const Eigen::Vector3d& origin, StreamHeader& header, std::vector<std::uint64_t>& cells,
                 pcl::PointCloud<pcl::PointXYZ>::Ptr& base, std::string& error)
{
  QuantizationGrid grid;
  if (!makeQuantizationGrid (header.box_min, header.box_max, header.grid_step, grid, error))
    return false;
  grid.origin -= origin;
  header.grid_depth = static_cast<std::uint8_t> (grid.depth);
  std::vector<Eigen::Vector3d> base_positions;
  base_positions.reserve (base_indices.size ());
  for (const auto index : base_indices)
    base_positions.push_back (cloud[index].getVector3fMap ().cast<double> ());
  cells = quantizeToCells (base_positions, grid);
  base = cellsToCloud (cells, grid);
  header.base_points = static_cast<std::uint32_t> (base->size ());
  if (base->size () < 3)
  {
    error = "the quantized base set has fewer than 3 distinct points; use a smaller error bound";
    return false;
  }
  return true;
}

bool
fixSchedule (const pcl::PointCloud<pcl::PointXYZ>& base, const mls::CellGrid* reference_grid, double spacing,
             const EncoderOptions& options, bool local, StreamHeader& header, SpacingCodes& spacing_codes,
             refine::SpacingMap& spacing_map, std::string& error)
{
  // The base set's spacing: the local schedule's map takes the one its decoder repeats; h_0 (unless
  // given, and written in the header) the one a few far base points do not inflate.
  const bool derived_h0 = !(options.gaussian_width > 0.0);
  const mls::SpacingEstimates base_spacings =
    local || derived_h0 ? mls::estimateSpacings (base, options.threads) : mls::SpacingEstimates ();
  const double base_spacing = local ? base_spacings.mean : 0.0;
  const double h0 = derived_h0 ? mls::default_h_over_spacing * base_spacings.without_far : options.gaussian_width;
  const double rho0 = firstInterval (options, spacing);
  int levels = options.levels;
  if (local)
  {
    spacing_codes = localScheduleCodes (*reference_grid, base, spacing);
    spacing_map = spacingMapOf (base, base_spacing, spacing_codes, header);
    if (levels < 0)
      levels = localLevelCount (rho0, spacing_codes);
  }
  else if (levels < 0)
    levels = 3;
  header.schedule = refine::halvingSchedule (levels, rho0, h0);
  if (const std::string invalid = checkHeaderFields (header); !invalid.empty ())
  {
    error = "the encoder's parameters cannot be coded: invalid header: " + invalid + "; " +
            scheduleRemedy (header.grid_step, spacing, header.error_bound);
    return false;
  }
  return true;
}

bool
encodeLevels (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& base, const PreparedReference& reference,
              const refine::SpacingMap& spacing_map, const EncoderOptions& options, const StreamHeader& header,
              LevelEncoders& coders, refine::Hierarchy& reconstruction, CodecStatistics& statistics, std::string& error)
{
  refine::RefinementSettings settings = refinementSettingsOf (header, header.schedule.size (), options.threads);
  const double spacing = reference.spacing, noise = reference.noise;
  const double error_abs = options.error_bound * header.diagonal ();
  statistics.relative_noise = noise;
  statistics.reference_width =
    options.reference_width > 0.0 ? options.reference_width : referenceWidthFor (error_abs, spacing, noise);
  settings.reference_width = statistics.reference_width;
  settings.interpolate_reference = options.reference_surface == ReferenceSurface::Points;
  statistics.interpolated_reference = settings.interpolate_reference;
  if (reference.local)
  {
    setLocalSchedule (settings, spacing_map, header);
    if (!(options.reference_width > 0.0))
      settings.reference_width_at = localReferenceWidths (spacing_map, error_abs, noise);
  }
  settings.hook = [&coders] (const refine::InsertionContext& insertion, double delta) {
    return coders.place (insertion, delta);
  };
  settings.progress = ProgressSpan (options.progress, 150, 1000).callback ();
  refine::RefinementRun run;
  if (!refine::refineBaseSet (base, viewpointHints (*base), reference.cloud, settings, run, reconstruction, error))
  {
    error = "refinement failed: " + error;
    return false;
  }
  return true;
}

void
writeStream (const StreamHeader& header, const std::vector<std::uint64_t>& cells, const SpacingCodes* spacing_codes,
             LevelEncoders& coders, const AttributePayloads* attributes, std::vector<std::uint8_t>& stream,
             CodecStatistics& statistics)
{
  writeHeader (header, stream);
  statistics.header_bytes = stream.size ();
  writeChunk (base_chunk_tag, encodeCells (cells, header.grid_depth, header.adaptation ()), stream);
  statistics.base_bytes = stream.size () - statistics.header_bytes;
  if (attributes)
  {
    writeChunk (detail::attribute_chunk_tag, attributes->base, stream);
    statistics.base_attribute_bytes = statistics.attribute_bytes =
      stream.size () - statistics.header_bytes - statistics.base_bytes;
  }
  if (spacing_codes)
  {
    const std::size_t before = stream.size ();
    writeChunk (spacing_chunk_tag, encodeSpacingCodes (*spacing_codes, header.adaptation ()), stream);
    statistics.spacing_bytes = stream.size () - before;
  }
  for (std::size_t level = 0; level < header.schedule.size (); ++level)
  {
    coders.encoders[level]->finish ();
    const auto& coded = coders.coded[level];
    std::vector<std::uint8_t> payload;
    payload.reserve (level_payload_prefix + coded.size ());
    ByteWriter counts (payload);
    counts.u32 (coders.symbols[level]);
    counts.u32 (coders.points[level]);
    counts.bytes (coded.data (), coded.size ());
    const std::size_t before = stream.size ();
    writeChunk (level_chunk_tag, payload, stream);
    LevelCodeStatistics level_statistics;
    level_statistics.rho = header.schedule[level].rho;
    level_statistics.h = header.schedule[level].h;
    level_statistics.symbols = coders.symbols[level];
    level_statistics.points = coders.points[level];
    level_statistics.bytes = stream.size () - before;
    if (attributes)
    {
      writeChunk (detail::attribute_chunk_tag, attributes->levels[level], stream);
      level_statistics.attribute_bytes = stream.size () - before - level_statistics.bytes;
      statistics.attribute_bytes += level_statistics.attribute_bytes;
    }
    statistics.levels.push_back (level_statistics);
  }
}

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
