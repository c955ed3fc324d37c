// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/common/thread_count.h>
#include <pcl_ppss/mls/linear_height.h>
#include <pcl_ppss/mls/neighbour_index.h>
#include <pcl_ppss/mls/mls_projection.h>
#include <pcl_ppss/refine/candidates.h>
#include <pcl_ppss/refine/detail/convex_hull.h>
#include <pcl_ppss/refine/detail/grid_hash.h>
#include <pcl_ppss/refine/hierarchy_builder.h>
#include <pcl_ppss/refine/spacing_map.h>
#include <pcl_ppss/mls/point_spacing.h>

#include "parallel_for.h"
#include "surface_geometry.h"

#include <pcl/common/point_tests.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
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

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Index = mls::NeighbourIndex<pcl::PointXYZ>;

/** A candidate that passed everything decided from P alone (criteria 1 against P, and 2). */
struct Survivor
{
  Eigen::Vector3d position;
  std::size_t parent;
  double priority; ///< target x 2^-u (1 x 2^-u without a target): smaller is wanted more (point budget only)
  double target;   ///< the target spacing there (1 without a target)
  double dither;   ///< u
};

/** Step 3's result for one accepted candidate. */
struct Pending
{
  Eigen::Vector3d on_surface = Eigen::Vector3d::Zero ();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ ();
  double mean_curvature = 0.0;
  Eigen::Vector3f surface_normal = Eigen::Vector3f::UnitZ (); ///< fit_normals: g_P's normal there
  float curvature = 0.0f;                                     ///< fit_normals: curvature_field there
  double delta = 0.0;
  bool valid = false;
};

/** Per-thread buffers: nothing is allocated per point once they are warm. */
struct Scratch
{
  mls::Neighbourhood neighbours;
  mls::Neighbourhood reference_neighbours;
  mls::SearchScratch search;
  std::vector<Candidate> candidates;
  std::vector<Eigen::Vector2d> plane_coordinates;
  std::vector<Eigen::Vector2d> hull_points;
  std::vector<double> distances;
};

struct StepCounters
{
  std::size_t source_failures = 0, candidates = 0, rejected_distance = 0, rejected_hull = 0, rejected_lift = 0,
              rejected_density = 0, settled = 0;
  void add (const StepCounters& o)
  {
    settled += o.settled;
    source_failures += o.source_failures;
    candidates += o.candidates;
    rejected_distance += o.rejected_distance;
    rejected_hull += o.rejected_hull;
    rejected_lift += o.rejected_lift;
    rejected_density += o.rejected_density;
  }
};

Eigen::Vector3d
positionOf (const pcl::PointXYZ& p)
{
  return {p.x, p.y, p.z};
}

/** Reports progress in thousandths of the whole build; false when the caller cancels. */
class Progress
{
public:
  Progress (const ProgressCallback& callback, std::size_t stages) : callback_ (callback), total_ (1000 * stages) {}
  bool report (std::size_t stage, double fraction) const
  {
    return ProgressSpan (callback_, 1000 * stage, 1000 * (stage + 1), total_).fraction (fraction);
  }

private:
  const ProgressCallback& callback_;
  std::size_t total_;
};

/** How the displacements towards R are measured at one level. */
struct ReferenceFit
{
  mls::MLSParameters level;     ///< the level's fits (h_i)
  mls::MLSParameters reference; ///< the fits to R (reference_width)
  double coarse_radius = 0.0;   ///< R's neighbours of the centring fit
  bool interpolate = false;     ///< BuildOptions::interpolate_reference
};

/** Where P_i counts as sparse (local widths): its spacing this many times the mean; below, h_i
 * (a uniform sample's spacings scatter by +-20% about the mean, which would widen half its points). */
constexpr double sparse_ratio = 1.5;

