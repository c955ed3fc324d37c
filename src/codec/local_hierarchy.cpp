// SPDX-License-Identifier: BSD-3-Clause
// The encoder's hierarchy without quantization (codec/local_hierarchy.h): what the PCL classes build
// by default, from the encoder's own derivations (detail/local_schedule.h).
#include <pcl_ppss/codec/detail/local_schedule.h>
#include <pcl_ppss/codec/detail/stream_common.h>
#include <pcl_ppss/codec/local_hierarchy.h>
#include <pcl_ppss/mls/cloud_positions.h>
#include <pcl_ppss/mls/point_spacing.h>
#include <pcl_ppss/refine/level_schedule.h>

#include <pcl/common/common.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace pcl_ppss {
namespace codec {

namespace {

/** \brief R's points the base-scale check measures (the encoder's coverage_samples). */
constexpr std::size_t coverage_samples = 10000;

/** \brief One trial of the base-scale check: the base set of R at \a scale and the coverage of its
 * unquantized refinement (an empty coverage when the base set is too small to derive one: then there
 * is nothing to check). False only when the sampling fails. */
bool
trialAtScale (const LocalReference& reference, const refine::BaseSelectionOptions& sampler, double scale,
              std::vector<std::size_t>& base_indices, refine::Coverage& coverage,
              refine::BaseSelectionStatistics& statistics, std::string& error)
{
  refine::BaseSelectionOptions at_scale = sampler;
  at_scale.h = localBaseWidth (reference.spacing, scale);
  base_indices.clear ();
  if (refine::selectBaseSet (reference.cloud, at_scale, base_indices, statistics, error) !=
      refine::BaseSelectionStatus::Ok)
    return false;
  std::vector<std::size_t> sorted = base_indices; // the encoder refines its base set in index order
  std::sort (sorted.begin (), sorted.end ());
  const auto base = detail::pointsAt (*reference.cloud, sorted);
  LocalScheduleRequest request;
  request.base_scale = scale;
  request.threads = sampler.threads;
  refine::RefinementSettings settings;
  settings.threads = sampler.threads;
  settings.final_geometry = false; // the check needs the positions only
  refine::RefinementRun run;
  refine::Hierarchy hierarchy;
  std::string unchecked;
  // Normals towards R's box corner, as the encoder's (its positions are relative to the corner).
  if (localRefinementSettings (*base, reference, request, settings, unchecked) &&
      refine::refineBaseSet (base, detail::viewpointHints (*base), reference.cloud, settings, run, hierarchy,
                             unchecked))
    coverage = refine::measureCoverage (reference.coverage, hierarchy.points);
  else
    coverage = refine::Coverage ();
  return true;
}

} // namespace

bool
prepareLocalReference (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference, unsigned int threads,
                       bool with_coverage, LocalReference& prepared, std::string& error)
{
  prepared = LocalReference ();
  if (error = detail::checkReferencePoints (reference, "the reference cloud"); !error.empty ())
    return false;
  pcl::PointXYZ lo, hi;
  pcl::getMinMax3D (*reference, lo, hi);
  prepared.origin = lo.getVector3fMap ().cast<double> ();
  prepared.diagonal = (hi.getVector3fMap ().cast<double> () - prepared.origin).norm ();
  prepared.cloud = detail::shiftedCloud (*reference, prepared.origin);
  const pcl::PointCloud<pcl::PointXYZ>& cloud = *prepared.cloud;
  prepared.spacing = mls::estimateSurfaceSpacing (cloud, threads);
  if (!(prepared.diagonal > 0.0) || !(prepared.spacing > 0.0))
  {
    error = "cannot estimate the point spacing of the reference cloud (no extent?)";
    return false;
  }
  prepared.grid = std::make_shared<const mls::CellGrid> (detail::referenceGridOf (cloud, prepared.spacing));
  prepared.noise = detail::relativeNoise (cloud, *prepared.grid, prepared.spacing);
  if (with_coverage)
    prepared.coverage = refine::coverageSitesOf (cloud, prepared.spacing, coverage_samples);
  return true;
}

double
localBaseWidth (double spacing, double scale)
{
  return default_base_width_over_spacing * spacing * scale;
}

double
localFirstInterval (double spacing, double scale)
{
  return default_rho0_over_spacing * spacing * scale;
}

bool
localRefinementSettings (const pcl::PointCloud<pcl::PointXYZ>& base, const LocalReference& reference,
                         const LocalScheduleRequest& request, refine::RefinementSettings& settings, std::string& error)
{
  if (base.size () < 3 || !reference.grid)
  {
    error = "the local schedule needs at least 3 base points and a prepared reference cloud";
    return false;
  }
  // As the encoder's fixSchedule: the map from the base set's mean spacing, h_0 from the one a few far
  // base points do not inflate, rho_0 from R's spacing at the base scale.
  const mls::SpacingEstimates base_spacings = mls::estimateSpacings (base, request.threads);
  const double h0 = request.h0 > 0.0 ? request.h0 : mls::default_h_over_spacing * base_spacings.without_far;
  if (!(h0 > 0.0))
  {
    error = "cannot derive h_0 from a base set of " + std::to_string (base.size ()) +
            " points (fewer than 9, or no extent); set it with setGaussianWidth()";
    return false;
  }
  // A base set far denser than a base sampler's (R itself) has h_0 below the derived rho_0: the uniform
  // rule's rho_0 = h_0 / 4 then (the encoder's base sets never are).
  double rho0 = request.rho0 > 0.0 ? request.rho0 : localFirstInterval (reference.spacing, request.base_scale);
  if (!(request.rho0 > 0.0) && !(rho0 < h0))
    rho0 = 0.25 * h0;
  const SpacingCodes codes = detail::localScheduleCodes (*reference.grid, base, reference.spacing);
  const refine::SpacingMap map =
    detail::spacingMapAt (base, base_spacings.mean, codes, Eigen::Vector3d::Zero (), reference.diagonal);
  const int levels = request.levels >= 0 ? request.levels : detail::localLevelCount (rho0, codes);
  settings.schedule = refine::halvingSchedule (levels, rho0, h0);
  settings.levels = levels;
  settings.h0 = h0;
  settings.rho0 = rho0;
  if (error = refine::checkSchedule (settings.schedule); !error.empty ())
    return false;
  detail::setLocalSchedule (settings, map, StreamHeader ());
  settings.reference_width = request.reference_width > 0.0
                               ? request.reference_width
                               : referenceWidthFor (request.error_abs, reference.spacing, reference.noise);
  settings.reference_width_at = nullptr;
  if (!(request.reference_width > 0.0))
    settings.reference_width_at = detail::localReferenceWidths (map, request.error_abs, reference.noise);
  return true;
}

bool
refineLocally (const pcl::PointCloud<pcl::PointXYZ>& base, const std::vector<Eigen::Vector3f>& orientation,
               const LocalReference& reference, const LocalScheduleRequest& request,
               refine::RefinementSettings settings, refine::RefinementRun& run, refine::Hierarchy& out,
               std::string& error)
{
  const auto shifted = detail::shiftedCloud (base, reference.origin);
  const refine::TargetSpacing given = settings.target_spacing;
  if (shifted->size () >= 3 && !localRefinementSettings (*shifted, reference, request, settings, error))
    return false;
  if (given) // the caller's target sees R's own coordinates
    settings.target_spacing = [given, origin = reference.origin] (const refine::SpacingQuery& query) {
      refine::SpacingQuery moved = query;
      moved.position += origin;
      return given (moved);
    };
  if (!refine::refineBaseSet (shifted, orientation, reference.cloud, settings, run, out, error))
    return false;
  detail::moveBack (out, reference.origin);
  for (std::size_t k = 0; k < base.size () && k < out.points.size (); ++k)
    out.points[k] = base[k]; // the base set as given, not its round trip through the corner's frame
  return true;
}

double
baseScaleOfBaseSet (const pcl::PointCloud<pcl::PointXYZ>& base, double spacing)
{
  const double coarsest = localBaseWidth (spacing, 1.0);
  if (base.size () < 2 || !(coarsest > 0.0))
    return 1.0;
  const mls::CellGrid grid (mls::positionsOf (base), coarsest);
  double closest = std::numeric_limits<double>::infinity ();
  std::vector<std::uint32_t> near;
  for (std::size_t i = 0; i < base.size (); ++i)
  {
    const Eigen::Vector3d x = base[i].getVector3fMap ().cast<double> ();
    grid.gatherIndices (x, coarsest, near);
    for (const auto j : near)
      if (j != i)
        closest = std::min (closest, (base[j].getVector3fMap ().cast<double> () - x).norm ());
  }
  double scale = 1.0; // the search's scales, formed as it forms them
  for (int step = 0; step <= max_base_scale_steps; ++step, scale *= std::exp2 (-1.0 / 3.0))
    if (localBaseWidth (spacing, scale) < closest)
      return scale;
  return 1.0;
}

bool
selectLocalBaseSet (const LocalReference& reference, const refine::BaseSelectionOptions& sampler,
                    std::vector<std::size_t>& base_indices, double& scale, refine::Coverage& coverage,
                    refine::BaseSelectionStatistics& statistics, std::string& error)
{
  scale = 1.0;
  for (int step = 0;; ++step)
  {
    if (!trialAtScale (reference, sampler, scale, base_indices, coverage, statistics, error))
      return false;
    const bool short_of_r =
      coverage.measured > 0 && (coverage.point_ratio < least_point_ratio || coverage.hole_share > most_hole_share);
    if (!short_of_r || step >= max_base_scale_steps)
      return true;
    scale *= std::exp2 (-1.0 / 3.0);
  }
}

} // namespace codec
} // namespace pcl_ppss
