// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/common/progress.h>
#include <pcl_ppss/common/thread_count.h>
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
    for (std::size_t j = h.level_offsets[static_cast<std::size_t> (k)];
         j < h.level_offsets[static_cast<std::size_t> (k) + 1]; ++j)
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

namespace {

/** What the stages of a filtering share: the gains, the steps they split into, and the output so far. */
struct FilterState
{
  FilterState (const Hierarchy& h, const BandFilterOptions& o, Hierarchy& result, std::string& e)
    : in (h), options (o), out (result), error (e), threads (threadCount (o.threads))
  {}
  /** The span of \a stage of \c stages in the whole filtering's progress, a thousand units each. */
  ProgressSpan span (std::size_t stage) const
  {
    return ProgressSpan (options.progress, progress_thousandths * stage, progress_thousandths * (stage + 1),
                         progress_thousandths * stages);
  }

  const Hierarchy& in;
  const BandFilterOptions& options;
  Hierarchy& out;
  std::string& error;
  int threads;
  std::vector<double> gains;          ///< one per step of \c in
  std::size_t first_changed = 0;      ///< steps [first_changed, zero_from) are filtered point by point,
  std::size_t zero_from = 0;          ///< [zero_from, steps) rebuilt
  std::size_t stages = 1;             ///< progress stages: the filtered steps and the last one
  std::vector<Eigen::Vector3d> moves; ///< x' - x of every point filtered so far
};

/** The gains, one per step (missing ones 1), and the steps they filter and rebuild. */
void
splitSteps (FilterState& f)
{
  const std::size_t steps = f.in.statistics.size ();
  f.gains.assign (steps, 1.0);
  std::copy_n (f.options.gains.begin (), std::min (steps, f.options.gains.size ()), f.gains.begin ());
  f.zero_from = steps;
  while (f.zero_from > 0 && f.gains[f.zero_from - 1] == 0.0)
    --f.zero_from;
  f.first_changed = static_cast<std::size_t> (
    std::find_if (f.gains.begin (), f.gains.end (), [] (double g) { return g != 1.0; }) - f.gains.begin ());
  f.stages = (f.zero_from > f.first_changed ? f.zero_from - f.first_changed : 0) + 1;
}

/** P'_{zero_from} before filtering: \a in's levels 0 .. zero_from, without the output geometry. */
void
keepPrefix (FilterState& f)
{
  const std::size_t kept = f.in.level_offsets[f.zero_from + 1];
  Hierarchy& out = f.out;
  out = f.in;
  out.points.resize (kept);
  out.displacements.resize (kept); // checkHierarchy: every per-point array has all points
  out.parents.resize (kept);
  out.insertion_normals.resize (kept);
  out.normals.resize (kept);
  out.curvatures.clear ();
  out.level_offsets.resize (f.zero_from + 2);
  out.statistics.resize (f.zero_from);
  out.final_projection_failures = 0;
  f.moves.assign (kept, Eigen::Vector3d::Zero ());
}

/** One point j inserted by a filtered step: its foot on S_{P_i} (Eq. 6 undone), carried along by its
 * parent's move, projected onto S_{P'_i} and displaced by gain x Delta (Eq. 3, 6); where that
 * projection fails, the foot displaced along the old normal. */
void
filterPoint (FilterState& f, const mls::NeighbourIndex<pcl::PointXYZ>& tree, const mls::MLSParameters& params,
             double gain, std::size_t j, FilterScratch& s)
{
  const Hierarchy& in = f.in;
  Hierarchy& out = f.out;
  const pcl::PointXYZ& x = in.points[j];
  const Eigen::Vector3d position (x.x, x.y, x.z);
  const Eigen::Vector3d n = in.insertion_normals[j].cast<double> ();
  const double displacement = in.displacements[j];
  const Eigen::Vector3d start =
    mls::mlsPoint (position, -displacement, n) + f.moves[static_cast<std::size_t> (in.parents[j])];
  tree.gather (start, params.searchRadius (), s.neighbours, s.search);
  const mls::MLSResult r = mls::projectPoint (start, s.neighbours, params, gain * displacement, n);
  Eigen::Vector3d placed = mls::mlsPoint (start, gain * displacement, n);
  if (r.valid ())
  {
    placed = r.point;
    out.insertion_normals[j] = r.plane.normal ().cast<float> ();
    out.normals[j] = out.insertion_normals[j];
  }
  out.points[j] = pcl::PointXYZ (static_cast<float> (placed.x ()), static_cast<float> (placed.y ()),
                                 static_cast<float> (placed.z ()));
  out.displacements[j] = gain * displacement;
  f.moves[j] = Eigen::Vector3d (out.points[j].x, out.points[j].y, out.points[j].z) - position;
}

/** One filtered step i (parallel): every point it inserted placed on S_{P'_i} (filterPoint). False when
 * cancelled. */
bool
filterStep (FilterState& f, std::size_t step)
{
  const double gain = f.gains[step];
  const std::size_t begin = f.in.level_offsets[step + 1], end = f.in.level_offsets[step + 2];
  auto level_source = pcl::make_shared<Cloud> ();
  level_source->assign (f.out.points.begin (), f.out.points.begin () + static_cast<std::ptrdiff_t> (begin),
                        static_cast<pcl::index_t> (begin));
  mls::MLSParameters params = f.options.mls;
  params.h = f.in.statistics[step].parameters.h;
  params.max_settle_steps = 0;
  const mls::NeighbourIndex<pcl::PointXYZ> tree (level_source, params.kernel, params.searchRadius ());
  const auto filter_point = [&] (std::size_t i, FilterScratch& s) {
    filterPoint (f, tree, params, gain, begin + i, s);
  };
  const ProgressSpan span = f.span (step - f.first_changed);
  return detail::parallelForPoints<FilterScratch> (end - begin, f.threads, filter_point,
                                                   [&span] (double fraction) { return span.fraction (fraction); });
}

/** The zero bands: reference-free MLS upsampling of P'_{zero_from} with the remaining schedule,
 * appended to the output. */
bool
rebuildZeroBands (FilterState& f)
{
  auto base = pcl::make_shared<Cloud> (f.out.points);
  BuildOptions build;
  build.mls = f.options.mls;
  for (std::size_t step = f.zero_from; step < f.in.statistics.size (); ++step)
    build.schedule.push_back (f.in.statistics[step].parameters);
  build.final_width = f.options.final_width;
  build.curvature_field = f.options.curvature_field;
  build.threads = f.options.threads;
  build.progress = f.span (f.stages - 1).callback ();
  Hierarchy rebuilt;
  if (!buildHierarchy (base, f.out.insertion_normals, nullptr, build, rebuilt, f.error))
  {
    f.error = "rebuilding the zero-gain levels failed: " + f.error;
    return false;
  }
  appendContinuation (f.out, std::move (rebuilt));
  return true;
}

/** The output normals and curvatures on S_{P'_L} of width final_width, when it is set. */
bool
filteredGeometry (FilterState& f)
{
  if (!(f.options.final_width > 0.0))
    return true;
  mls::MLSParameters params = f.options.mls;
  params.h = f.options.final_width;
  const ProgressSpan span = f.span (f.stages - 1);
  return detail::computeHierarchyGeometry (f.out, params, {}, f.options.curvature_field, f.threads,
                                           [&span] (double fraction) { return span.fraction (fraction); });
}

} // namespace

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
  FilterState f (in, options, out, error);
  splitSteps (f);
  if (isIdentityGains (f.gains))
  {
    out = in;
    return true;
  }
  keepPrefix (f);
  for (std::size_t step = f.first_changed; step < f.zero_from; ++step)
    if (!filterStep (f, step))
    {
      error = "cancelled";
      out.clear ();
      return false;
    }
  if (f.zero_from < f.in.statistics.size ())
  {
    if (rebuildZeroBands (f))
      return true;
    out.clear ();
    return false;
  }
  if (!filteredGeometry (f))
  {
    error = "cancelled";
    return false;
  }
  return true;
}

} // namespace refine
} // namespace pcl_ppss
