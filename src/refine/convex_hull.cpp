// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/refine/detail/convex_hull.h>

namespace pcl_ppss {
namespace refine {
namespace detail {

bool
insideConvexHull (const Eigen::Vector2d& point, const std::vector<Eigen::Vector2d>& points)
{
  if (points.size () < 3)
    return false;
  for (const auto& pk : points)
  {
    const Eigen::Vector2d dk = pk - point;
    if (dk.x () == 0.0 && dk.y () == 0.0)
      continue;
    bool any_left = false;
    bool any_right = false;
    for (const auto& pm : points)
    {
      const Eigen::Vector2d dm = pm - point;
      const double cross = dk.x () * dm.y () - dk.y () * dm.x ();
      any_left = any_left || cross > 0.0;
      any_right = any_right || cross < 0.0;
      if (any_left && any_right)
        break;
    }
    // All points on one closed side of the line through point and pk: a supporting line.
    if (!(any_left && any_right))
      return false;
  }
  // Every line through point has points strictly on both sides, unless all directions coincide
  // with point itself (then the loop above never ran a test).
  for (const auto& pk : points)
    if (pk != point)
      return true;
  return false;
}

} // namespace detail
} // namespace refine
} // namespace pcl_ppss
