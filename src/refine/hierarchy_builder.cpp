// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/mls/neighbour_index.h>
#include <pcl_ppss/mls/mls_projection.h>
#include <pcl_ppss/refine/candidates.h>
#include <pcl_ppss/refine/convex_hull.h>
#include <pcl_ppss/refine/grid_hash.h>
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
  mls::MLSParameters reference; ///< the fits to R (reference_h)
  double coarse_radius = 0.0;   ///< R's neighbours of the centring fit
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
  return level.kernel == mls::WeightKernel::Compact ? std::min (level.searchRadius (), level.h + reference.searchRadius ())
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
 * reference_h: over R's holes, or where S_P followed the wrong sheet of a part thinner than h_i.
 * With reference_h < h_i, S_P may lie farther from R than S_R's width reaches (R's neighbours of q
 * would all be on one side, and g_R(0,0) an extrapolation): a first fit at the level's width finds the
 * height z of R above q, and the fit at reference_h is centred there, on the same frame moved by z.
 * The compact kernel first tries the fit at q itself, and keeps it where R lies well inside its
 * window (|g_R(0,0)| <= reference_h / 4): most candidates, once S_P is close to R. */
double
displacementToReference (const mls::MLSResult& on_p, const Index& reference, const ReferenceFit& fit, Scratch& s)
{
  const double no_surface = std::numeric_limits<double>::quiet_NaN ();
  const double h = fit.level.h, reference_h = fit.reference.h;
  double height = no_surface;
  if (reference_h < h && fit.level.kernel == mls::WeightKernel::Compact)
  {
    const double direct = referenceHeight (on_p.plane, 0.0, reference, fit, s);
    if (std::abs (direct) <= 0.25 * reference_h)
      height = direct;
  }
  if (std::isnan (height))
  {
    double offset = 0.0;
    if (reference_h < h)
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
  const double delta = height - on_p.polynomial.heightAtOrigin ();
  // R has a surface here only if the displaced point is near R's points.
  const Eigen::Vector3d placed = on_p.point + delta * on_p.plane.normal ();
  double nearest2 = std::numeric_limits<double>::infinity ();
  for (const auto& x : s.reference_neighbours.positions)
    nearest2 = std::min (nearest2, (x - placed).squaredNorm ());
  if (!(std::abs (delta) <= h) || !(nearest2 <= reference_h * reference_h))
    return no_surface;
  return delta;
}

} // namespace

