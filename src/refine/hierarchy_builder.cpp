// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/mls/neighbour_index.h>
#include <pcl_ppss/mls/point_spacing.h>
#include <pcl_ppss/refine/detail/hierarchy_steps.h>
#include <pcl_ppss/refine/hierarchy_builder.h>

#include "surface_geometry.h"

#include <pcl/common/point_tests.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

namespace pcl_ppss {
namespace refine {

int
Hierarchy::levelOf (std::size_t i) const
{
  const auto it = std::upper_bound (level_offsets.begin (), level_offsets.end (), i);
  return static_cast<int> (it - level_offsets.begin ()) - 1;
}

void
Hierarchy::clear ()
{
  points.clear ();
  level_offsets.clear ();
  displacements.clear ();
  parents.clear ();
  normals.clear ();
  insertion_normals.clear ();
  curvatures.clear ();
  statistics.clear ();
  final_projection_failures = 0;
}

void
appendContinuation (Hierarchy& out, Hierarchy&& continuation)
{
  const auto kept = static_cast<std::ptrdiff_t> (out.points.size ());
  out.level_offsets.pop_back (); // == continuation.level_offsets[1]
  out.level_offsets.insert (out.level_offsets.end (), continuation.level_offsets.begin () + 1,
                            continuation.level_offsets.end ());
  out.statistics.insert (out.statistics.end (), continuation.statistics.begin (), continuation.statistics.end ());
  out.displacements.insert (out.displacements.end (), continuation.displacements.begin () + kept,
                            continuation.displacements.end ());
  out.parents.insert (out.parents.end (), continuation.parents.begin () + kept, continuation.parents.end ());
  out.insertion_normals.insert (out.insertion_normals.end (), continuation.insertion_normals.begin () + kept,
                                continuation.insertion_normals.end ());
  out.points = std::move (continuation.points);
  out.normals = std::move (continuation.normals);
  out.curvatures = std::move (continuation.curvatures);
  out.final_projection_failures = continuation.final_projection_failures;
}

namespace {

using detail::acceptCandidates;
using detail::BuildState;
using detail::Cloud;
using detail::coarseRadius;
using detail::Index;
using detail::insertAccepted;
using detail::keepWantedMost;
using detail::StepCounters;
using detail::StepState;
using detail::Survivor;

/** Everything wrong with the input of buildHierarchy, or empty. */
std::string
checkBuildInput (const Cloud::ConstPtr& base, const std::vector<Eigen::Vector3f>& base_orientation,
                 const BuildOptions& options)
{
  mls::MLSParameters check = options.mls;
  check.h = 1.0;
  if (!check.valid ())
    return "invalid MLS parameters (order 1..4, cutoff > 0, rounds >= 0)";
  if (options.max_points > 0 && options.displacement_hook)
    return "a point budget cannot be combined with a displacement hook (a decoder could not tell the dropped "
           "points)";
  if (const std::string bad = checkSchedule (options.schedule); !bad.empty ())
    return "invalid schedule: " + bad;
  if (!(options.reference_width >= 0.0 && std::isfinite (options.reference_width)) ||
      !(options.final_width >= 0.0 && std::isfinite (options.final_width)))
    return "reference and final widths must be finite and >= 0";
  if (!base || base->size () < 3)
    return "the base set needs at least 3 points";
  if (base_orientation.size () != base->size ())
    return "one orientation per base point is needed";
  for (const auto& p : *base)
    if (!pcl::isFinite (p))
      return "the base set has a non-finite point";
  return {};
}

/** P_0 = the base set, and R's index (its search radius that of the first level's fits to R). */
void
startHierarchy (BuildState& b, const Cloud::ConstPtr& base, const std::vector<Eigen::Vector3f>& base_orientation,
                const Cloud::ConstPtr& reference)
{
  b.points = pcl::make_shared<Cloud> (*base);
  b.orientation = base_orientation;
  if (b.options.fit_normals)
  {
    b.fit_normals = base_orientation;
    b.fit_curvatures.assign (base->size (), 0.0f);
  }
  b.out.level_offsets = {0, base->size ()};
  b.out.displacements.assign (base->size (), 0.0);
  b.out.parents.assign (base->size (), -1);
  b.out.insertion_normals = base_orientation;
  if (reference && !reference->empty ())
  {
    mls::MLSParameters reference_params = b.options.mls;
    reference_params.h = b.options.reference_width > 0.0 ? b.options.reference_width : b.options.schedule.front ().h;
    b.reference = std::make_unique<Index> (reference, b.options.mls.kernel, reference_params.searchRadius ());
  }
}

/** The parameters of step \a step: the level's fits and those to R. */
StepState
stepParameters (const BuildState& b, std::size_t step)
{
  StepState st;
  st.start = std::chrono::steady_clock::now ();
  st.step = step;
  st.level = b.options.schedule[step];
  const double h = st.level.h;
  st.reference_width = b.options.reference_width > 0.0 ? b.options.reference_width : h;
  st.params = b.options.mls;
  st.params.h = h;
  st.params.max_settle_steps = 0;
  mls::MLSParameters reference_params = st.params;
  reference_params.h = st.reference_width;
  // The coarse fit to R (when reference_width < h) only centres the fine one: R's points that can
  // matter lie within reference_params.searchRadius () of the normal line and within h of q along it
  // (|Delta| <= h), so within h + that radius of q. The compact kernel gathers no farther
  // (docs/DESIGN.md 4); the Gaussian keeps format 1's encoder, the full cutoff.
  st.fit_to_reference.level = st.params;
  st.fit_to_reference.reference = reference_params;
  st.fit_to_reference.coarse_radius = coarseRadius (st.params, reference_params);
  st.fit_to_reference.interpolate = b.options.interpolate_reference;
  st.source_count = b.points->size ();
  return st;
}

/** The index of P_i, and with local widths P_i's mean spacing (each point's width comes in step 1). */
void
indexSource (const BuildState& b, StepState& st)
{
  st.tree = std::make_unique<Index> (b.points, st.params.kernel, st.params.searchRadius ());
  if (b.options.local_widths)
  {
    st.mean_spacing = mls::estimatePointSpacing (*b.points, static_cast<unsigned int> (b.threads));
    if (st.mean_spacing > 0.0)
      st.widths.assign (st.source_count, st.level.h);
  }
}

/** The statistics of a step before its insertions (steps 1 and 2). */
LevelStatistics
acceptanceStatistics (const BuildState& b, const StepState& st, const StepCounters& counters,
                      std::size_t rejected_budget, std::size_t accepted)
{
  LevelStatistics stats;
  stats.parameters = st.level;
  stats.reference_width = b.reference ? st.reference_width : 0.0;
  stats.source_points = st.source_count;
  stats.source_projection_failures = counters.source_failures;
  stats.candidates = counters.candidates;
  stats.rejected_distance = counters.rejected_distance;
  stats.rejected_hull = counters.rejected_hull;
  stats.rejected_lift = counters.rejected_lift;
  stats.rejected_density = counters.rejected_density;
  stats.settled_points = counters.settled;
  stats.rejected_budget = rejected_budget;
  stats.accepted = accepted;
  return stats;
}

/** The step's statistics and level offset recorded; false when the caller cancels. */
bool
finishStep (BuildState& b, const StepState& st, LevelStatistics& stats)
{
  stats.seconds = std::chrono::duration<double> (std::chrono::steady_clock::now () - st.start).count ();
  b.out.statistics.push_back (stats);
  b.out.level_offsets.push_back (b.points->size ());
  return b.progress.report (st.step, 1.0) || b.cancelled ();
}

/** One step P_i -> P_{i+1}: steps 1 to 5 of buildHierarchy's documentation. */
bool
refineStep (BuildState& b, std::size_t step)
{
  StepState st = stepParameters (b, step);
  if (b.options.max_points > 0 && st.source_count >= b.options.max_points)
  {
    // The budget is spent: this step adds nothing (and looks at no candidate).
    LevelStatistics stats;
    stats.parameters = st.level;
    stats.source_points = st.source_count;
    b.out.statistics.push_back (stats);
    b.out.level_offsets.push_back (st.source_count);
    return b.progress.report (step, 1.0) || b.cancelled ();
  }
  indexSource (b, st);
  StepCounters counters;
  std::vector<Survivor> accepted;
  if (!acceptCandidates (b, st, accepted, counters))
    return false;
  if (step == 0 && counters.source_failures == st.source_count)
  {
    b.error = "no point of the base set has a valid MLS projection (the points are collinear, coincident, "
              "or too sparse for h = " +
              std::to_string (st.level.h) + ")";
    return false;
  }
  const std::size_t rejected_budget =
    b.options.max_points > 0 ? keepWantedMost (b.options.max_points, st.source_count, accepted) : 0;
  LevelStatistics stats = acceptanceStatistics (b, st, counters, rejected_budget, accepted.size ());
  return insertAccepted (b, st, accepted, stats) && finishStep (b, st, stats);
}

/** The output geometry of the steps done into \a out (b.out itself, or a copy of it): every point
 * projected onto S_{P_i} (width \a final_width) for its normal and curvature, or with fit_normals (and
 * a step) its latest projection's; without a final width, the normals are the reference planes'. With
 * \a keep, \a b is left as it was (copies), else its points and normals are moved into \a out. */
bool
outputGeometry (BuildState& b, double final_width, bool keep, Hierarchy& out)
{
  const std::size_t steps = b.out.level_offsets.size () - 2;
  out.normals = b.orientation;
  if (final_width > 0.0 && b.options.fit_normals && steps > 0)
  {
    out.normals = keep ? b.fit_normals : std::move (b.fit_normals);
    out.curvatures = keep ? b.fit_curvatures : std::move (b.fit_curvatures);
    for (std::size_t k = 0; k < out.normals.size (); ++k)
      if (!(out.normals[k].squaredNorm () > 0.0f)) // never projected (as a failed final projection)
      {
        out.normals[k] = b.orientation[k];
        ++out.final_projection_failures;
      }
  }
  else if (final_width > 0.0)
  {
    mls::MLSParameters params = b.options.mls;
    params.h = final_width;
    params.max_settle_steps = 0;
    const auto report = [&] (double f) { return b.progress.report (b.options.schedule.size (), f); };
    if (!detail::computeSurfaceGeometry (b.points, b.orientation, params, {}, {}, b.options.curvature_field, b.threads,
                                         report, out.normals, out.curvatures, out.final_projection_failures))
      return b.cancelled ();
  }
  out.points = keep ? *b.points : std::move (*b.points);
  return true;
}

} // namespace

/** A build in progress: its options, output and error, which the BuildState refers to. */
struct HierarchyStepper::State
{
  explicit State (const BuildOptions& o) : options (o), build (options, out, error) {}
  BuildOptions options;
  Hierarchy out;
  std::string error;
  BuildState build;
};

HierarchyStepper::HierarchyStepper () = default;
HierarchyStepper::~HierarchyStepper () = default;
HierarchyStepper::HierarchyStepper (HierarchyStepper&&) noexcept = default;
HierarchyStepper& HierarchyStepper::operator= (HierarchyStepper&&) noexcept = default;

bool
HierarchyStepper::start (const Cloud::ConstPtr& base, const std::vector<Eigen::Vector3f>& base_orientation,
                         const Cloud::ConstPtr& reference, const BuildOptions& options, std::string& error)
{
  state_.reset ();
  error = checkBuildInput (base, base_orientation, options);
  if (!error.empty ())
    return false;
  state_ = std::make_unique<State> (options);
  startHierarchy (state_->build, base, base_orientation, reference);
  return true;
}

std::size_t
HierarchyStepper::steps () const
{
  return state_ ? state_->out.level_offsets.size () - 2 : 0;
}

bool
HierarchyStepper::step (std::string& error)
{
  if (!state_ || steps () >= state_->options.schedule.size ())
  {
    error = state_ ? "every step of the schedule is done" : "the hierarchy was not started";
    return false;
  }
  if (refineStep (state_->build, steps ()))
    return true;
  error = state_->error;
  state_.reset ();
  return false;
}

bool
HierarchyStepper::snapshot (double final_width, Hierarchy& out, std::string& error)
{
  out.clear ();
  if (!state_)
  {
    error = "the hierarchy was not started";
    return false;
  }
  out = state_->out;
  if (outputGeometry (state_->build, final_width, true, out))
    return true;
  error = state_->error;
  out.clear ();
  return false;
}

bool
HierarchyStepper::finish (Hierarchy& out, std::string& error)
{
  out.clear ();
  if (!state_)
  {
    error = "the hierarchy was not started";
    return false;
  }
  const bool done = outputGeometry (state_->build, state_->options.final_width, false, state_->out);
  if (done)
    out = std::move (state_->out);
  else
    error = state_->error;
  state_.reset ();
  return done;
}

bool
buildHierarchy (const Cloud::ConstPtr& base, const std::vector<Eigen::Vector3f>& base_orientation,
                const Cloud::ConstPtr& reference, const BuildOptions& options, Hierarchy& out, std::string& error)
{
  out.clear ();
  HierarchyStepper stepper;
  if (!stepper.start (base, base_orientation, reference, options, error))
    return false;
  for (std::size_t step = 0; step < options.schedule.size (); ++step)
    if (!stepper.step (error))
      return false;
  return stepper.finish (out, error);
}

} // namespace refine
} // namespace pcl_ppss
