// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/mls/linear_height.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace pcl_ppss {
namespace mls {

namespace {

/** A point in the plane's coordinates: (u, v) in it, w its height, d2 = u^2 + v^2. */
struct PlanePoint
{
  double u = 0.0, v = 0.0, w = 0.0, d2 = 0.0;
};

/** The barycentric coordinates of the origin in triangle (a, b, c); nothing when it is degenerate. */
std::optional<std::array<double, 3>>
originInTriangle (const PlanePoint& a, const PlanePoint& b, const PlanePoint& c)
{
  const double twice_area = (b.u - a.u) * (c.v - a.v) - (c.u - a.u) * (b.v - a.v);
  if (!(std::abs (twice_area) > 0.0))
    return std::nullopt;
  const double la = (b.u * c.v - c.u * b.v) / twice_area;
  const double lb = (c.u * a.v - a.u * c.v) / twice_area;
  return std::array<double, 3>{la, lb, 1.0 - la - lb};
}

double
squaredEdge (const PlanePoint& a, const PlanePoint& b)
{
  return (a.u - b.u) * (a.u - b.u) + (a.v - b.v) * (a.v - b.v);
}

} // namespace

std::optional<double>
interpolatedHeight (const Eigen::Vector3d& origin, const LocalFrame& frame, const Neighbourhood& points)
{
  std::array<PlanePoint, linear_height_points> nearest;
  std::size_t count = 0;
  for (const auto& x : points.positions)
  {
    const Eigen::Vector3d local = frame.toLocal (x - origin);
    const PlanePoint p{local.x (), local.y (), local.z (), local.x () * local.x () + local.y () * local.y ()};
    // Keep the nearest, sorted by plane distance (ties: the lower height, so any order gives the same).
    const auto closer = [] (const PlanePoint& a, const PlanePoint& b) {
      return a.d2 < b.d2 || (a.d2 == b.d2 && a.w < b.w);
    };
    if (count == nearest.size () && !closer (p, nearest.back ()))
      continue;
    std::size_t k = count < nearest.size () ? count++ : nearest.size () - 1;
    for (; k > 0 && closer (p, nearest[k - 1]); --k)
      nearest[k] = nearest[k - 1];
    nearest[k] = p;
  }
  double shortest = std::numeric_limits<double>::infinity ();
  std::optional<double> height;
  for (std::size_t a = 0; a < count; ++a)
    for (std::size_t b = a + 1; b < count; ++b)
      for (std::size_t c = b + 1; c < count; ++c)
      {
        const auto weights = originInTriangle (nearest[a], nearest[b], nearest[c]);
        if (!weights || (*weights)[0] < 0.0 || (*weights)[1] < 0.0 || (*weights)[2] < 0.0)
          continue;
        const double longest = std::max ({squaredEdge (nearest[a], nearest[b]), squaredEdge (nearest[a], nearest[c]),
                                          squaredEdge (nearest[b], nearest[c])});
        if (longest < shortest)
        {
          shortest = longest;
          height = (*weights)[0] * nearest[a].w + (*weights)[1] * nearest[b].w + (*weights)[2] * nearest[c].w;
        }
      }
  return height;
}

} // namespace mls
} // namespace pcl_ppss
