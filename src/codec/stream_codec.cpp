// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/base_set_coder.h>
#include <pcl_ppss/codec/detail/byte_io.h>
#include <pcl_ppss/codec/detail/points_chunk.h>
#include <pcl_ppss/codec/detail/range_coder.h>
#include <pcl_ppss/codec/detail/stream_format.h>
#include <pcl_ppss/codec/displacement_predictor.h>
#include <pcl_ppss/codec/spacing_coder.h>
#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/refine/coverage.h>
#include <pcl_ppss/mls/cloud_positions.h>
#include <pcl_ppss/mls/fit_residuals.h>
#include <pcl_ppss/mls/mls_projection.h>
#include <pcl_ppss/mls/point_spacing.h>
#include <pcl_ppss/refine/adaptive_refinement.h>
#include <pcl_ppss/refine/band_filter.h>
#include <pcl_ppss/refine/base_selection.h>
#include <pcl_ppss/refine/level_attributes.h>
#include <pcl_ppss/refine/level_schedule.h>
#include <pcl_ppss/refine/refinement.h>
#include <pcl_ppss/refine/spacing_map.h>

#include <pcl/common/common.h>
#include <pcl/kdtree/kdtree_flann.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

namespace pcl_ppss {
namespace codec {

using detail::base_chunk_tag;
using detail::ByteWriter;
using detail::checkHeaderFields;
using detail::level_chunk_tag;
using detail::level_payload_prefix;
using detail::LevelPayload;
using detail::parseLevelPayload;
using detail::RangeDecoder;
using detail::RangeEncoder;
using detail::readChunk;
using detail::readHeader;
using detail::ReadStatus;
using detail::spacing_chunk_tag;
using detail::writeChunk;
using detail::writeHeader;

namespace {

using Clock = std::chrono::steady_clock;

/** \brief refine::BuildOptions::settled_ratio of the local schedule: a step keeps nothing where
 * t >= 2 rho, and the spacing map changes by about a quarter octave (19%) over a base spacing, more
 * than a level's h at the steps where points settle. */
constexpr double settled_ratio = 2.2;

double
secondsSince (Clock::time_point start)
{
  return std::chrono::duration<double> (Clock::now () - start).count ();
}

/** \brief Fills the rates of \a statistics from its byte and point counts. */
void
finishRates (CodecStatistics& statistics)
{
  std::size_t level_bytes = 0, inserted = 0;
  for (auto& level : statistics.levels)
  {
    level.bits_per_displacement =
      level.points > 0 ? 8.0 * static_cast<double> (level.bytes) / static_cast<double> (level.points) : 0.0;
    level_bytes += level.bytes;
    inserted += level.points;
  }
  statistics.output_points = statistics.base_points + inserted;
  statistics.mean_bits_per_displacement =
    inserted > 0 ? 8.0 * static_cast<double> (level_bytes) / static_cast<double> (inserted) : 0.0;
  statistics.bits_per_input_point = statistics.input_points > 0 ? 8.0 * static_cast<double> (statistics.total_bytes) /
                                                                    static_cast<double> (statistics.input_points)
                                                                : 0.0;
  statistics.bits_per_output_point = statistics.output_points > 0 ? 8.0 * static_cast<double> (statistics.total_bytes) /
                                                                      static_cast<double> (statistics.output_points)
                                                                  : 0.0;
  statistics.guaranteed_error = 0.5 * statistics.displacement_step;
  statistics.base_guaranteed_error = 0.5 * std::sqrt (3.0) * statistics.grid_step;
}

/** \brief The refinement both sides run: same schedule, fits and final pass; only the hook and the
 * reference differ. */
refine::RefinementSettings
refinementSettingsOf (const StreamHeader& header, std::size_t levels, unsigned int threads)
{
  refine::RefinementSettings settings;
  // An empty schedule means "halving from h_0" to the refinement: the level count and h_0 say it is none.
  settings.schedule.assign (header.schedule.begin (), header.schedule.begin () + static_cast<long> (levels));
  settings.levels = static_cast<int> (levels);
  if (!header.schedule.empty ())
  {
    settings.h0 = header.schedule.front ().h;
    settings.rho0 = header.schedule.front ().rho;
  }
  settings.mls.order = header.polynomial_order;
  settings.mls.cutoff = header.cutoff;
  settings.mls.kernel = header.kernel ();
  settings.mls.max_rounds = header.max_rounds;
  settings.final_width = header.final_h;
  settings.fit_normals = header.fitNormals ();
  settings.threads = threads;
  return settings;
}

/** \brief The decoded base set: the cells' grid points, in Morton order. */
pcl::PointCloud<pcl::PointXYZ>::Ptr
cellsToCloud (const std::vector<std::uint64_t>& codes, const QuantizationGrid& grid)
{
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  cloud->reserve (codes.size ());
  for (const auto code : codes)
  {
    const Eigen::Vector3f p = grid.position (mortonCell (code, grid.depth));
    cloud->push_back (pcl::PointXYZ (p.x (), p.y (), p.z ()));
  }
  return cloud;
}

/** \brief \a cloud moved by -\a origin (float: exact for points near the origin's own floats). */
pcl::PointCloud<pcl::PointXYZ>::Ptr
shiftedCloud (const pcl::PointCloud<pcl::PointXYZ>& cloud, const Eigen::Vector3d& origin)
{
  auto out = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  out->reserve (cloud.size ());
  for (const auto& p : cloud)
  {
    const Eigen::Vector3d x = p.getVector3fMap ().cast<double> () - origin;
    out->push_back (
      pcl::PointXYZ (static_cast<float> (x.x ()), static_cast<float> (x.y ()), static_cast<float> (x.z ())));
  }
  return out;
}

/** \brief Format 3 works relative to the box's corner, so that a cloud at UTM-like coordinates is coded
 * exactly as the same cloud at the origin (float levels there would be rounded to the offset's float
 * step at every level); its points are moved back once, at the end. */
void
moveBack (refine::Hierarchy& hierarchy, const Eigen::Vector3d& origin)
{
  for (auto& p : hierarchy.points)
  {
    const Eigen::Vector3d x = p.getVector3fMap ().cast<double> () + origin;
    p.x = static_cast<float> (x.x ());
    p.y = static_cast<float> (x.y ());
    p.z = static_cast<float> (x.z ());
  }
}

/** \brief The header's share of the statistics (sizes and rates come later). */
void
describeHeader (const StreamHeader& header, CodecStatistics& statistics)
{
  statistics.input_points = header.input_points;
  statistics.base_points = header.base_points;
  statistics.levels_in_stream = static_cast<int> (header.schedule.size ());
  statistics.diagonal = header.diagonal ();
  statistics.error_bound = header.error_bound;
  statistics.displacement_step = header.displacement_step;
  statistics.grid_step = header.grid_step;
  statistics.local_schedule = header.localSchedule ();
}

/** \brief The points of \a cloud in double, in order. */
std::vector<Eigen::Vector3d>
sitesOf (const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  std::vector<Eigen::Vector3d> sites;
  sites.reserve (cloud.size ());
  for (const auto& p : cloud)
    sites.push_back (p.getVector3fMap ().cast<double> ());
  return sites;
}

/** \brief The fits relativeNoise measures R's noise with: R's MLS surface at h = 2 s. */
mls::MLSParameters
noiseFit (double spacing)
{
  mls::MLSParameters params;
  params.h = mls::default_h_over_spacing * spacing;
  return params;
}

/** \brief The one cell grid over R that the encoder's own measures of R share (relativeNoise,
 * localScheduleCodes), of the noise fits' search radius: the order of relativeNoise's sums is the
 * grid's, and localSpacings' k-th distance does not depend on the order. */
mls::CellGrid
referenceGridOf (const pcl::PointCloud<pcl::PointXYZ>& reference, double spacing)
{
  return mls::CellGrid (mls::positionsOf (reference), noiseFit (spacing).searchRadius ());
}

/** \brief The local schedule of a format-3 stream, as the decoder will read it: at each decoded base
 * point, the sampling interval at which R's local density is reached there (R's local spacing x
 * rho_over_level_spacing). \a grid: referenceGridOf R. */
SpacingCodes
localScheduleCodes (const mls::CellGrid& grid, const pcl::PointCloud<pcl::PointXYZ>& base, double spacing)
{
  std::vector<double> interval =
    refine::localSpacings (grid, sitesOf (base), refine::local_spacing_neighbours, 2.0 * spacing);
  for (double& value : interval)
    value *= rho_over_level_spacing;
  return quantizeSpacings (interval);
}

/** \brief R's noise relative to its spacing s: the RMS distance from up to 2,000 evenly strided points
 * of R to R's MLS surface at h = 2 s (mls::default_h_over_spacing), over s (docs/DESIGN.md 5.1).
 * \a grid: referenceGridOf R. */
double
relativeNoise (const pcl::PointCloud<pcl::PointXYZ>& cloud, const mls::CellGrid& grid, double spacing)
{
  const mls::MLSParameters params = noiseFit (spacing);
  constexpr std::size_t samples = 2000;
  const std::size_t stride = std::max<std::size_t> (1, cloud.size () / samples);
  mls::Neighbourhood neighbours;
  double sum2 = 0.0;
  std::size_t count = 0;
  for (std::size_t k = 0; k < cloud.size (); k += stride)
  {
    const Eigen::Vector3d r = cloud[k].getVector3fMap ().cast<double> ();
    grid.gather (r, params.searchRadius (), neighbours);
    const mls::MLSResult on_r = mls::projectPoint (r, neighbours, params);
    if (!on_r.valid ())
      continue;
    sum2 += (on_r.point - r).squaredNorm ();
    ++count;
  }
  return count > 0 ? std::sqrt (sum2 / static_cast<double> (count)) / spacing : 0.0;
}

/** \brief The map both sides interpolate from the decoded base set and its codes: nodes about one
 * base spacing apart (\a base_spacing: mls::estimatePointSpacing (base)), on a lattice anchored at the
 * box's corner (so it moves with the cloud). */
refine::SpacingMap
spacingMapOf (const pcl::PointCloud<pcl::PointXYZ>& base, double base_spacing, const SpacingCodes& codes,
              const StreamHeader& header)
{
  // The base set is relative to the box's corner (moveBack), so the lattice's origin is zero.
  double step = base_spacing;
  if (!(step > 0.0))
    step = header.diagonal () / 64.0;
  return refine::SpacingMap (sitesOf (base), spacingValues (codes), step, Eigen::Vector3d::Zero ());
}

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

/** \brief A step is coded while the points it adds are at least this share of the points it projects. */
constexpr double least_level_yield = 0.25;

/** \brief Steps of the local schedule, with the base points as samples of the surface: a step of
 * interval rho projects the points where t < settled_ratio x rho and adds about 3 x
 * refine::densityKeepFraction (t, rho) points per point there (a full step has 4x the points of the
 * one before). Steps are added while that yield is at least least_level_yield (at least 1 step): on an
 * evenly sampled cloud the step after R's density would project every point for a few percent of
 * new ones. */
int
localLevelCount (double rho0, const SpacingCodes& codes)
{
  const std::vector<double> values = spacingValues (codes);
  int levels = 1;
  for (double rho = 0.5 * rho0; levels < static_cast<int> (max_stream_levels); rho *= 0.5)
  {
    double added = 0.0, projected = 0.0;
    for (const double t : values)
      if (t < settled_ratio * rho)
      {
        projected += 1.0;
        added += 3.0 * std::clamp (refine::densityKeepFraction (t, rho), 0.0, 1.0);
      }
    if (!(projected > 0.0) || added < least_level_yield * projected)
      break;
    ++levels;
  }
  return levels;
}

/** \brief The map's target within the header's refine region, +infinity beyond: a step of interval
 * rho_j adds no point, and projects none, farther than margin x rho_j from the region's box in x or y
 * (positions relative to the box's corner, as the levels are built). */
refine::TargetSpacing
targetWithinRegion (refine::TargetSpacing inside, const StreamHeader& header)
{
  const Eigen::Vector2d corner = header.box_min.head<2> ();
  const Eigen::Vector2d lo = header.region.min - corner, hi = header.region.max - corner;
  std::vector<double> margins;
  for (const auto& level : header.schedule)
    margins.push_back (header.region.margin * level.rho);
  return [inside = std::move (inside), lo, hi, margins] (const refine::SpacingQuery& q) {
    const double margin = margins[q.level < 0 ? 0 : std::min<std::size_t> (q.level, margins.size () - 1)];
    for (int k = 0; k < 2; ++k)
      if (lo[k] - q.position[k] > margin || q.position[k] - hi[k] > margin)
        return std::numeric_limits<double>::infinity ();
    return inside (q);
  };
}

/** \brief The refinement's schedule-dependent settings on both sides: the map as the target (within
 * the refine region, when the header has one), settled points not projected, thinning after packing. */
void
setLocalSchedule (refine::RefinementSettings& settings, const refine::SpacingMap& map, const StreamHeader& header)
{
  settings.target_spacing = map.target ();
  if (header.hasRefineRegion () && !header.schedule.empty ())
    settings.target_spacing = targetWithinRegion (settings.target_spacing, header);
  settings.settled_ratio = settled_ratio;
  settings.thin_after_packing = true;
  settings.local_widths = true;
}

/** \brief A chunk's payload inside the stream's bytes. */
struct ChunkView
{
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

/** \brief A format-4 stream's attribute chunks: read (every CRC checked) or skipped by their length. */
struct AttributeChunks
{
  bool skip = false; ///< DecoderOptions::geometry_only: skip them (no CRC check)
  ChunkView base;
  std::vector<ChunkView> levels; ///< of the levels whose attribute chunk is complete (none when skipped)
};

/** \brief The attribute chunk at \a position (read, or skipped when \a chunks.skip), its size in \a bytes. */
ReadStatus
readAttributeChunk (const std::uint8_t* data, std::size_t size, std::size_t& position, const AttributeChunks& chunks,
                    ChunkView& view, std::size_t& bytes, std::string& error)
{
  const std::size_t start = position;
  const ReadStatus status =
    chunks.skip ? detail::skipChunk (data, size, position, detail::attribute_chunk_tag, error)
                : readChunk (data, size, position, detail::attribute_chunk_tag, view.data, view.size, error);
  bytes = position - start;
  return status;
}

/** \brief The level chunks after the base set's chunks, up to \a wanted, each followed by its attribute
 * chunk in format 4; stops at a cut (statistics.truncated), keeping a level whose attribute chunk is cut. */
bool
readLevelChunks (const std::uint8_t* data, std::size_t size, std::size_t wanted, const StreamHeader& header,
                 std::size_t& position, std::vector<LevelPayload>& levels, AttributeChunks& attributes,
                 CodecStatistics& statistics, std::string& error)
{
  for (std::size_t level = 0; level < std::min (wanted, header.schedule.size ()); ++level)
  {
    const std::size_t chunk_start = position;
    const std::uint8_t* payload = nullptr;
    std::size_t payload_size = 0;
    std::string chunk_error;
    const ReadStatus status = readChunk (data, size, position, level_chunk_tag, payload, payload_size, chunk_error);
    if (status == ReadStatus::Truncated)
    {
      statistics.truncated = true;
      break;
    }
    LevelPayload parsed;
    if (status == ReadStatus::Invalid || !parseLevelPayload (payload, payload_size, parsed, chunk_error))
    {
      error = "level " + std::to_string (level + 1) + ": " + chunk_error;
      return false;
    }
    levels.push_back (parsed);
    LevelCodeStatistics level_statistics;
    level_statistics.rho = header.schedule[level].rho;
    level_statistics.h = header.schedule[level].h;
    level_statistics.symbols = parsed.symbols;
    level_statistics.points = parsed.points;
    level_statistics.bytes = position - chunk_start;
    statistics.levels.push_back (level_statistics);
    if (!header.hasAttributes ())
      continue;
    ChunkView view;
    const ReadStatus attribute_status = readAttributeChunk (data, size, position, attributes, view,
                                                            statistics.levels.back ().attribute_bytes, chunk_error);
    if (attribute_status == ReadStatus::Truncated)
    { // the level's geometry is complete: it is decoded, its attributes and the later levels are not
      statistics.levels.back ().attribute_bytes = 0;
      statistics.truncated = true;
      break;
    }
    if (attribute_status == ReadStatus::Invalid)
    {
      error = "level " + std::to_string (level + 1) + " attributes: " + chunk_error;
      return false;
    }
    statistics.attribute_bytes += statistics.levels.back ().attribute_bytes;
    if (!attributes.skip)
      attributes.levels.push_back (view);
  }
  return true;
}

/** \brief The parts of a stream before decoding: header, base chunk (and its attribute chunk, format 4),
 * spacing chunk (format 3 and 4) and up to \a wanted complete level chunks, every CRC checked (but those
 * of skipped attribute chunks), with their sizes in \a statistics (truncated set when a level chunk is
 * cut). False (\a error set) where decodePointSet must refuse the stream. */
bool
readStreamParts (const std::uint8_t* data, std::size_t size, std::size_t wanted, StreamHeader& header,
                 const std::uint8_t*& base_payload, std::size_t& base_size, ChunkView& spacing,
                 std::vector<LevelPayload>& levels, AttributeChunks& attributes, CodecStatistics& statistics,
                 std::string& error)
{
  levels.clear ();
  attributes.levels.clear ();
  if (data == nullptr && size > 0)
  {
    error = "no data";
    return false;
  }
  std::size_t position = 0;
  const ReadStatus header_status = readHeader (data, size, header, position, error);
  if (header_status != ReadStatus::Ok)
  {
    if (header_status == ReadStatus::Truncated)
      error = "truncated stream: " + error;
    return false;
  }
  describeHeader (header, statistics);
  statistics.header_bytes = position;
  ReadStatus status = readChunk (data, size, position, base_chunk_tag, base_payload, base_size, error);
  if (status != ReadStatus::Ok)
  {
    error = (status == ReadStatus::Truncated ? "truncated stream: " : "base set: ") + error;
    return false;
  }
  statistics.base_bytes = position - statistics.header_bytes;
  if (header.hasAttributes () &&
      (status = readAttributeChunk (data, size, position, attributes, attributes.base, statistics.base_attribute_bytes,
                                    error)) != ReadStatus::Ok)
  {
    error = (status == ReadStatus::Truncated ? "truncated stream: " : "base set attributes: ") + error;
    return false;
  }
  statistics.attribute_bytes = statistics.base_attribute_bytes;
  spacing = ChunkView ();
  if (header.localSchedule ())
  {
    const std::size_t chunk_start = position;
    status = readChunk (data, size, position, spacing_chunk_tag, spacing.data, spacing.size, error);
    if (status != ReadStatus::Ok)
    {
      error = (status == ReadStatus::Truncated ? "truncated stream: " : "spacing chunk: ") + error;
      return false;
    }
    statistics.spacing_bytes = position - chunk_start;
  }
  if (!readLevelChunks (data, size, wanted, header, position, levels, attributes, statistics, error))
    return false;
  statistics.total_bytes = position;
  return true;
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
  if (!reference || reference->size () < 16)
    return "the cloud to encode needs at least 16 finite points (got " +
           std::to_string (reference ? reference->size () : 0) + ")";
  for (const auto& p : *reference)
    if (!std::isfinite (p.x) || !std::isfinite (p.y) || !std::isfinite (p.z))
      return "the cloud to encode has non-finite points (remove them first)";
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

/** \brief EncoderOptions::base_scale as one encoding uses it: 1 when the encoder chooses. */
double
baseScaleOf (const EncoderOptions& options)
{
  return options.base_scale > 0.0 ? options.base_scale : 1.0;
}

/** \brief R's points measureReconstruction samples: a hole share of 2% is then known within about
 * +-0.14% (one standard error), in about 0.03 s on the bunny (20,000: 0.06 s). */
constexpr std::size_t coverage_samples = 10000;

/** \brief R as every encoding of it uses it, whatever the base scale: prepared once per cloud
 * (prepareReference), read by each encodeAtScale. */
struct PreparedReference
{
  bool local = false;  ///< the local schedule (format 3 and later); format 1 has no spacing chunk
  StreamHeader header; ///< the fields R and the options fix (startHeader)
  Eigen::Vector3d origin = Eigen::Vector3d::Zero (); ///< the box's corner with the local schedule (moveBack)
  pcl::PointCloud<pcl::PointXYZ>::ConstPtr cloud;    ///< R relative to origin
  double spacing = 0.0;                              ///< R's mean spacing
  /** \brief referenceGridOf R, shared by the encoder's own measures of R (its local spacings, its
   * noise); null when neither is taken. */
  std::unique_ptr<mls::CellGrid> grid;
  double noise = 0.0;             ///< relativeNoise of R (0: EncoderOptions::reference_width is given)
  refine::CoverageSites coverage; ///< R's side of measureReconstruction (with measure_coverage only)
};

/** \brief The work on R that does not depend on the base scale: the checks, the header's start, R
 * relative to the box's corner (format 3), its spacing, its grid and noise, and (with
 * \a measure_coverage and the local schedule) its coverage sites. */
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
  prepared.spacing = mls::estimatePointSpacing (*prepared.cloud);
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

/** \brief The indices of R's base set (refine::selectBaseSet), in increasing order. */
bool
sampleBaseSet (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud, const EncoderOptions& options, double spacing,
               std::vector<std::size_t>& base_indices, std::string& error)
{
  refine::BaseSelectionOptions sampler;
  sampler.h =
    options.base_width > 0.0 ? options.base_width : default_base_width_over_spacing * spacing * baseScaleOf (options);
  sampler.max_normal_deviation = options.max_normal_deviation;
  sampler.seed = options.seed;
  sampler.cutoff = options.cutoff;
  sampler.kernel = options.kernel;
  sampler.threads = options.threads;
  sampler.progress = ProgressSpan (options.progress, 0, 150).callback ();
  refine::BaseSelectionStatistics sampled;
  if (refine::selectBaseSet (cloud, sampler, base_indices, sampled, error) != refine::BaseSelectionStatus::Ok)
  {
    error = "the base set cannot be sampled: " + error;
    return false;
  }
  std::sort (base_indices.begin (), base_indices.end ());
  if (base_indices.size () < 3)
  {
    error = "the base sampler kept " + std::to_string (base_indices.size ()) + " points (at least 3 are needed)";
    return false;
  }
  return true;
}

/** \brief rho_0 of the encoder's schedule: the option, or default_rho0_over_spacing x R's spacing. */
double
firstInterval (const EncoderOptions& options, double spacing)
{
  return options.sampling_interval > 0.0 ? options.sampling_interval
                                         : default_rho0_over_spacing * spacing * baseScaleOf (options);
}

/** \brief With a refine region, the base points within its margin x rho_0 of its box in x and y (as
 * targetWithinRegion, positions relative to \a origin): the first step adds no point beyond, so no
 * point of the stream lies there; the base points beyond would only be coded to support the fits of
 * the halo's level points. All of them when fewer than 3 are within. */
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

/** \brief The base set's grid cells, and in \a base its decoded form (the only one used from here on). */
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

/** \brief The encoder's schedule, fixed here and written to the header; with the local schedule also
 * its spacing codes and the map both sides interpolate from them. \a reference_grid: referenceGridOf R. */
bool
fixSchedule (const pcl::PointCloud<pcl::PointXYZ>& base, const mls::CellGrid* reference_grid, double spacing,
             const EncoderOptions& options, bool local, StreamHeader& header, SpacingCodes& spacing_codes,
             refine::SpacingMap& spacing_map, std::string& error)
{
  // The base set's spacing, once: h_0 (unless given) and the local schedule's map take it.
  const double base_spacing = options.gaussian_width > 0.0 && !local ? 0.0 : mls::estimatePointSpacing (base);
  const double h0 = options.gaussian_width > 0.0 ? options.gaussian_width : mls::default_h_over_spacing * base_spacing;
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

/** \brief The encoder's side of the levels: every displacement quantized, predicted and range coded
 * per level (the closed loop: the hook returns the value the decoder will place). */
struct LevelEncoders
{
  LevelEncoders (const StreamHeader& header)
    : quantizer{header.displacement_step}, predictor (header.context_mode, header.schedule),
      coded (header.schedule.size ()), models (header.schedule.size (), DisplacementModels (header.adaptation ())),
      symbols (header.schedule.size (), 0), points (header.schedule.size (), 0)
  {
    for (auto& bytes : coded)
      encoders.push_back (std::make_unique<RangeEncoder> (bytes));
  }

  /** \brief The refine::DisplacementHook: code Delta (NaN: a skip), return the quantized value. */
  double place (const refine::InsertionContext& insertion, double delta)
  {
    const auto level = static_cast<std::size_t> (insertion.level);
    const DisplacementPrediction prediction = predictor.predict (insertion);
    CodedDisplacement symbol, residual;
    symbol.skip = residual.skip = std::isnan (delta);
    if (!symbol.skip)
    {
      symbol.k = quantizer.index (delta);
      residual.k = symbol.k - prediction.value;
    }
    models[level].encode (*encoders[level], prediction.context, residual);
    predictor.record (insertion, symbol, prediction);
    ++symbols[level];
    if (symbol.skip)
      return std::numeric_limits<double>::quiet_NaN ();
    ++points[level];
    return quantizer.value (symbol.k);
  }

  const DisplacementQuantizer quantizer;
  DisplacementPredictor predictor;
  std::vector<std::vector<std::uint8_t>> coded;
  std::vector<std::unique_ptr<RangeEncoder>> encoders;
  std::vector<DisplacementModels> models;
  std::vector<std::uint32_t> symbols, points;
};

/** \brief The direction each base normal should agree with: towards the cloud's sensor origin (zero),
 * as PPSSRefiner takes it for points without normals. */
std::vector<Eigen::Vector3f>
viewpointHints (const pcl::PointCloud<pcl::PointXYZ>& base)
{
  const Eigen::Vector3d viewpoint = base.sensor_origin_.head<3> ().cast<double> ();
  std::vector<Eigen::Vector3f> hints;
  hints.reserve (base.size ());
  for (const auto& p : base)
    hints.push_back ((viewpoint - Eigen::Vector3d (p.x, p.y, p.z)).cast<float> ());
  return hints;
}

/** \brief The levels: the refinement from the decoded base set towards R (\a reference.cloud), every
 * displacement quantized in \a coders' hook; the width of S_R in \a statistics. */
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
    { // S_R as wide as R's own spacing there asks (the map holds it x rho_over_level_spacing)
      settings.reference_width_at = [spacing_map, error_abs, noise] (const Eigen::Vector3d& x) {
        const double interval = spacing_map.at (x);
        return interval > 0.0 ? referenceWidthFor (error_abs, interval / rho_over_level_spacing, noise) : 0.0;
      };
    }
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

/** \brief The attribute chunks' payloads of a format-4 stream: the base set's, then one per level. */
struct AttributePayloads
{
  std::vector<std::uint8_t> base;
  std::vector<std::vector<std::uint8_t>> levels;
};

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

/** \brief The encoder's attribute chunks towards attributeTargets: the base rows are coded in order
 * from the previous one, each level's from P_i's decoded rows (refine::predictLevelAttributes), as the
 * decoder will. */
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

/** \brief The stream: header, base chunk (and its attribute chunk), spacing chunk (local schedule), one
 * chunk per level (each followed by its attribute chunk); the sizes into \a statistics. */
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

} // namespace

namespace {

/** \brief The decoder's side of the levels: the hook returns the decoded displacements, and refuses
 * (infinity: stops the refinement, \c error set) a level that runs out of symbols or is corrupt. */
struct LevelDecoders
{
  LevelDecoders (const StreamHeader& header, const std::vector<LevelPayload>& payloads)
    : quantizer{header.displacement_step}, predictor (header.context_mode, header.schedule), levels (payloads),
      models (payloads.size (), DisplacementModels (header.adaptation ())), symbols (payloads.size (), 0),
      points (payloads.size (), 0)
  {
    for (const auto& level : levels)
      decoders.push_back (std::make_unique<RangeDecoder> (level.coded, level.coded_size));
  }

  /** \brief The refine::DisplacementHook: the next decoded displacement of the insertion's level. */
  double place (const refine::InsertionContext& insertion)
  {
    const auto level = static_cast<std::size_t> (insertion.level);
    if (level >= levels.size () || symbols[level] >= levels[level].symbols)
    {
      error = "level " + std::to_string (level + 1) + " codes fewer displacements than the surface asks for";
      return std::numeric_limits<double>::infinity (); // stops the refiner
    }
    const DisplacementPrediction prediction = predictor.predict (insertion);
    CodedDisplacement symbol;
    const bool decoded = models[level].decode (*decoders[level], prediction.context, symbol);
    if (decoded && !symbol.skip)
      symbol.k += prediction.value;
    if (!decoded || decoders[level]->overrun () > 0 || (!symbol.skip && points[level] >= levels[level].points) ||
        (!symbol.skip && (symbol.k > max_quantized_magnitude || symbol.k < -max_quantized_magnitude)))
    {
      error = "level " + std::to_string (level + 1) + " is corrupt (its coded displacements do not decode)";
      return std::numeric_limits<double>::infinity ();
    }
    predictor.record (insertion, symbol, prediction);
    ++symbols[level];
    if (symbol.skip)
      return std::numeric_limits<double>::quiet_NaN ();
    ++points[level];
    return quantizer.value (symbol.k);
  }

  /** \brief Empty when every level decoded exactly the symbols and points it announces. */
  std::string checkCounts () const
  {
    for (std::size_t level = 0; level < levels.size (); ++level)
      if (symbols[level] != levels[level].symbols || points[level] != levels[level].points)
        return "level " + std::to_string (level + 1) + " is corrupt: it announces " +
               std::to_string (levels[level].symbols) + " displacements, the surface asked for " +
               std::to_string (symbols[level]);
    return {};
  }

  const DisplacementQuantizer quantizer;
  DisplacementPredictor predictor;
  const std::vector<LevelPayload>& levels;
  std::vector<std::unique_ptr<RangeDecoder>> decoders;
  std::vector<DisplacementModels> models;
  std::vector<std::uint32_t> symbols, points;
  std::string error;
};

/** \brief Empty when the points the stream announces fit the decoder's limit, else why not. */
std::string
checkAnnouncedPoints (const StreamHeader& header, const std::vector<LevelPayload>& levels,
                      const DecoderOptions& options)
{
  std::size_t announced_points = header.base_points;
  for (const auto& level : levels)
    announced_points += level.points;
  if (announced_points <= options.max_points)
    return {};
  return "the stream announces " + std::to_string (announced_points) + " points, more than " +
         std::to_string (options.max_points) + " (the decoder's limit, DecoderOptions::max_points)";
}

/** \brief The decoded base set and, with the local schedule, the spacing map of its codes. */
bool
decodeBaseSet (const StreamHeader& header, const std::uint8_t* base_payload, std::size_t base_size,
               const ChunkView& spacing_chunk, pcl::PointCloud<pcl::PointXYZ>::Ptr& base,
               refine::SpacingMap& spacing_map, std::string& error)
{
  std::vector<std::uint64_t> cells;
  if (!decodeCells (base_payload, base_size, header.grid_depth, header.base_points, cells, error, header.adaptation ()))
    return false;
  QuantizationGrid grid = header.grid ();
  if (header.localSchedule ())
    grid.origin = Eigen::Vector3d::Zero (); // relative to the box's corner (moveBack)
  base = cellsToCloud (cells, grid);
  if (!header.localSchedule ())
    return true;
  SpacingCodes spacing_codes;
  if (!decodeSpacingCodes (spacing_chunk.data, spacing_chunk.size, base->size (), spacing_codes, error,
                           header.adaptation ()))
    return false;
  spacing_map = spacingMapOf (*base, mls::estimatePointSpacing (*base), spacing_codes, header);
  return true;
}

/** \brief How the decoder runs after the levels: band filter after moving back (format 3 with gains),
 * adaptive steps. */
struct DecodePlan
{
  bool adaptive = false;     ///< adaptive steps after the coded levels
  bool filter_after = false; ///< filterHierarchy of the moved-back hierarchy
};

/** \brief The refinement again, without a reference: the hook returns the decoded displacements. */
bool
decodeLevels (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& base, const refine::SpacingMap& spacing_map,
              const StreamHeader& header, const std::vector<LevelPayload>& levels, const DecoderOptions& options,
              const DecodePlan& plan, refine::Hierarchy& decoded, refine::RefinementRun& run, std::string& error)
{
  refine::RefinementSettings settings = refinementSettingsOf (header, levels.size (), options.threads);
  // those passes cover all
  settings.final_geometry = options.final_geometry && !plan.adaptive && !plan.filter_after;
  settings.fit_normals = settings.fit_normals && !options.final_pass;
  settings.curvature_field = options.curvature_field;
  if (header.localSchedule ())
    setLocalSchedule (settings, spacing_map, header);
  LevelDecoders coders (header, levels);
  settings.hook = [&coders] (const refine::InsertionContext& insertion, double) { return coders.place (insertion); };
  if (!plan.filter_after)
    settings.gains = options.level_gains;
  settings.progress = plan.adaptive ? ProgressSpan (options.progress, 0, 500).callback () : options.progress;
  const bool refined = refine::refineBaseSet (base, viewpointHints (*base), nullptr, settings, run, decoded, error);
  if (!coders.error.empty ())
  {
    error = coders.error;
    return false;
  }
  if (!refined)
  {
    error = "refinement failed: " + error;
    return false;
  }
  error = coders.checkCounts ();
  return error.empty ();
}

/** \brief The decoded hierarchy's band filter (format 3, after moveBack: the result is filterHierarchy
 * of the encoder's reconstruction). */
bool
filterDecoded (refine::Hierarchy& decoded, const StreamHeader& header, const DecoderOptions& options,
               const DecodePlan& plan, double final_width, std::string& error)
{
  const refine::BandFilterOptions filter = refine::bandFilterOptionsFor (
    options.level_gains, refinementSettingsOf (header, 0, options.threads).mls,
    options.final_geometry && !plan.adaptive ? final_width : 0.0, options.curvature_field, options.threads);
  refine::Hierarchy filtered;
  if (!refine::filterHierarchy (decoded, filter, filtered, error))
    return false;
  decoded = std::move (filtered);
  return true;
}

/** \brief The attributes of the decoded (moved back, unfiltered) hierarchy: the base set's rows, then
 * level by level the rows predicted from P_i's decoded rows plus the decoded residuals, for the levels
 * whose attribute chunks were read; \a out covers the prefix of those levels. */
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

/** \brief The rows of the adaptive levels' points, interpolated from the decoded ones (when every coded
 * level's rows were decoded). */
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

/** \brief The adaptive steps after the coded levels (refine::refineAdaptively). */
bool
refineDecodedAdaptively (const refine::Hierarchy& decoded, const StreamHeader& header, const DecoderOptions& options,
                         double final_width, refine::Hierarchy& result, std::string& error)
{
  refine::AdaptiveOptions more;
  more.levels = options.adaptive_levels;
  more.target_spacing = options.target_spacing;
  more.max_points = options.adaptive_max_points;
  more.mls = refinementSettingsOf (header, 0, options.threads).mls;
  more.final_width = options.final_geometry ? final_width : 0.0;
  more.curvature_field = options.curvature_field;
  more.threads = options.threads;
  more.progress = ProgressSpan (options.progress, 500, 1000).callback ();
  return refine::refineAdaptively (decoded, more, result, error);
}

} // namespace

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

/** \brief One encoding of R (\a prepared from \a reference) at the base scale of \a options
 * (encodePointSet); with \a measure_coverage (the local schedule only), the reconstruction's coverage
 * of R in \a statistics. With \a may_retry, a reconstruction that falls short stops there, before its
 * attributes and its stream (\a retry set: the caller encodes again finer and discards this one). */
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
  if (!quantizeBaseSet (cloud, base_indices, prepared.origin, header, cells, base, error))
    return false;
  SpacingCodes spacing_codes;
  refine::SpacingMap spacing_map;
  if (!fixSchedule (*base, prepared.grid.get (), prepared.spacing, options, local, header, spacing_codes, spacing_map,
                    error))
    return false;

  LevelEncoders coders (header);
  if (!encodeLevels (base, prepared, spacing_map, options, header, coders, reconstruction, statistics, error))
    return false;
  if (measure_coverage && local)
  {
    measureReconstruction (prepared.coverage, reconstruction, statistics);
    retry = may_retry && fallsShort (statistics);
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
  if (!decodeBaseSet (header, base_payload, base_size, spacing_chunk, base, spacing_map, error))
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
