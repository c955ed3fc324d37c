// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/mls/neighbour_index.h>
#include <pcl_ppss/mls/mls_projection.h>
#include <pcl_ppss/refine/band_filter.h>
#include <pcl_ppss/refine/hierarchy_builder.h>

#include "parallel_for.h"
#include "surface_geometry.h"

#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>

namespace pcl_ppss {
namespace refine {

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

struct FilterScratch
{
  mls::Neighbourhood neighbours;
  mls::SearchScratch search;
};

/** Empty when \a h is a well-formed hierarchy of at least one level, else what is wrong. */
std::string
checkHierarchy (const Hierarchy& h)
{
  const std::size_t n = h.points.size ();
  if (h.levelCount () < 1 || h.level_offsets.front () != 0 || h.level_offsets.back () != n)
    return "the hierarchy has no levels or its level offsets do not cover its points";
  if (!std::is_sorted (h.level_offsets.begin (), h.level_offsets.end ()))
    return "the hierarchy's level offsets are not increasing";
  if (h.statistics.size () + 1 != static_cast<std::size_t> (h.levelCount ()))
    return "the hierarchy has " + std::to_string (h.statistics.size ()) + " step statistics for " +
           std::to_string (h.levelCount ()) + " levels";
  if (h.displacements.size () != n || h.parents.size () != n || h.insertion_normals.size () != n ||
      h.normals.size () != n)
    return "the hierarchy's per-point arrays do not match its " + std::to_string (n) + " points";
  for (int k = 1; k < h.levelCount (); ++k)
    for (std::size_t j = h.level_offsets[static_cast<std::size_t> (k)]; j < h.level_offsets[static_cast<std::size_t> (k) + 1]; ++j)
      if (h.parents[j] < 0 || static_cast<std::size_t> (h.parents[j]) >= h.level_offsets[static_cast<std::size_t> (k)])
        return "point " + std::to_string (j) + " has no parent in the level before its own";
  return {};
}

} // namespace

bool
areFiniteGains (const std::vector<double>& gains)
{
  return std::all_of (gains.begin (), gains.end (), [] (double g) { return std::isfinite (g); });
}

bool
isIdentityGains (const std::vector<double>& gains)
{
  return std::all_of (gains.begin (), gains.end (), [] (double g) { return g == 1.0; });
}

bool
filterHierarchy (const Hierarchy& in, const BandFilterOptions& options, Hierarchy& out, std::string& error)
{
  error.clear ();
  out.clear ();
  if (!areFiniteGains (options.gains))
  {
    error = "every gain must be finite";
    return false;
  }
  if (const std::string bad = checkHierarchy (in); !bad.empty ())
  {
    error = bad;
    return false;
  }
  const std::size_t steps = in.statistics.size ();
  std::vector<double> gains (steps, 1.0);
  std::copy_n (options.gains.begin (), std::min (steps, options.gains.size ()), gains.begin ());
  if (isIdentityGains (gains))
  {
    out = in;
    return true;
  }
  // Steps [first_changed, zero_from) are filtered point by point; [zero_from, steps) rebuilt.
  std::size_t zero_from = steps;
  while (zero_from > 0 && gains[zero_from - 1] == 0.0)
    --zero_from;
  const auto first_changed =
      static_cast<std::size_t> (std::find_if (gains.begin (), gains.end (), [] (double g) { return g != 1.0; }) - gains.begin ());
  const int threads = detail::threadCount (options.threads);
  const std::size_t stages = (zero_from > first_changed ? zero_from - first_changed : 0) + 1;
  const auto report = [&] (std::size_t stage, double fraction) {
    if (!options.progress)
      return true;
    const std::size_t total = 1000 * stages;
    return options.progress (std::min (total, static_cast<std::size_t> (1000.0 * (static_cast<double> (stage) + fraction))),
                             total);
  };

  // P'_{zero_from}: the unfiltered prefix, then the filtered levels.
  const std::size_t kept = in.level_offsets[zero_from + 1];
  out = in;
  out.points.resize (kept);
  out.displacements.resize (kept); // checkHierarchy: every per-point array has all points
  out.parents.resize (kept);
  out.insertion_normals.resize (kept);
  out.normals.resize (kept);
  out.curvatures.clear ();
  out.level_offsets.resize (zero_from + 2);
  out.statistics.resize (zero_from);
  out.final_projection_failures = 0;
  std::vector<Eigen::Vector3d> moves (kept, Eigen::Vector3d::Zero ()); // x' - x of every point so far
  for (std::size_t step = first_changed; step < zero_from; ++step)
  {
    const double gain = gains[step];
    const std::size_t begin = in.level_offsets[step + 1], end = in.level_offsets[step + 2];
    auto level_source = pcl::make_shared<Cloud> ();
    level_source->assign (out.points.begin (), out.points.begin () + static_cast<std::ptrdiff_t> (begin),
                          static_cast<pcl::index_t> (begin));
    mls::MLSParameters params = options.mls;
    params.h = in.statistics[step].parameters.h;
    params.max_settle_steps = 0;
    const mls::NeighbourIndex<pcl::PointXYZ> tree (level_source, params.kernel, params.searchRadius ());
    const auto filter_point = [&] (std::size_t i, FilterScratch& s) {
      const std::size_t j = begin + i;
      const pcl::PointXYZ& x = in.points[j];
      const Eigen::Vector3d position (x.x, x.y, x.z);
      const Eigen::Vector3d n = in.insertion_normals[j].cast<double> ();
      const double displacement = in.displacements[j];
      // The point's foot on S_{P_i}, carried along by its parent's move, onto S_{P'_i} (Eq. 3, 6).
      const Eigen::Vector3d start = position - displacement * n + moves[static_cast<std::size_t> (in.parents[j])];
      tree.gather (start, params.searchRadius (), s.neighbours, s.search);
      const mls::MLSResult r = mls::projectPoint (start, s.neighbours, params, gain * displacement, n);
      Eigen::Vector3d placed = start + gain * displacement * n;
      if (r.valid ())
      {
        placed = r.point;
        out.insertion_normals[j] = r.plane.normal ().cast<float> ();
        out.normals[j] = out.insertion_normals[j];
      }
      out.points[j] = pcl::PointXYZ (static_cast<float> (placed.x ()), static_cast<float> (placed.y ()),
                                     static_cast<float> (placed.z ()));
      out.displacements[j] = gain * displacement;
      moves[j] = Eigen::Vector3d (out.points[j].x, out.points[j].y, out.points[j].z) - position;
    };
    const std::size_t stage = step - first_changed;
    if (!detail::parallelFor<FilterScratch> (end - begin, threads, filter_point,
                                             [&] (double f) { return report (stage, f); }))
    {
      error = "cancelled";
      out.clear ();
      return false;
    }
  }
  const auto last_report = [&] (double f) { return report (stages - 1, f); };

  if (zero_from < steps)
  {
    // The zero bands: reference-free MLS upsampling of P'_{zero_from} with the remaining schedule.
    auto base = pcl::make_shared<Cloud> (out.points);
    BuildOptions build;
    build.mls = options.mls;
    for (std::size_t step = zero_from; step < steps; ++step)
      build.schedule.push_back (in.statistics[step].parameters);
    build.final_h = options.final_h;
    build.curvature_field = options.curvature_field;
    build.threads = options.threads;
    build.progress = [&] (std::size_t done, std::size_t total) {
      return last_report (static_cast<double> (done) / static_cast<double> (std::max<std::size_t> (1, total)));
    };
    Hierarchy rebuilt;
    if (!buildHierarchy (base, out.insertion_normals, nullptr, build, rebuilt, error))
    {
      error = "rebuilding the zero-gain levels failed: " + error;
      out.clear ();
      return false;
    }
    appendContinuation (out, std::move (rebuilt));
    return true;
  }
  if (options.final_h > 0.0)
  {
    mls::MLSParameters params = options.mls;
    params.h = options.final_h;
    if (!detail::computeHierarchyGeometry (out, params, {}, options.curvature_field, threads, last_report))
    {
      error = "cancelled";
      return false;
    }
  }
  return true;
}

} // namespace refine
} // namespace pcl_ppss