/** The local width of p in a step with widths (BuildOptions::local_widths): \a h x s(p) / (sparse_ratio
 * x \a mean_spacing), s(p) = spacingOfNeighbours of P_i at p, within [h, 4 h] (only widened: where P_i is
 * sparser than on average, e.g. where R's density stopped it early). A function of P_i alone, so a
 * decoder computes the same. \a s.neighbours holds P_i within the level's search radius of p on entry
 * (the projection's neighbourhood; searched again, at most 3 times doubled, when it holds fewer than k
 * points), and P_i within the returned width's search radius on return. */
double
localWidth (const Index& tree, const Eigen::Vector3d& p, const mls::MLSParameters& level, double mean_spacing,
            Scratch& s)
{
  constexpr int k = local_spacing_neighbours;
  const double h = level.h;
  double radius = level.searchRadius (), width = 4.0 * h;
  for (int doubling = 0; doubling < 3; ++doubling) // an isolated point: the widest width
  {
    if (s.neighbours.size () >= static_cast<std::size_t> (k))
    {
      const double local = spacingOfNeighbours (s.neighbours, p, k, s.distances);
      width = h * std::clamp (local / (sparse_ratio * mean_spacing), 1.0, 4.0);
      break;
    }
    radius *= 2.0;
    tree.gather (p, radius, s.neighbours, s.search);
  }
  mls::MLSParameters at = level;
  at.h = width;
  if (at.searchRadius () != radius)
    tree.gather (p, at.searchRadius (), s.neighbours, s.search);
  return width;
}

/** R's neighbours of the centring fit (see the step loop): within h + the fine fit's radius for the
 * compact kernel, the level's full radius for the Gaussian (format 1's encoder). */
double
coarseRadius (const mls::MLSParameters& level, const mls::MLSParameters& reference)
{
  return level.kernel == mls::WeightKernel::Compact
           ? std::min (level.searchRadius (), level.h + reference.searchRadius ())
           : level.searchRadius ();
}

/** g_R on \a frame, centred \a offset along its normal; NaN height when R has no point there. */
double
referenceHeight (const mls::ReferencePlane& frame, double offset, const Index& reference, const ReferenceFit& fit,
                 Scratch& s)
{
  mls::ReferencePlane centred = frame;
  if (offset != 0.0)
    centred.q += offset * frame.frame.n;
  reference.gather (centred.q, fit.reference.searchRadius (), s.reference_neighbours, s.search);
  const mls::PolynomialFit g_r = mls::fitLocalPolynomial (centred, s.reference_neighbours, fit.reference);
  if (g_r.status == mls::FitStatus::NoNeighbours)
    return std::numeric_limits<double>::quiet_NaN ();
  return offset + g_r.polynomial.heightAtOrigin ();
}

/** Eq. (4): Delta = g_R(0,0) - g_P(0,0), both measured from q along n on the frame of H_P(a_j); NaN
 * ("no surface of R here") when |Delta| > h_i or the displaced point has no point of R within
 * reference_width: over R's holes, or where S_P followed the wrong sheet of a part thinner than h_i.
 * With reference_width < h_i, S_P may lie farther from R than S_R's width reaches (R's neighbours of q
 * would all be on one side, and g_R(0,0) an extrapolation): a first fit at the level's width finds the
 * height z of R above q, and the fit at reference_width is centred there, on the same frame moved by z.
 * The compact kernel first tries the fit at q itself, and keeps it where R lies well inside its
 * window (|g_R(0,0)| <= reference_width / 4): most candidates, once S_P is close to R. */
