// SPDX-License-Identifier: BSD-3-Clause
// Steps 1 and 2 of a level (refine/hierarchy_builder.h): each point of P_i projected, its candidates
// tested against P_i (criteria 1 and 2, the target spacing), then accepted in order against the
// accepted ones (criterion 1); the point budget's cut.
#include <pcl_ppss/mls/neighbour_index.h>
#include <pcl_ppss/mls/mls_projection.h>
#include <pcl_ppss/refine/candidates.h>
#include <pcl_ppss/refine/detail/convex_hull.h>
#include <pcl_ppss/refine/detail/grid_hash.h>
#include <pcl_ppss/refine/detail/hierarchy_steps.h>
#include <pcl_ppss/refine/spacing_map.h>

#include "parallel_for.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace pcl_ppss {
namespace refine {
namespace detail {

namespace {

Eigen::Vector3d
positionOf (const pcl::PointXYZ& p)
{
  return {p.x, p.y, p.z};
}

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

/** The neighbours that some candidate of p can have within rho or h (s.near, in their order): those
 * within the candidates' disc (radius h) plus max(rho, h) of q in the plane. A point's distance to a
 * candidate is at least their distance in the plane, so the others pass both of candidateSurvives'
 * tests for every candidate and change no decision. */
void
findNearNeighbours (const SourcePoint& at, const Eigen::Vector3d& q, double rho, Scratch& s)
{
  // Slack for the rounding of the plane coordinates, relative and absolute (x, q and d in double).
  double reach = at.width + std::max (at.width, rho);
  reach += 1e-9 * reach + 1e-13 * (q.cwiseAbs ().maxCoeff () + reach);
  const double reach2 = reach * reach;
  s.near.clear ();
  for (std::size_t m = 0; m < s.neighbours.size (); ++m)
    if (s.plane_coordinates[m].squaredNorm () <= reach2)
      s.near.push_back (m);
}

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
  for (const std::size_t m : s.near) // findNearNeighbours: the same decisions as all of them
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
  findNearNeighbours (at, projection.plane.q, st.level.rho, s);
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
} // namespace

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
    // Step 2 in point order, overlapping the later points' step 1.
    const auto accept_in_order = [&] (std::size_t i) {
      counters.add (counters_of[i]);
      acceptSurvivors (b.options, st.level.rho, survivors_of[i], grid, accepted, counters);
      survivors_of[i] = {};
      return true;
    };
    bool stopped_by_tail = false;
    if (!detail::parallelOrdered<Scratch> (count, b.threads, survivors_in_group, accept_in_order, report,
                                           stopped_by_tail))
      return b.cancelled ();
  }
  return true;
}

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
} // namespace detail
} // namespace refine
} // namespace pcl_ppss
