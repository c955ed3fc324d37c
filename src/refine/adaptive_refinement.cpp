// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/common/thread_count.h>
#include <pcl_ppss/refine/adaptive_refinement.h>
#include <pcl_ppss/refine/hierarchy_builder.h>

#include "surface_geometry.h"

namespace pcl_ppss {
namespace refine {

namespace {

/** Width of the final surface for the points of a step of interval rho: twice their spacing, as
 * PPSSRefiner's default final width (2 rho_{L-1}). */
constexpr double default_final_width_over_rho = 2.0;

} // namespace

bool
refineAdaptively (const Hierarchy& in, const AdaptiveOptions& options, Hierarchy& out, std::string& error)
{
  error.clear ();
  out.clear ();
  if (options.levels < 0)
  {
    error = "the number of adaptive levels must be >= 0";
    return false;
  }
  if (in.levelCount () < 1 || in.normals.size () != in.points.size ())
  {
    error = "the hierarchy to refine is empty or has no normals";
    return false;
  }
  if (options.levels == 0)
  {
    out = in;
    return true;
  }
  BuildOptions build;
  build.schedule = options.schedule;
  if (build.schedule.empty ())
  {
    if (in.statistics.empty ())
    {
      error = "a hierarchy of the base set alone needs an explicit schedule for its adaptive levels";
      return false;
    }
    const LevelParameters last = in.statistics.back ().parameters;
    build.schedule = halvingSchedule (options.levels, 0.5 * last.rho, 0.5 * last.h);
  }
  else if (build.schedule.size () != static_cast<std::size_t> (options.levels))
  {
    error = "the adaptive schedule has " + std::to_string (build.schedule.size ()) + " steps for " +
            std::to_string (options.levels) + " levels";
    return false;
  }
  build.mls = options.mls;
  build.final_width = 0.0; // below: each level's own width
  build.curvature_field = options.curvature_field;
  build.threads = options.threads;
  // Progress: the steps the first 70%, the final surface the rest (about their share of the time).
  const bool final_pass = options.final_width > 0.0;
  build.progress = ProgressSpan (options.progress, 0, final_pass ? 700 : 1000).callback ();
  build.target_spacing = options.target_spacing;
  build.max_points = options.max_points;
  const auto base = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> (in.points);
  Hierarchy continuation;
  if (!buildHierarchy (base, in.normals, nullptr, build, continuation, error))
  {
    error = "adaptive refinement failed: " + error;
    return false;
  }
  out = in;
  appendContinuation (out, std::move (continuation));
  if (options.final_width > 0.0)
  {
    // The final surface's width follows the density: final_width for the given levels (their spacing
    // where nothing was added), 2 rho for the points of each adaptive step (where they are, the
    // density is at least theirs). One width for all would put 16 times the neighbours in the
    // neighbourhoods of a region two levels finer (docs/DESIGN.md 7).
    std::vector<double> widths (static_cast<std::size_t> (in.levelCount ()), options.final_width);
    for (const LevelParameters& step : build.schedule)
      widths.push_back (default_final_width_over_rho * step.rho);
    const ProgressSpan final_span (options.progress, 700, 1000);
    const auto report = [&final_span] (double f) { return final_span.fraction (f); };
    if (!detail::computeHierarchyGeometry (out, options.mls, widths, options.curvature_field,
                                           threadCount (options.threads), report))
    {
      error = "cancelled";
      return false;
    }
  }
  return true;
}

} // namespace refine
} // namespace pcl_ppss