double
displacementToReference (const mls::MLSResult& on_p, const Index& reference, const ReferenceFit& fit, Scratch& s)
{
  const double no_surface = std::numeric_limits<double>::quiet_NaN ();
  const double h = fit.level.h, reference_width = fit.reference.h;
  double height = no_surface;
  if (reference_width < h && fit.level.kernel == mls::WeightKernel::Compact)
  {
    const double direct = referenceHeight (on_p.plane, 0.0, reference, fit, s);
    if (std::abs (direct) <= 0.25 * reference_width)
      height = direct;
  }
  if (std::isnan (height))
  {
    double offset = 0.0;
    if (reference_width < h)
    {
      reference.gather (on_p.plane.q, fit.coarse_radius, s.reference_neighbours, s.search);
      const mls::PolynomialFit coarse = mls::fitLocalPolynomial (on_p.plane, s.reference_neighbours, fit.level);
      if (coarse.status == mls::FitStatus::NoNeighbours)
        return no_surface;
      offset = coarse.polynomial.heightAtOrigin ();
    }
    height = referenceHeight (on_p.plane, offset, reference, fit, s);
    if (std::isnan (height))
      return no_surface;
  }
  if (fit.interpolate)
  { // R's own points: their interpolant where it covers the candidate and stays near g_R
    const std::optional<double> linear =
      mls::interpolatedHeight (on_p.plane.q, on_p.plane.frame, s.reference_neighbours);
    if (linear && std::abs (*linear - height) < reference_width)
      height = *linear;
  }
  const double delta = height - on_p.polynomial.heightAtOrigin ();
  // R has a surface here only if the displaced point is near R's points.
  const Eigen::Vector3d placed = mls::mlsPoint (on_p.point, delta, on_p.plane.normal ()); // Eq. (6)
  double nearest2 = std::numeric_limits<double>::infinity ();
  for (const auto& x : s.reference_neighbours.positions)
    nearest2 = std::min (nearest2, (x - placed).squaredNorm ());
  if (!(std::abs (delta) <= h) || !(nearest2 <= reference_width * reference_width))
    return no_surface;
  return delta;
}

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

/** What the stages of a build share: the growing point set (P_0, then P_1, ...: the levels in order),
 * its points' latest normals, R's index and the output. */
struct BuildState
{
  BuildState (const BuildOptions& o, Hierarchy& h, std::string& e)
    : options (o), out (h), error (e), progress (o.progress, o.schedule.size () + (o.final_width > 0.0 ? 1 : 0)),
      threads (threadCount (o.threads))
  {}
  /** Sets the error "cancelled" and returns false. */
  bool cancelled () const
  {
    error = "cancelled";
    return false;
  }

  const BuildOptions& options;
  Hierarchy& out;
  std::string& error;
  Progress progress;
  int threads;
  Cloud::Ptr points;                        ///< P_i, in level order
  std::vector<Eigen::Vector3f> orientation; ///< of every point: a direction its next normal agrees with
  std::vector<Eigen::Vector3f> fit_normals; ///< fit_normals: every point's latest surface normal
  std::vector<float> fit_curvatures;        ///< fit_normals: and its curvature
  std::unique_ptr<Index> reference;         ///< R, null without a reference
};

/** One step's parameters and its index of P_i: what every stage of the step reads. */
struct StepState
{
  std::size_t step = 0;
  LevelParameters level;        ///< (rho_i, h_i)
  double reference_width = 0.0; ///< the h of S_R at this step
  mls::MLSParameters params;    ///< the level's fits (h_i, no settling)
  ReferenceFit fit_to_reference;
  std::size_t source_count = 0; ///< |P_i|
  std::unique_ptr<Index> tree;  ///< P_i
  std::vector<double> widths;   ///< local widths: each projected point's h (step 1); empty: h_i everywhere
  double mean_spacing = 0.0;    ///< P_i's, with local widths
  std::chrono::steady_clock::time_point start;
};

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
    st.mean_spacing = mls::estimatePointSpacing (*b.points);
    if (st.mean_spacing > 0.0)
      st.widths.assign (st.source_count, st.level.h);
  }
}

/** With a settled ratio: p's target spacing is so far above rho that no candidate of its disc would refine. */
bool
isSettled (const BuildOptions& options, const StepState& st, const Eigen::Vector3d& p)
{
  if (!(options.settled_ratio > 0.0 && options.target_spacing))
    return false;
  SpacingQuery at_p;
  at_p.position = p;
  at_p.level = static_cast<int> (st.step);
  return options.target_spacing (at_p) >= options.settled_ratio * st.level.rho;
}

