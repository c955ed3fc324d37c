// SPDX-License-Identifier: BSD-3-Clause
// Steps 3 to 5 of a level (refine/hierarchy_builder.h): each accepted candidate projected onto S_P,
// its displacement towards S_R (Eq. 4), the hook's say, and the point placed (Eq. 6).
#include <pcl_ppss/mls/linear_height.h>
#include <pcl_ppss/mls/neighbour_index.h>
#include <pcl_ppss/mls/mls_projection.h>
#include <pcl_ppss/refine/detail/hierarchy_steps.h>

#include "parallel_for.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace refine {
namespace detail {

double
coarseRadius (const mls::MLSParameters& level, const mls::MLSParameters& reference)
{
  return level.kernel == mls::WeightKernel::Compact
           ? std::min (level.searchRadius (), level.h + reference.searchRadius ())
           : level.searchRadius ();
}

namespace {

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
} // namespace

bool
insertAccepted (BuildState& b, const StepState& st, const std::vector<Survivor>& accepted, LevelStatistics& stats)
{
  InsertionContext context;
  context.level = static_cast<int> (st.step);
  context.count = accepted.size ();
  double sum_abs = 0.0;
  std::vector<Pending> pending;
  std::vector<double> displacements;
  // At most this level's accepted ones join: reserved, so that no column grows by doubling (peak memory).
  const std::size_t most = st.source_count + accepted.size ();
  b.points->reserve (most);
  b.orientation.reserve (most);
  if (b.options.fit_normals)
  {
    b.fit_normals.reserve (most);
    b.fit_curvatures.reserve (most);
  }
  b.out.insertion_normals.reserve (most);
  b.out.displacements.reserve (most);
  b.out.parents.reserve (most);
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
    // Step 4 in acceptance order, overlapping the later candidates' projections; it writes only
    // displacements[i], so P_i is not touched while projections read it.
    displacements.assign (count, std::numeric_limits<double>::quiet_NaN ());
    const auto displace_in_order = [&] (std::size_t i) {
      if (!pending[i].valid)
        return true;
      return displacementOf (b, st.step, accepted[begin + i], pending[i], context, displacements[i]);
    };
    bool hook_failed = false;
    if (!detail::parallelOrdered<Scratch> (count, b.threads, project_in_group, displace_in_order, report, hook_failed))
      return hook_failed ? false : b.cancelled ();
    for (std::size_t i = 0; i < count; ++i) // step 5
    {
      const double displacement = displacements[i];
      if (!pending[i].valid)
        ++stats.projection_failures;
      else if (std::isnan (displacement))
        ++stats.rejected_reference;
      else
      {
        placePoint (b, accepted[begin + i], pending[i], displacement);
        sum_abs += std::abs (displacement);
        stats.max_abs_displacement = std::max (stats.max_abs_displacement, std::abs (displacement));
      }
    }
  }
  stats.inserted = b.points->size () - st.source_count;
  stats.mean_abs_displacement = stats.inserted > 0 ? sum_abs / static_cast<double> (stats.inserted) : 0.0;
  return true;
}
} // namespace detail
} // namespace refine
} // namespace pcl_ppss
