// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/detail/local_schedule.h>
#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/mls/cloud_positions.h>
#include <pcl_ppss/mls/mls_projection.h>
#include <pcl_ppss/mls/point_spacing.h>
#include <pcl_ppss/refine/adaptive_refinement.h>
#include <pcl_ppss/refine/level_schedule.h>
#include <pcl_ppss/refine/target_spacing.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace pcl_ppss {
namespace codec {
namespace detail {

namespace {

/** \brief refine::BuildOptions::settled_ratio of the local schedule: a step keeps nothing where
 * t >= 2 rho, and the spacing map changes by about a quarter octave (19%) over a base spacing, more
 * than a level's h at the steps where points settle. */
constexpr double settled_ratio = 2.2;

/** \brief The points of \a cloud in double, in order. */
std::vector<Eigen::Vector3d>
sitesOf (const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  std::vector<Eigen::Vector3d> sites;
  sites.reserve (cloud.size ());
  for (const auto& p : cloud)
    sites.push_back (p.getVector3fMap ().cast<double> ());
  return sites;
}

/** \brief A step is coded while the points it adds are at least this share of the points it projects. */
constexpr double least_level_yield = 0.25;

/** \brief The map's target within the header's refine region, +infinity beyond: a step of interval
 * rho_j adds no point, and projects none, farther than margin x rho_j from the region's box in x or y
 * (positions relative to the box's corner, as the levels are built). */
refine::TargetSpacing
targetWithinRegion (refine::TargetSpacing inside, const StreamHeader& header)
{
  const Eigen::Vector2d corner = header.box_min.head<2> ();
  const Eigen::Vector2d lo = header.region.min - corner, hi = header.region.max - corner;
  std::vector<double> margins;
  for (const auto& level : header.schedule)
    margins.push_back (header.region.margin * level.rho);
  return [inside = std::move (inside), lo, hi, margins] (const refine::SpacingQuery& q) {
    const double margin = margins[q.level < 0 ? 0 : std::min<std::size_t> (q.level, margins.size () - 1)];
    for (int k = 0; k < 2; ++k)
      if (lo[k] - q.position[k] > margin || q.position[k] - hi[k] > margin)
        return std::numeric_limits<double>::infinity ();
    return inside (q);
  };
}

} // namespace

mls::MLSParameters
noiseFit (double spacing)
{
  mls::MLSParameters params;
  params.h = mls::default_h_over_spacing * spacing;
  return params;
}

mls::CellGrid
referenceGridOf (const pcl::PointCloud<pcl::PointXYZ>& reference, double spacing)
{
  return mls::CellGrid (mls::positionsOf (reference), noiseFit (spacing).searchRadius ());
}

SpacingCodes
localScheduleCodes (const mls::CellGrid& grid, const pcl::PointCloud<pcl::PointXYZ>& base, double spacing)
{
  std::vector<double> interval =
    refine::localSpacings (grid, sitesOf (base), refine::local_spacing_neighbours, 2.0 * spacing);
  for (double& value : interval)
    value *= rho_over_level_spacing;
  return quantizeSpacings (interval);
}

double
relativeNoise (const pcl::PointCloud<pcl::PointXYZ>& cloud, const mls::CellGrid& grid, double spacing)
{
  const mls::MLSParameters params = noiseFit (spacing);
  constexpr std::size_t samples = 2000;
  const std::size_t stride = std::max<std::size_t> (1, cloud.size () / samples);
  mls::Neighbourhood neighbours;
  double sum2 = 0.0;
  std::size_t count = 0;
  for (std::size_t k = 0; k < cloud.size (); k += stride)
  {
    const Eigen::Vector3d r = cloud[k].getVector3fMap ().cast<double> ();
    grid.gather (r, params.searchRadius (), neighbours);
    const mls::MLSResult on_r = mls::projectPoint (r, neighbours, params);
    if (!on_r.valid ())
      continue;
    sum2 += (on_r.point - r).squaredNorm ();
    ++count;
  }
  return count > 0 ? std::sqrt (sum2 / static_cast<double> (count)) / spacing : 0.0;
}

refine::SpacingMap
spacingMapOf (const pcl::PointCloud<pcl::PointXYZ>& base, double base_spacing, const SpacingCodes& codes,
              const StreamHeader& header)
{
  // The base set is relative to the box's corner (moveBack), so the lattice's origin is zero.
  return spacingMapAt (base, base_spacing, codes, Eigen::Vector3d::Zero (), header.diagonal ());
}

refine::SpacingMap
spacingMapAt (const pcl::PointCloud<pcl::PointXYZ>& base, double base_spacing, const SpacingCodes& codes,
              const Eigen::Vector3d& origin, double diagonal)
{
  double step = base_spacing;
  if (!(step > 0.0))
    step = diagonal / 64.0;
  return refine::SpacingMap (sitesOf (base), spacingValues (codes), step, origin);
}

std::function<double (const Eigen::Vector3d&)>
localReferenceWidths (const refine::SpacingMap& map, double error_abs, double noise)
{
  return [map, error_abs, noise] (const Eigen::Vector3d& x) {
    const double interval = map.at (x);
    return interval > 0.0 ? referenceWidthFor (error_abs, interval / rho_over_level_spacing, noise) : 0.0;
  };
}

int
localLevelCount (double rho0, const SpacingCodes& codes)
{
  const std::vector<double> values = spacingValues (codes);
  int levels = 1;
  for (double rho = 0.5 * rho0; levels < static_cast<int> (max_stream_levels); rho *= 0.5)
  {
    double added = 0.0, projected = 0.0;
    for (const double t : values)
      if (t < settled_ratio * rho)
      {
        projected += 1.0;
        added += 3.0 * std::clamp (refine::densityKeepFraction (t, rho), 0.0, 1.0);
      }
    if (!(projected > 0.0) || added < least_level_yield * projected)
      break;
    ++levels;
  }
  return levels;
}

void
setLocalSchedule (refine::RefinementSettings& settings, const refine::SpacingMap& map, const StreamHeader& header)
{
  settings.target_spacing = map.target ();
  if (header.hasRefineRegion () && !header.schedule.empty ())
    settings.target_spacing = targetWithinRegion (settings.target_spacing, header);
  settings.settled_ratio = settled_ratio;
  settings.thin_after_packing = true;
  settings.local_widths = true;
}

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