/** Step 1 at one point p of P_i, once p is projected: what its candidates are tested with. */
struct SourcePoint
{
  std::size_t index = 0; ///< k: p = P_i[k], the candidates' parent
  Eigen::Vector3d p;
  double width = 0.0;    ///< h at p
  double max_lift = 0.0; ///< beyond it p's neighbourhood (the search radius) may miss P's points within h of a_j
  SpacingQuery query;    ///< the target spacing's question, at p's projection
};

/** Step 1's criteria for one candidate c of p, decided from p's neighbourhood (s.neighbours, and their
 * plane coordinates): within p's reach, wanted by the target spacing (refinesAt), no point of P_i
 * closer than rho (criterion 1 against P) and inside the convex hull of the plane projections of the
 * points of P_i within h of c (insideConvexHull, criterion 2). */
bool
candidateSurvives (const BuildOptions& options, const StepState& st, const Candidate& c, SourcePoint& at, Scratch& s,
                   StepCounters& counters, Survivor& survivor)
{
  const double rho = st.level.rho, rho2 = rho * rho, width2 = at.width * at.width;
  if (!((c.position - at.p).norm () <= at.max_lift))
  {
    ++counters.rejected_lift;
    return false;
  }
  s.hull_points.clear ();
  for (std::size_t m = 0; m < s.neighbours.size (); ++m)
  {
    const double d2 = (s.neighbours.positions[m] - c.position).squaredNorm ();
    if (d2 < rho2)
    {
      ++counters.rejected_distance;
      return false;
    }
    if (d2 < width2)
      s.hull_points.push_back (s.plane_coordinates[m]);
  }
  if (!detail::insideConvexHull (c.uv, s.hull_points))
  {
    ++counters.rejected_hull;
    return false;
  }
  // The target last: most candidates fail the distance test, which costs less than a target query.
  double target = 1.0, dither = 0.0;
  if (options.target_spacing || options.max_points > 0)
    dither = candidateDither (c.position, rho);
  if (options.target_spacing)
  {
    at.query.position = c.position;
    target = options.target_spacing (at.query);
    // Thinned after packing: one that would never be kept is not packed either.
    if (options.thin_after_packing ? !(densityKeepFraction (target, rho) > 0.0) : !refinesAt (target, rho, dither))
    {
      ++counters.rejected_density;
      return false;
    }
  }
  survivor = {c.position, at.index, target * std::exp2 (-dither), target, dither};
  return true;
}

/** Step 1 (parallel) for p = P_i[k]: p projected onto S_P, its plane sampled on the grid (a rho, b rho)
 * within h and lifted by g_P(p) (generateCandidates); the candidates that pass candidateSurvives are
 * appended to \a survivors. Writes p's orientation and local width only. */
void
survivorsOfPoint (BuildState& b, StepState& st, std::size_t k, Scratch& s, std::vector<Survivor>& survivors,
                  StepCounters& counters)
{
  SourcePoint at;
  at.index = k;
  at.p = positionOf ((*b.points)[k]);
  if (isSettled (b.options, st, at.p))
  {
    ++counters.settled;
    return;
  }
  mls::MLSParameters params = st.params;
  st.tree->gather (at.p, params.searchRadius (), s.neighbours, s.search);
  if (!st.widths.empty ())
    params.h = st.widths[k] = localWidth (*st.tree, at.p, st.params, st.mean_spacing, s);
  at.width = params.h;
  at.max_lift = params.searchRadius () - at.width - st.level.rho;
  const mls::MLSResult projection =
    mls::projectPoint (at.p, s.neighbours, params, 0.0, b.orientation[k].cast<double> ());
  if (!projection.valid ())
  {
    ++counters.source_failures;
    return;
  }
  b.orientation[k] = projection.plane.normal ().cast<float> ();
  if (b.options.fit_normals)
  {
    b.fit_normals[k] = projection.geometry.normal.cast<float> ();
    b.fit_curvatures[k] = static_cast<float> (mls::curvatureOf (projection, b.options.curvature_field));
  }
  const mls::LocalFrame& frame = projection.plane.frame;
  s.plane_coordinates.resize (s.neighbours.size ());
  for (std::size_t m = 0; m < s.neighbours.size (); ++m)
  {
    const Eigen::Vector3d d = s.neighbours.positions[m] - projection.plane.q;
    s.plane_coordinates[m] = {d.dot (frame.e1), d.dot (frame.e2)};
  }
  generateCandidates (projection, st.level.rho, at.width, s.candidates);
  counters.candidates += s.candidates.size ();
  at.query.normal = projection.plane.normal ();
  at.query.mean_curvature = projection.geometry.meanCurvature ();
  at.query.level = static_cast<int> (st.step);
  Survivor survivor;
  for (const Candidate& c : s.candidates)
    if (candidateSurvives (b.options, st, c, at, s, counters, survivor))
      survivors.push_back (survivor);
}

