// SPDX-License-Identifier: BSD-3-Clause
// mls::interpolatedHeight: the height of a point set's piecewise-linear interpolant over a plane.
#include <pcl_ppss/mls/linear_height.h>
#include <pcl_ppss/mls/local_frame.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

using pcl_ppss::mls::interpolatedHeight;
using pcl_ppss::mls::LocalFrame;
using pcl_ppss::mls::makeLocalFrame;
using pcl_ppss::mls::Neighbourhood;

namespace {

/** Jittered vertices of a unit grid around the origin of \a frame at \a origin, lifted by \a lift(u, v). */
template <typename Lift>
Neighbourhood
liftedGrid (const Eigen::Vector3d& origin, const LocalFrame& frame, Lift lift, std::uint64_t seed)
{
  std::mt19937_64 rng (seed);
  std::uniform_real_distribution<double> jitter (-0.2, 0.2);
  Neighbourhood points;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j)
    {
      const double u = i + jitter (rng) + 0.37, v = j + jitter (rng) + 0.21;
      points.positions.push_back (origin + u * frame.e1 + v * frame.e2 + lift (u, v) * frame.n);
    }
  return points;
}

} // namespace

TEST (InterpolatedHeight, ReproducesAPlaneExactlyOnAnyTiltedFrame)
{
  const Eigen::Vector3d origin (0.5, -1.0, 2.0);
  const LocalFrame frame = makeLocalFrame (Eigen::Vector3d (0.3, -0.4, 0.86).normalized ());
  const auto plane = [] (double u, double v) { return 0.25 + 0.3 * u - 0.2 * v; };
  const auto height = interpolatedHeight (origin, frame, liftedGrid (origin, frame, plane, 3));
  ASSERT_TRUE (height.has_value ());
  EXPECT_NEAR (*height, 0.25, 1e-12);
}

TEST (InterpolatedHeight, IsTheCoveringTrianglesBarycentricHeight)
{
  // Three points around the origin and two far ones: the near triangle is the one that covers it.
  const LocalFrame frame = makeLocalFrame (Eigen::Vector3d::UnitZ ());
  Neighbourhood points;
  points.positions = {{-1.0, -1.0, 0.3}, {1.0, -1.0, 0.6}, {0.0, 1.0, 0.9}, {9.0, 9.0, 5.0}, {-9.0, 9.0, -5.0}};
  // Barycentric weights of (0, 0) in the first triangle: 1/4, 1/4, 1/2.
  const auto height = interpolatedHeight (Eigen::Vector3d::Zero (), frame, points);
  ASSERT_TRUE (height.has_value ());
  EXPECT_NEAR (*height, 0.25 * 0.3 + 0.25 * 0.6 + 0.5 * 0.9, 1e-12);
}

TEST (InterpolatedHeight, DoesNotDependOnThePointsOrder)
{
  const LocalFrame frame = makeLocalFrame (Eigen::Vector3d (1.0, 2.0, 2.0).normalized ());
  const auto bump = [] (double u, double v) { return 0.1 * std::sin (2.0 * u) * std::cos (3.0 * v); };
  Neighbourhood points = liftedGrid (Eigen::Vector3d::Zero (), frame, bump, 5);
  const auto first = interpolatedHeight (Eigen::Vector3d::Zero (), frame, points);
  ASSERT_TRUE (first.has_value ());
  std::mt19937_64 rng (9);
  for (int k = 0; k < 20; ++k)
  {
    std::shuffle (points.positions.begin (), points.positions.end (), rng);
    EXPECT_EQ (interpolatedHeight (Eigen::Vector3d::Zero (), frame, points), first);
  }
}

TEST (InterpolatedHeight, NothingOutsideThePointsOrWithTooFew)
{
  const LocalFrame frame = makeLocalFrame (Eigen::Vector3d::UnitZ ());
  Neighbourhood one_side;
  one_side.positions = {{1.0, -1.0, 0.0}, {2.0, 1.0, 0.0}, {1.5, 0.5, 0.0}, {3.0, 0.0, 0.0}};
  EXPECT_FALSE (interpolatedHeight (Eigen::Vector3d::Zero (), frame, one_side).has_value ());
  Neighbourhood two;
  two.positions = {{-1.0, 0.0, 0.0}, {1.0, 0.0, 0.0}};
  EXPECT_FALSE (interpolatedHeight (Eigen::Vector3d::Zero (), frame, two).has_value ());
  Neighbourhood collinear;
  collinear.positions = {{-1.0, 0.0, 0.0}, {1.0, 0.0, 0.0}, {2.0, 0.0, 0.0}};
  EXPECT_FALSE (interpolatedHeight (Eigen::Vector3d::Zero (), frame, collinear).has_value ());
}
