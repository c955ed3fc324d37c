// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/mls/cell_grid.h>
#include <pcl_ppss/mls/cloud_positions.h>
#include <pcl_ppss/refine/coverage.h>
#include <pcl_ppss/refine/spacing_map.h>

#include <pcl/common/point_tests.h>

#include <algorithm>
#include <vector>

namespace pcl_ppss {
namespace refine {

namespace {

/** Up to \a samples finite points of \a cloud, evenly strided. */
std::vector<Eigen::Vector3d>
stridedSites (const pcl::PointCloud<pcl::PointXYZ>& cloud, std::size_t finite, std::size_t samples)
{
  const std::size_t stride = std::max<std::size_t> (1, finite / std::max<std::size_t> (samples, 1));
  std::vector<Eigen::Vector3d> sites;
  std::size_t seen = 0;
  for (const auto& p : cloud)
    if (pcl::isFinite (p) && seen++ % stride == 0)
      sites.emplace_back (p.x, p.y, p.z);
  return sites;
}

} // namespace

CoverageSites
coverageSitesOf (const pcl::PointCloud<pcl::PointXYZ>& reference, double spacing, std::size_t samples)
{
  CoverageSites out;
  out.finite = static_cast<std::size_t> (
    std::count_if (reference.begin (), reference.end (), [] (const pcl::PointXYZ& p) { return pcl::isFinite (p); }));
  out.spacing = spacing;
  if (out.finite == 0 || !(spacing > 0.0))
    return out;
  out.sites = stridedSites (reference, out.finite, samples);
  // Non-finite points are kept in the grid but never found.
  const mls::CellGrid reference_grid (mls::positionsOf (reference), 2.0 * spacing);
  out.local_spacings = localSpacings (reference_grid, out.sites, local_spacing_neighbours, 2.0 * spacing);
  return out;
}

Coverage
measureCoverage (const CoverageSites& reference, const pcl::PointCloud<pcl::PointXYZ>& reconstruction)
{
  Coverage coverage;
  const double spacing = reference.spacing;
  if (reference.finite == 0 || !(spacing > 0.0))
    return coverage;
  coverage.point_ratio = static_cast<double> (reconstruction.size ()) / static_cast<double> (reference.finite);
  const std::vector<Eigen::Vector3d>& sites = reference.sites;
  const std::vector<double>& local = reference.local_spacings;
  // Non-finite points are kept in the grid but never found.
  const mls::CellGrid reconstruction_grid (mls::positionsOf (reconstruction), 2.0 * spacing);
  std::vector<std::uint32_t> found;
  std::size_t holes = 0;
  for (std::size_t s = 0; s < sites.size (); ++s)
  {
    const double radius = hole_radius_over_spacing * (local[s] > 0.0 ? local[s] : spacing);
    reconstruction_grid.gatherIndices (sites[s], radius, found);
    holes += found.empty () ? 1 : 0;
  }
  coverage.measured = sites.size ();
  coverage.hole_share = sites.empty () ? 0.0 : static_cast<double> (holes) / static_cast<double> (sites.size ());
  return coverage;
}

Coverage
measureCoverage (const pcl::PointCloud<pcl::PointXYZ>& reference, const pcl::PointCloud<pcl::PointXYZ>& reconstruction,
                 double spacing, std::size_t samples)
{
  return measureCoverage (coverageSitesOf (reference, spacing, samples), reconstruction);
}

} // namespace refine
} // namespace pcl_ppss