/** Step 2 (sequential, in point then grid order) for one point's survivors: accepted when no accepted
 * candidate is closer than rho (criterion 1, PointGridHash); thinned after packing, then kept when its
 * dither is below the target's keep fraction. */
void
acceptSurvivors (const BuildOptions& options, double rho, const std::vector<Survivor>& survivors,
                 detail::PointGridHash& grid, std::vector<Survivor>& accepted, StepCounters& counters)
{
  for (const Survivor& survivor : survivors)
  {
    if (grid.anyCloserThan (survivor.position, rho))
    {
      ++counters.rejected_distance;
      continue;
    }
    grid.insert (survivor.position);
    if (options.thin_after_packing && options.target_spacing &&
        !(survivor.dither < densityKeepFraction (survivor.target, rho)))
    {
      ++counters.rejected_density;
      continue;
    }
    accepted.push_back (survivor);
  }
}

/** Points and candidates are handled in groups of this many, so that only one group's survivors or
 * projections are held (the order, and so the result, is that of one pass over all). */
constexpr std::size_t stage_group = std::size_t (1) << 14;

/** Steps 1 and 2, group by group of points of P_i in point order: the candidates accepted, in
 * acceptance order. False when cancelled. */
bool
acceptCandidates (BuildState& b, StepState& st, std::vector<Survivor>& accepted, StepCounters& counters)
{
  std::vector<std::vector<Survivor>> survivors_of;
  std::vector<StepCounters> counters_of;
  detail::PointGridHash grid (st.level.rho);
  for (std::size_t begin = 0; begin < st.source_count; begin += stage_group)
  {
    const std::size_t count = std::min (stage_group, st.source_count - begin);
    survivors_of.assign (count, {});
    counters_of.assign (count, {});
    const auto report = [&] (double f) {
      return b.progress.report (st.step, 0.45 * (static_cast<double> (begin) + f * static_cast<double> (count)) /
                                           static_cast<double> (st.source_count));
    };
    const auto survivors_in_group = [&] (std::size_t i, Scratch& s) {
      survivorsOfPoint (b, st, begin + i, s, survivors_of[i], counters_of[i]);
    };
    if (!detail::parallelFor<Scratch> (count, b.threads, survivors_in_group, report))
      return b.cancelled ();
    for (const auto& c : counters_of)
      counters.add (c);
    for (const auto& survivors : survivors_of)
      acceptSurvivors (b.options, st.level.rho, survivors, grid, accepted, counters);
  }
  return true;
}

/** Step 2 with a point budget: the accepted candidates wanted most (smallest priority; ties in
 * acceptance order), as many as fit; the priority ranks like refinesAt, so the cut is a dithered band
 * too. Returns how many were dropped. */
std::size_t
keepWantedMost (std::size_t max_points, std::size_t source_count, std::vector<Survivor>& accepted)
{
  const std::size_t room = max_points > source_count ? max_points - source_count : 0;
  if (accepted.size () <= room)
    return 0;
  std::vector<std::size_t> order (accepted.size ());
  for (std::size_t j = 0; j < order.size (); ++j)
    order[j] = j;
  const auto wanted_first = [&] (std::size_t a, std::size_t b) {
    return accepted[a].priority < accepted[b].priority || (accepted[a].priority == accepted[b].priority && a < b);
  };
  std::nth_element (order.begin (), order.begin () + static_cast<std::ptrdiff_t> (room), order.end (), wanted_first);
  order.resize (room);
  std::sort (order.begin (), order.end ());
  std::vector<Survivor> kept;
  kept.reserve (room);
  for (const std::size_t j : order)
    kept.push_back (accepted[j]);
  const std::size_t dropped = accepted.size () - room;
  accepted = std::move (kept);
  return dropped;
}

