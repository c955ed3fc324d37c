// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/common/detail/cell_hash.h>
#include <pcl_ppss/refine/target_spacing.h>

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <limits>

namespace pcl_ppss {
namespace refine {

double
candidateDither (const Eigen::Vector3d& position, double rho)
{
  const double cell = rho / 8.0;
  std::uint64_t h = 0x9e3779b97f4a7c15ull;
  for (int axis = 0; axis < 3; ++axis) // splitmix64 of the cell coordinate, folded into h
    h = pcl_ppss::detail::mix64 (
      static_cast<std::uint64_t> (static_cast<std::int64_t> (std::floor (position[axis] / cell))) + h);
  return static_cast<double> (h >> 11) * 0x1.0p-53;
}

TargetSpacing
viewDistanceSpacing (const Eigen::Vector3d& eye, double angle, double min_spacing)
{
  return [eye, angle, min_spacing] (const SpacingQuery& q) {
    return std::max (min_spacing, angle * (q.position - eye).norm ());
  };
}

TargetSpacing
curvatureSpacing (double flat_spacing, double curvature_scale)
{
  return [flat_spacing, curvature_scale] (const SpacingQuery& q) {
    return flat_spacing / (1.0 + std::abs (q.mean_curvature) * curvature_scale);
  };
}

TargetSpacing
boxSpacing (const Eigen::Vector3d& min, const Eigen::Vector3d& max, double inside_spacing, double grade)
{
  return [min, max, inside_spacing, grade] (const SpacingQuery& q) {
    // Distance from the point to the box (0 inside).
    const Eigen::Vector3d outside = (min - q.position).cwiseMax (q.position - max).cwiseMax (0.0);
    const double distance = outside.norm ();
    if (distance == 0.0)
      return inside_spacing;
    if (!(grade > 0.0))
      return std::numeric_limits<double>::infinity ();
    return inside_spacing + grade * distance;
  };
}

} // namespace refine
} // namespace pcl_ppss
