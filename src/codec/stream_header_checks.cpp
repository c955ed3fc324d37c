// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file stream_header_checks.cpp
 * \brief The ranges a stream header's fields must lie in (checkHeaderFields, checkRefineRegion;
 * docs/FORMAT.md, "Validation"): readHeader's check, and the encoder's of its parameters.
 */
#include <pcl_ppss/codec/detail/stream_format.h>
#include <pcl_ppss/refine/level_schedule.h>

#include <cmath>
#include <cstdio>
#include <string>

namespace pcl_ppss {
namespace codec {
namespace detail {

namespace {

bool
finitePositive (double v)
{
  return std::isfinite (v) && v > 0.0;
}

/** The flags and attribute bounds: none before version 4, exactly one attribute in version 4, none
 * or one in version 5 (whose bit 2 is the refine region). */
std::string
checkAttributeFields (const StreamHeader& h)
{
  const std::uint16_t known =
    attribute_flag_mask | refine_region_flag | (h.version >= points_layer_stream_version ? points_layer_flag : 0);
  if (h.version >= warm_up_stream_version && (h.flags & ~known) != 0)
    return "flags " + std::to_string (h.flags) + ": a version-" + std::to_string (h.version) + " stream uses bits " +
           (h.version >= points_layer_stream_version ? "0-3" : "0-2") + " only";
  if (h.hasRefineRegion ())
    if (const std::string region = checkRefineRegion (h.region); !region.empty ())
      return region;
  if (!h.hasAttributes ())
  {
    if (h.attributeFlags () != 0 || ((h.flags & ~points_layer_flag) != 0 && !h.hasRefineRegion ()))
      return "flags " + std::to_string (h.flags) + " in a version " + std::to_string (h.version) +
             " stream (reserved, 0)";
    if (h.luma_error != 0 || h.chroma_error != 0 || h.intensity_error != 0.0)
      return "attribute bounds in a stream without attributes";
    return {};
  }
  if ((h.attributeFlags () != 1 && h.attributeFlags () != 2) || (h.version < warm_up_stream_version && h.flags > 2))
    return "flags " + std::to_string (h.flags) + ": a version-" + std::to_string (h.version) +
           " stream holds colour (1) or intensity (2)";
  if (h.luma_error > 127 || h.chroma_error > 127)
    return "a colour bound is above 127 levels";
  if (h.attributeFlags () == 2 &&
      !(std::isfinite (h.intensity_error) && h.intensity_error > 0.0 && h.intensity_error <= 1e20))
    return "the intensity bound is not in (0, 1e20]";
  if (h.attributeFlags () == 2 && (h.luma_error != 0 || h.chroma_error != 0))
    return "colour bounds in an intensity stream";
  if (h.attributeFlags () == 1 && h.intensity_error != 0.0)
    return "an intensity bound in a colour stream";
  return {};
}

} // namespace

std::string
checkRefineRegion (const RefineRegion& r)
{
  if (!(r.min.allFinite () && r.max.allFinite () && std::isfinite (r.margin)))
    return "the refine region is not finite";
  if (!(r.min.x () < r.max.x () && r.min.y () < r.max.y ()))
    return "the refine region is empty";
  if (!(r.margin >= 0.0 && r.margin <= 64.0))
    return "the refine region's margin is outside [0, 64] rho";
  return {};
}

std::string
checkHeaderFields (const StreamHeader& h)
{
  if (!h.box_min.allFinite () || !h.box_max.allFinite () || (h.box_max - h.box_min).minCoeff () < 0.0)
    return "the bounding box is not finite or not ordered";
  const double diagonal = h.diagonal ();
  if (!finitePositive (diagonal))
    return "the bounding box is empty";
  if (!finitePositive (h.error_bound) || h.error_bound >= 1.0)
    return "the error bound is not in (0, 1)";
  if (!finitePositive (h.displacement_step) || h.displacement_step > diagonal)
    return "the displacement step is not in (0, D]";
  if (!finitePositive (h.grid_step) || h.grid_step > diagonal)
    return "the base-set grid step is not in (0, D]";
  if (h.grid_depth < 1 || h.grid_depth > max_grid_depth)
    return "the base-set grid depth is outside 1.." + std::to_string (max_grid_depth);
  if (h.polynomial_order < 1 || h.polynomial_order > 4)
    return "the polynomial order is outside 1..4";
  if (h.max_rounds > 64)
    return "more than 64 reference-plane rounds";
  if (h.context_mode != ContextMode::PerLevel && h.context_mode != ContextMode::Neighbourhood)
    return "unknown context mode";
  if (!(h.cutoff >= 1.0 && h.cutoff <= 8.0))
    return "the cutoff is outside [1, 8]";
  if (!std::isfinite (h.final_h) || h.final_h < 0.0 || h.final_h > diagonal)
    return "the final width is outside [0, D]";
  if (h.base_points < 3 || h.base_points > max_stream_base_points)
    return "the base set announces " + std::to_string (h.base_points) + " points (3.." +
           std::to_string (max_stream_base_points) + " allowed)";
  if (const std::string attributes = checkAttributeFields (h); !attributes.empty ())
    return attributes;
  const std::string schedule_error = refine::checkSchedule (h.schedule);
  if (!schedule_error.empty ())
    return "schedule: " + schedule_error;
  for (std::size_t k = 0; k < h.schedule.size (); ++k)
  {
    const auto& level = h.schedule[k];
    if (level.h > 2.0 * diagonal || level.h / level.rho > max_h_over_rho || level.rho < diagonal * 0x1p-24)
    {
      char text[200];
      std::snprintf (text, sizeof text,
                     "level %zu's (rho %g, h %g) is out of range for D = %g (h <= 2 D, h / rho <= 16, "
                     "rho >= D / 2^24)",
                     k + 1, level.rho, level.h, diagonal);
      return text;
    }
  }
  return {};
}

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