/** Step 3 (parallel) for one accepted candidate a_j: projected onto S_P (the parent's width and
 * normal), giving H_P(a_j) and g_P; then Delta towards S_R on that frame (Eq. 4). */
Pending
projectAccepted (const BuildState& b, const StepState& st, const Survivor& a, Scratch& s)
{
  Pending r;
  ReferenceFit fit = st.fit_to_reference;
  if (!st.widths.empty ())
  {
    fit.level.h = st.widths[a.parent]; // the parent's width
    fit.coarse_radius = coarseRadius (fit.level, fit.reference);
  }
  st.tree->gather (a.position, fit.level.searchRadius (), s.neighbours, s.search);
  const mls::MLSResult on_p =
    mls::projectPoint (a.position, s.neighbours, fit.level, 0.0, b.orientation[a.parent].cast<double> ());
  if (!on_p.valid ())
    return r;
  r.valid = true;
  r.on_surface = on_p.point;
  r.normal = on_p.plane.normal ();
  r.mean_curvature = on_p.geometry.meanCurvature ();
  r.surface_normal = on_p.geometry.normal.cast<float> ();
  r.curvature = static_cast<float> (mls::curvatureOf (on_p, b.options.curvature_field));
  if (!b.reference)
    return r;
  const double local_h = b.options.reference_width_at ? b.options.reference_width_at (on_p.point) : 0.0;
  if (local_h > 0.0)
  {
    fit.reference.h = local_h;
    fit.coarse_radius = coarseRadius (fit.level, fit.reference);
  }
  r.delta = displacementToReference (on_p, *b.reference, fit, s);
  return r;
}

/** Step 4 (sequential, acceptance order): the hook turns Delta into the displacement placed (Delta
 * itself without a hook); NaN leaves the point out. False when the hook returns an infinite value. */
bool
displacementOf (const BuildState& b, std::size_t step, const Survivor& a, const Pending& r, InsertionContext& context,
                double& displacement)
{
  displacement = r.delta;
  if (!b.options.displacement_hook)
    return true;
  context.parent = a.parent;
  context.candidate = a.position;
  context.on_surface = r.on_surface;
  context.normal = r.normal;
  context.mean_curvature = r.mean_curvature;
  displacement = b.options.displacement_hook (context, r.delta);
  ++context.index;
  if (std::isinf (displacement))
  {
    b.error = "the displacement hook returned an infinite value (level " + std::to_string (step) + ")";
    return false;
  }
  return true;
}

/** Step 5: the point q + g_P(0,0) n + displacement n (Eq. 6) joins P_{i+1}, in float. */
void
placePoint (BuildState& b, const Survivor& a, const Pending& r, double displacement)
{
  const Eigen::Vector3d placed = mls::mlsPoint (r.on_surface, displacement, r.normal); // Eq. (6)
  b.points->push_back (pcl::PointXYZ (static_cast<float> (placed.x ()), static_cast<float> (placed.y ()),
                                      static_cast<float> (placed.z ())));
  b.orientation.push_back (r.normal.cast<float> ());
  if (b.options.fit_normals)
  {
    b.fit_normals.push_back (r.surface_normal);
    b.fit_curvatures.push_back (r.curvature);
  }
  b.out.insertion_normals.push_back (r.normal.cast<float> ());
  b.out.displacements.push_back (displacement);
  b.out.parents.push_back (static_cast<pcl::index_t> (a.parent));
}

/** Steps 3 to 5, group by group of accepted candidates in acceptance order (the projections read P_i
 * only, never the points placed so far). Fills stats' insertion counts; false when cancelled or when
 * the hook fails. */