bool
buildHierarchy (const Cloud::ConstPtr& base,
                const std::vector<Eigen::Vector3f>& base_orientation,
                const Cloud::ConstPtr& reference,
                const BuildOptions& options,
                Hierarchy& out,
                std::string& error)
{
  out.clear ();
  error.clear ();
  mls::MLSParameters check = options.mls;
  check.h = 1.0;
  if (!check.valid ())
  {
    error = "invalid MLS parameters (order 1..4, cutoff > 0, rounds >= 0)";
    return false;
  }
  if (options.max_points > 0 && options.displacement_hook)
  {
    error = "a point budget cannot be combined with a displacement hook (a decoder could not tell the dropped "
            "points)";
    return false;
  }
  if (const std::string bad = checkSchedule (options.schedule); !bad.empty ())
  {
    error = "invalid schedule: " + bad;
    return false;
  }
  if (!(options.reference_h >= 0.0 && std::isfinite (options.reference_h)) ||
      !(options.final_h >= 0.0 && std::isfinite (options.final_h)))
  {
    error = "reference and final widths must be finite and >= 0";
    return false;
  }
  if (!base || base->size () < 3)
  {
    error = "the base set needs at least 3 points";
    return false;
  }
  if (base_orientation.size () != base->size ())
  {
    error = "one orientation per base point is needed";
    return false;
  }
  for (const auto& p : *base)
    if (!pcl::isFinite (p))
    {
      error = "the base set has a non-finite point";
      return false;
    }
  const bool has_reference = reference && !reference->empty ();
  const int threads = detail::threadCount (options.threads);
  const std::size_t steps = options.schedule.size ();
  const Progress progress (options.progress, steps + (options.final_h > 0.0 ? 1 : 0));

  // The growing point set, in level order.
  auto points = pcl::make_shared<Cloud> (*base);
  std::vector<Eigen::Vector3f> orientation = base_orientation;
  out.level_offsets = {0, base->size ()};
  out.displacements.assign (base->size (), 0.0);
  out.parents.assign (base->size (), -1);
  out.insertion_normals = base_orientation;

  std::unique_ptr<Index> reference_index;
  if (has_reference)
  {
    mls::MLSParameters reference_params = options.mls;
    reference_params.h = options.reference_h > 0.0 ? options.reference_h : options.schedule.front ().h;
    reference_index = std::make_unique<Index> (reference, options.mls.kernel, reference_params.searchRadius ());
  }

  for (std::size_t step = 0; step < steps; ++step)
  {
    const auto start = std::chrono::steady_clock::now ();
    const LevelParameters level = options.schedule[step];
    const double rho = level.rho;
    const double h = level.h;
    const double reference_h = options.reference_h > 0.0 ? options.reference_h : h;
    mls::MLSParameters params = options.mls;
    params.h = h;
    params.max_settle_steps = 0;
    mls::MLSParameters reference_params = params;
    reference_params.h = reference_h;
    // The coarse fit to R (when reference_h < h) only centres the fine one: R's points that can
    // matter lie within reference_params.searchRadius () of the normal line and within h of q along it
    // (|Delta| <= h), so within h + that radius of q. The compact kernel gathers no farther (2.4x fewer
    // points of R at level 0 of the bunny); the Gaussian keeps format 1's encoder, the full cutoff.
    ReferenceFit fit_to_reference;
    fit_to_reference.level = params;
    fit_to_reference.reference = reference_params;
    fit_to_reference.coarse_radius = coarseRadius (params, reference_params);
    const std::size_t source_count = points->size ();
    if (options.max_points > 0 && source_count >= options.max_points)
    {
      // The budget is spent: this step adds nothing (and looks at no candidate).
      LevelStatistics stats;
      stats.parameters = level;
      stats.source_points = source_count;
      out.statistics.push_back (stats);
      out.level_offsets.push_back (source_count);
      if (!progress.report (step, 1.0))
      {
        error = "cancelled";
        return false;
      }
      continue;
    }
    const Index tree (points, params.kernel, params.searchRadius ());
    // Local widths: each projected point's h, and so its candidates' (filled in step 1).
    std::vector<double> widths;
    double mean_spacing = 0.0;
    if (options.local_widths)
    {
      mean_spacing = mls::estimatePointSpacing (*points);
      if (mean_spacing > 0.0)
        widths.assign (source_count, h);
    }

    // 1. Candidates of every point, filtered by what P alone decides.
    const double rho2 = rho * rho;
    // Steps 1 and 2 run group by group of points, in point order: the survivors of one group at a time
    // are held (the acceptance order, and so the result, is that of one pass over all points).
    constexpr std::size_t group = std::size_t (1) << 14;
    std::vector<std::vector<Survivor>> survivors_of;
    std::vector<StepCounters> counters_of;
    std::size_t group_begin = 0;
    const auto candidates_of_point = [&] (std::size_t k, Scratch& s) {
      StepCounters& counters = counters_of[k - group_begin];
      const Eigen::Vector3d p = positionOf ((*points)[k]);
      if (options.settled_ratio > 0.0 && options.target_spacing)
      {
        SpacingQuery at_p;
        at_p.position = p;
        at_p.level = static_cast<int> (step);
        if (options.target_spacing (at_p) >= options.settled_ratio * rho)
        {
          ++counters.settled;
          return;
        }
      }
      mls::MLSParameters at = params;
      tree.gather (p, at.searchRadius (), s.neighbours, s.search);
      if (!widths.empty ())
        at.h = widths[k] = localWidth (tree, p, params, mean_spacing, s);
      const double width = at.h, width2 = width * width;
      // Beyond it p's neighbourhood (the search radius) may miss P's points within h of a_j.
      const double max_lift = at.searchRadius () - width - rho;
      const mls::MLSResult projection =
          mls::projectPoint (p, s.neighbours, at, 0.0, orientation[k].cast<double> ());
      if (!projection.valid ())
      {
        ++counters.source_failures;
        return;
      }
      orientation[k] = projection.plane.normal ().cast<float> ();
      const mls::LocalFrame& frame = projection.plane.frame;
      s.plane_coordinates.resize (s.neighbours.size ());
      for (std::size_t m = 0; m < s.neighbours.size (); ++m)
      {
        const Eigen::Vector3d d = s.neighbours.positions[m] - projection.plane.q;
        s.plane_coordinates[m] = {d.dot (frame.e1), d.dot (frame.e2)};
      }
      generateCandidates (projection, rho, width, s.candidates);
      counters.candidates += s.candidates.size ();
      SpacingQuery query;
      query.normal = projection.plane.normal ();
      query.mean_curvature = projection.geometry.meanCurvature ();
      query.level = static_cast<int> (step);
      for (const Candidate& c : s.candidates)
      {
        if (!((c.position - p).norm () <= max_lift))
        {
          ++counters.rejected_lift;
          continue;
        }
        double target = 1.0, dither = 0.0;
        if (options.target_spacing || options.max_points > 0)
          dither = candidateDither (c.position, rho);
        if (options.target_spacing)
        {
          query.position = c.position;
          target = options.target_spacing (query);
          // Thinned after packing: one that would never be kept is not packed either.
          if (options.thin_after_packing ? !(densityKeepFraction (target, rho) > 0.0)
                                         : !refinesAt (target, rho, dither))
          {
            ++counters.rejected_density;
            continue;
          }
        }
        bool too_close = false;
        s.hull_points.clear ();
        for (std::size_t m = 0; m < s.neighbours.size (); ++m)
        {
          const double d2 = (s.neighbours.positions[m] - c.position).squaredNorm ();
          if (d2 < rho2)
          {
            too_close = true;
            break;
          }
          if (d2 < width2)
            s.hull_points.push_back (s.plane_coordinates[m]);
        }
        if (too_close)
        {
          ++counters.rejected_distance;
          continue;
        }
        if (!insideConvexHull (c.uv, s.hull_points))
        {
          ++counters.rejected_hull;
          continue;
        }
        survivors_of[k - group_begin].push_back ({c.position, k, target * std::exp2 (-dither), target, dither});
      }
    };
    StepCounters counters;
    std::vector<Survivor> accepted;
    PointGridHash grid (rho);
    for (; group_begin < source_count; group_begin += group)
    {
      const std::size_t count = std::min (group, source_count - group_begin);
      survivors_of.assign (count, {});
      counters_of.assign (count, {});
      const auto report1 = [&] (double f) {
        return progress.report (step, 0.45 * (static_cast<double> (group_begin) + f * static_cast<double> (count)) /
                                          static_cast<double> (source_count));
      };
      const auto candidates_in_group = [&] (std::size_t i, Scratch& s) { candidates_of_point (group_begin + i, s); };
      if (!detail::parallelFor<Scratch> (count, threads, candidates_in_group, report1))
      {
        error = "cancelled";
        return false;
      }
      for (const auto& c : counters_of)
        counters.add (c);
      // 2. Sequential acceptance against the already accepted candidates (criterion 1).
      for (const auto& list : survivors_of)
        for (const Survivor& survivor : list)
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
    if (step == 0 && counters.source_failures == source_count)
    {
      error = "no point of the base set has a valid MLS projection (the points are collinear, coincident, "
              "or too sparse for h = " + std::to_string (h) + ")";
      return false;
    }
    survivors_of = {};
    // The point budget: the accepted candidates wanted most (smallest priority; ties in acceptance
    // order), as many as fit. The priority ranks like refinesAt, so the cut is a dithered band too.
    std::size_t rejected_budget = 0;
    if (options.max_points > 0)
    {
      const std::size_t room = options.max_points > source_count ? options.max_points - source_count : 0;
      if (accepted.size () > room)
      {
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
        rejected_budget = accepted.size () - room;
        accepted = std::move (kept);
      }
    }

    // 3. Project every accepted candidate onto S_P; fit g_R on the same frame (Eq. 4). Group by
    // group of candidates (in acceptance order) with steps 4 and 5, so that only one group's
    // projections are held; the projections read P_i only, never the points placed so far.
    std::vector<Pending> pending;
    std::size_t pending_begin = 0;
    const auto project_candidate = [&] (std::size_t j, Scratch& s) {
      const Eigen::Vector3d& a = accepted[j].position;
      ReferenceFit fit = fit_to_reference;
      if (!widths.empty ())
      {
        fit.level.h = widths[accepted[j].parent]; // the parent's width
        fit.coarse_radius = coarseRadius (fit.level, fit.reference);
      }
      tree.gather (a, fit.level.searchRadius (), s.neighbours, s.search);
      const mls::MLSResult on_p =
          mls::projectPoint (a, s.neighbours, fit.level, 0.0, orientation[accepted[j].parent].cast<double> ());
      Pending& r = pending[j - pending_begin];
      if (!on_p.valid ())
        return;
      r.valid = true;
      r.on_surface = on_p.point;
      r.normal = on_p.plane.normal ();
      r.mean_curvature = on_p.geometry.meanCurvature ();
      if (!has_reference)
        return;
      const double local_h = options.reference_width_at ? options.reference_width_at (on_p.point) : 0.0;
      if (local_h > 0.0)
      {
        fit.reference.h = local_h;
        fit.coarse_radius = coarseRadius (fit.level, fit.reference);
      }
      r.delta = displacementToReference (on_p, *reference_index, fit, s);
    };

    // 4 + 5. The hook decides each displacement, in acceptance order; the point is placed (Eq. 6).
    LevelStatistics stats;
    stats.parameters = level;
    stats.reference_h = has_reference ? reference_h : 0.0;
    stats.source_points = source_count;
    stats.source_projection_failures = counters.source_failures;
    stats.candidates = counters.candidates;
    stats.rejected_distance = counters.rejected_distance;
    stats.rejected_hull = counters.rejected_hull;
    stats.rejected_lift = counters.rejected_lift;
    stats.rejected_density = counters.rejected_density;
    stats.settled_points = counters.settled;
    stats.rejected_budget = rejected_budget;
    stats.accepted = accepted.size ();
    InsertionContext context;
    context.level = static_cast<int> (step);
    context.count = accepted.size ();
    double sum_abs = 0.0;
    points->reserve (source_count + accepted.size ());
    for (; pending_begin < accepted.size (); pending_begin += group)
    {
      const std::size_t count = std::min (group, accepted.size () - pending_begin);
      pending.assign (count, Pending ());
      const auto report3 = [&] (double f) {
        return progress.report (step, 0.45 + 0.5 * (static_cast<double> (pending_begin) + f * static_cast<double> (count)) /
                                                 static_cast<double> (accepted.size ()));
      };
      const auto project_in_group = [&] (std::size_t i, Scratch& s) { project_candidate (pending_begin + i, s); };
      if (!detail::parallelFor<Scratch> (count, threads, project_in_group, report3))
      {
        error = "cancelled";
        return false;
      }
      for (std::size_t i = 0; i < count; ++i)
      {
        const std::size_t j = pending_begin + i;
        const Pending& r = pending[i];
        if (!r.valid)
        {
          ++stats.projection_failures;
          continue;
        }
        double displacement = r.delta;
        if (options.displacement_hook)
        {
          context.parent = accepted[j].parent;
          context.candidate = accepted[j].position;
          context.on_surface = r.on_surface;
          context.normal = r.normal;
          context.mean_curvature = r.mean_curvature;
          displacement = options.displacement_hook (context, r.delta);
          ++context.index;
          if (std::isinf (displacement))
          {
            error = "the displacement hook returned an infinite value (level " + std::to_string (step) + ")";
            return false;
          }
        }
        if (std::isnan (displacement))
        {
          ++stats.rejected_reference;
          continue;
        }
        const Eigen::Vector3d placed = r.on_surface + displacement * r.normal; // Eq. (6)
        points->push_back (pcl::PointXYZ (static_cast<float> (placed.x ()), static_cast<float> (placed.y ()),
                                          static_cast<float> (placed.z ())));
        orientation.push_back (r.normal.cast<float> ());
        out.insertion_normals.push_back (r.normal.cast<float> ());
        out.displacements.push_back (displacement);
        out.parents.push_back (static_cast<pcl::index_t> (accepted[j].parent));
        sum_abs += std::abs (displacement);
        stats.max_abs_displacement = std::max (stats.max_abs_displacement, std::abs (displacement));
      }
    }
    stats.inserted = points->size () - source_count;
    stats.mean_abs_displacement = stats.inserted > 0 ? sum_abs / static_cast<double> (stats.inserted) : 0.0;
    stats.seconds = std::chrono::duration<double> (std::chrono::steady_clock::now () - start).count ();
    out.statistics.push_back (stats);
    out.level_offsets.push_back (points->size ());
    if (!progress.report (step, 1.0))
    {
      error = "cancelled";
      return false;
    }
  }

  // The output geometry: every point projected onto S_{P_L} for its normal and curvature.
  out.normals = orientation;
  if (options.final_h > 0.0)
  {
    mls::MLSParameters params = options.mls;
    params.h = options.final_h;
    params.max_settle_steps = 0;
    const auto report = [&] (double f) { return progress.report (steps, f); };
    if (!detail::computeSurfaceGeometry (points, orientation, params, {}, {}, options.curvature_field, threads, report,
                                         out.normals, out.curvatures, out.final_projection_failures))
    {
      error = "cancelled";
      return false;
    }
  }
  out.points = std::move (*points);
  return true;
}

} // namespace refine
} // namespace pcl_ppss
