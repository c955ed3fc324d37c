// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/base_set_coder.h>
#include <pcl_ppss/codec/detail/local_schedule.h>
#include <pcl_ppss/codec/detail/range_coder.h>
#include <pcl_ppss/codec/detail/stream_common.h>
#include <pcl_ppss/codec/detail/stream_decoder.h>
#include <pcl_ppss/codec/displacement_predictor.h>
#include <pcl_ppss/codec/spacing_coder.h>
#include <pcl_ppss/mls/point_spacing.h>
#include <pcl_ppss/refine/adaptive_refinement.h>
#include <pcl_ppss/refine/band_filter.h>

#include <limits>
#include <memory>
#include <string>

namespace pcl_ppss {
namespace codec {
namespace detail {

LevelDecoders::LevelDecoders (const StreamHeader& header)
  : quantizer{header.displacement_step}, predictor (header.context_mode, header.schedule),
    adaptation (header.adaptation ())
{}

LevelDecoders::LevelDecoders (const StreamHeader& header, const std::vector<LevelPayload>& payloads)
  : LevelDecoders (header)
{
  for (const auto& level : payloads)
    addLevel (level);
}

void
LevelDecoders::addLevel (const LevelPayload& level)
{
  levels.push_back (level);
  models.emplace_back (adaptation);
  symbols.push_back (0);
  points.push_back (0);
  decoders.push_back (std::make_unique<RangeDecoder> (level.coded, level.coded_size));
}

double
LevelDecoders::place (const refine::InsertionContext& insertion)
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
  return recordDisplacement (predictor, insertion, symbol, prediction, quantizer, symbols[level], points[level]);
}

std::string
LevelDecoders::checkLevel (std::size_t level) const
{
  if (symbols[level] == levels[level].symbols && points[level] == levels[level].points)
    return {};
  return "level " + std::to_string (level + 1) + " is corrupt: it announces " + std::to_string (levels[level].symbols) +
         " displacements, the surface asked for " + std::to_string (symbols[level]);
}

std::string
LevelDecoders::checkCounts () const
{
  for (std::size_t level = 0; level < levels.size (); ++level)
    if (std::string bad = checkLevel (level); !bad.empty ())
      return bad;
  return {};
}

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

bool
decodeBaseSet (const StreamHeader& header, const std::uint8_t* base_payload, std::size_t base_size,
               const ChunkView& spacing_chunk, unsigned int threads, pcl::PointCloud<pcl::PointXYZ>::Ptr& base,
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
  spacing_map = spacingMapOf (*base, mls::estimatePointSpacing (*base, threads), spacing_codes, header);
  return true;
}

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

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