bool
insertAccepted (BuildState& b, const StepState& st, const std::vector<Survivor>& accepted, LevelStatistics& stats)
{
  InsertionContext context;
  context.level = static_cast<int> (st.step);
  context.count = accepted.size ();
  double sum_abs = 0.0;
  std::vector<Pending> pending;
  b.points->reserve (st.source_count + accepted.size ());
  for (std::size_t begin = 0; begin < accepted.size (); begin += stage_group)
  {
    const std::size_t count = std::min (stage_group, accepted.size () - begin);
    pending.assign (count, Pending ());
    const auto report = [&] (double f) {
      return b.progress.report (st.step, 0.45 + 0.5 * (static_cast<double> (begin) + f * static_cast<double> (count)) /
                                                  static_cast<double> (accepted.size ()));
    };
    const auto project_in_group = [&] (std::size_t i, Scratch& s) {
      pending[i] = projectAccepted (b, st, accepted[begin + i], s);
    };
    if (!detail::parallelFor<Scratch> (count, b.threads, project_in_group, report))
      return b.cancelled ();
    for (std::size_t i = 0; i < count; ++i)
    {
      const Survivor& a = accepted[begin + i];
      double displacement = 0.0;
      if (!pending[i].valid)
        ++stats.projection_failures;
      else if (!displacementOf (b, st.step, a, pending[i], context, displacement))
        return false;
      else if (std::isnan (displacement))
        ++stats.rejected_reference;
      else
      {
        placePoint (b, a, pending[i], displacement);
        sum_abs += std::abs (displacement);
        stats.max_abs_displacement = std::max (stats.max_abs_displacement, std::abs (displacement));
      }
    }
  }
  stats.inserted = b.points->size () - st.source_count;
  stats.mean_abs_displacement = stats.inserted > 0 ? sum_abs / static_cast<double> (stats.inserted) : 0.0;
  return true;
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

/** The output geometry: every point projected onto S_{P_L} (width final_width) for its normal and
 * curvature, or with fit_normals (and a step) its latest projection's; without final_width, the
 * normals are the reference planes'. */
bool
finalGeometry (BuildState& b)
{
  b.out.normals = b.orientation;
  if (b.options.final_width > 0.0 && b.options.fit_normals && !b.options.schedule.empty ())
  {
    b.out.normals = std::move (b.fit_normals);
    b.out.curvatures = std::move (b.fit_curvatures);
    for (std::size_t k = 0; k < b.out.normals.size (); ++k)
      if (!(b.out.normals[k].squaredNorm () > 0.0f)) // never projected (as a failed final projection)
      {
        b.out.normals[k] = b.orientation[k];
        ++b.out.final_projection_failures;
      }
  }
  else if (b.options.final_width > 0.0)
  {
    mls::MLSParameters params = b.options.mls;
    params.h = b.options.final_width;
    params.max_settle_steps = 0;
    const auto report = [&] (double f) { return b.progress.report (b.options.schedule.size (), f); };
    if (!detail::computeSurfaceGeometry (b.points, b.orientation, params, {}, {}, b.options.curvature_field, b.threads,
                                         report, b.out.normals, b.out.curvatures, b.out.final_projection_failures))
      return b.cancelled ();
  }
  b.out.points = std::move (*b.points);
  return true;
}

} // namespace

bool
buildHierarchy (const Cloud::ConstPtr& base, const std::vector<Eigen::Vector3f>& base_orientation,
                const Cloud::ConstPtr& reference, const BuildOptions& options, Hierarchy& out, std::string& error)
{
  out.clear ();
  error = checkBuildInput (base, base_orientation, options);
  if (!error.empty ())
    return false;
  BuildState b (options, out, error);
  startHierarchy (b, base, base_orientation, reference);
  for (std::size_t step = 0; step < options.schedule.size (); ++step)
    if (!refineStep (b, step))
      return false;
  return finalGeometry (b);
}

} // namespace refine
} // namespace pcl_ppss
