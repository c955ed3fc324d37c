// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/refine/adaptive_refinement.h>
#include <pcl_ppss/refine/hierarchy_builder.h>

namespace pcl_ppss {
namespace refine {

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
  build.final_h = options.final_h;
  build.curvature_field = options.curvature_field;
  build.threads = options.threads;
  build.progress = options.progress;
  build.target_spacing = options.target_spacing;
  const auto base = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> (in.points);
  Hierarchy continuation;
  if (!buildHierarchy (base, in.normals, nullptr, build, continuation, error))
  {
    error = "adaptive refinement failed: " + error;
    return false;
  }
  out = in;
  appendContinuation (out, std::move (continuation));
  return true;
}

} // namespace refine
} // namespace pcl_ppss
