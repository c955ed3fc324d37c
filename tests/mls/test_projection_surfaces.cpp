// SPDX-License-Identifier: BSD-3-Clause
// The projection operator on surfaces whose geometry is known in closed form.
#include "analytic_surfaces.h"

#include <pcl_ppss/mls/mls_projection.h>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

using namespace pcl_ppss;

namespace {

constexpr double spacing = 0.05;
constexpr double h = 2.0 * spacing; // the library's default ratio h / spacing
constexpr double radius = 1.0;      // R: h / R = 0.1

mls::MLSParameters
parameters (int order = 2)
{
  mls::MLSParameters p;
  p.h = h;
  p.order = order;
  return p;
}

/** \brief Random query points within 0.15 of the sphere's pole, up to \a offset h off the sphere. */
std::vector<Eigen::Vector3d>
queriesNearPole (int count, double offset, std::uint64_t seed)
{
  std::mt19937_64 rng (seed);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < count; ++i)
  {
    const Eigen::Vector3d d =
      Eigen::Vector3d (0.15 * test::symmetricUnit (rng), 0.15 * test::symmetricUnit (rng), 1.0).normalized ();
    out.push_back ((radius + offset * h * test::symmetricUnit (rng)) * d);
  }
  return out;
}

mls::MLSResult
project (const mls::Neighbourhood& all, const Eigen::Vector3d& r, const mls::MLSParameters& params)
{
  return mls::projectPoint (r, test::within (all, r, params.searchRadius ()), params);
}

} // namespace

// A quadratic fit to a sphere is off by about rho^4 / (8 R^3) at distance rho; the weights reach
// rho ~ 3h, so the bound is (3h)^4 / (8 R^3) = 1e-3 h here; degree 4 removes that term.
TEST (Projection, CleanSphereProjectsOntoTheSphere)
{
  const auto all = test::sampleSphereCap (radius, spacing, 0.7, 0.0, 21);
  for (int order : {2, 4})
  {
    const double tolerance = order == 2 ? 1e-3 * h : 1e-4 * h;
    for (const auto& r : queriesNearPole (200, 0.5, 1))
    {
      const auto result = project (all, r, parameters (order));
      ASSERT_EQ (result.status, mls::ProjectionStatus::Ok);
      EXPECT_NEAR (result.point.norm (), radius, tolerance) << "order " << order;
      EXPECT_GT (result.geometry.normal.dot (result.point.normalized ()), 1.0 - 1e-5);
    }
  }
}

// The quadratic's curvature is biased by the quartic term of the sphere, in proportion to (h / R)^2:
// about 1% at h / R = 0.1, 0.25% at h / R = 0.05. Degree 4 removes it.
TEST (Projection, SphereCurvaturesAreOneOverR)
{
  for (const auto& [sphere_radius, order] : {std::pair<double, int> (2.0, 2), std::pair<double, int> (1.0, 4)})
  {
    const auto all = test::sampleSphereCap (sphere_radius, spacing, 0.7, 0.0, 22);
    for (const auto& pole_query : queriesNearPole (100, 0.25, 2))
    {
      const Eigen::Vector3d r = pole_query * sphere_radius;
      // An outward hint: curvatures positive for a sphere seen from outside.
      const auto result = mls::projectPoint (r, test::within (all, r, 3 * h), parameters (order), 0.0, r);
      ASSERT_TRUE (result.valid ());
      const double k = 1.0 / sphere_radius;
      EXPECT_NEAR (result.geometry.k1, k, 0.01 * k) << "R " << sphere_radius << " order " << order;
      EXPECT_NEAR (result.geometry.k2, k, 0.01 * k) << "R " << sphere_radius << " order " << order;
      EXPECT_NEAR (result.geometry.meanCurvature (), k, 0.01 * k);
      EXPECT_NEAR (result.geometry.gaussianCurvature (), k * k, 0.02 * k * k);
    }
  }
  const auto all = test::sampleSphereCap (radius, spacing, 0.7, 0.0, 22);
  // Seen from inside, the signs flip.
  const Eigen::Vector3d r = queriesNearPole (1, 0.0, 3).front ();
  const auto inward = mls::projectPoint (r, test::within (all, r, 3 * h), parameters (), 0.0, -r);
  EXPECT_NEAR (inward.geometry.meanCurvature (), -1.0 / radius, 0.02 / radius); // sign flips; 1% bias at h / R = 0.1
}

TEST (Projection, CylinderCurvaturesAreOneOverRAndZero)
{
  const auto all = test::sampleCylinder (radius, spacing, 0.7, 0.0, 23);
  std::mt19937_64 rng (5);
  for (int i = 0; i < 100; ++i)
  {
    const double angle = 0.15 * test::symmetricUnit (rng), y = 0.15 * test::symmetricUnit (rng);
    const Eigen::Vector3d axis_out (std::sin (angle), 0.0, std::cos (angle));
    const Eigen::Vector3d r = (radius + 0.3 * h * test::symmetricUnit (rng)) * axis_out + Eigen::Vector3d (0, y, 0);
    const auto result = mls::projectPoint (r, test::within (all, r, 3 * h), parameters (), 0.0, axis_out);
    ASSERT_TRUE (result.valid ());
    const Eigen::Vector2d radial (result.point.x (), result.point.z ());
    EXPECT_NEAR (radial.norm (), radius, 1e-3 * h);
    EXPECT_NEAR (result.geometry.k1, 1.0 / radius, 0.01 / radius);
    EXPECT_NEAR (result.geometry.k2, 0.0, 0.01 / radius);
    // The direction of zero curvature is the axis.
    EXPECT_GT (std::abs (result.geometry.direction2.y ()), 0.999);
  }
}

TEST (Projection, SaddleHasOppositePrincipalCurvatures)
{
  const double a = 1.0;
  const auto all = test::sampleSaddle (a, spacing, 0.7, 0.0, 24);
  for (const Eigen::Vector3d& r : {Eigen::Vector3d (0, 0, 0.03), Eigen::Vector3d (0.01, -0.02, -0.04)})
  {
    const auto result =
      mls::projectPoint (r, test::within (all, r, 3 * h), parameters (), 0.0, Eigen::Vector3d::UnitZ ());
    ASSERT_TRUE (result.valid ());
    const Eigen::Vector3d& p = result.point;
    EXPECT_NEAR (p.z (), (p.x () * p.x () - p.y () * p.y ()) / (2 * a), 1e-3 * h);
    EXPECT_NEAR (result.geometry.k1, 1.0 / a, 0.03 / a);
    EXPECT_NEAR (result.geometry.k2, -1.0 / a, 0.03 / a);
    EXPECT_NEAR (result.geometry.meanCurvature (), 0.0, 0.03 / a);
    EXPECT_LT (result.geometry.gaussianCurvature (), -0.9 / (a * a));
  }
}

TEST (Projection, PlaneProjectionIsExact)
{
  const auto all = test::samplePlane (spacing, 0.6, 0.0, 25);
  std::mt19937_64 rng (6);
  for (int i = 0; i < 100; ++i)
  {
    const Eigen::Vector3d r (0.2 * test::symmetricUnit (rng), 0.2 * test::symmetricUnit (rng),
                             0.5 * h * test::symmetricUnit (rng));
    const auto result = project (all, r, parameters ());
    ASSERT_EQ (result.status, mls::ProjectionStatus::Ok);
    EXPECT_NEAR (result.point.z (), 0.0, 1e-9 * h);
    EXPECT_NEAR (result.point.x (), r.x (), 1e-7 * h); // the normal converges to 1e-7 rad, |t| <= h
    EXPECT_NEAR (result.geometry.k1, 0.0, 1e-6 / h);
  }
}

// Uniform noise of amplitude a has sigma = a / sqrt(3); the Gaussian averages about pi h^2 / s^2 ~ 12
// samples, so the projection's error is about sigma / sqrt(12) * 1.4 (fit degrees of freedom).
TEST (Projection, NoisySurfacesAreSmoothed)
{
  const double amplitude = 0.1 * h;
  const double expected_sigma = amplitude / std::sqrt (3.0) / std::sqrt (12.0) * 1.4; // ~0.023 h
  const auto sphere = test::sampleSphereCap (radius, spacing, 0.7, amplitude, 31);
  const auto plane = test::samplePlane (spacing, 0.6, amplitude, 32);
  double sphere_sum = 0.0, plane_sum = 0.0, sphere_max = 0.0;
  const auto queries = queriesNearPole (400, 0.5, 7);
  for (const auto& r : queries)
  {
    const auto on_sphere = project (sphere, r, parameters ());
    ASSERT_TRUE (on_sphere.valid ());
    const double e = std::abs (on_sphere.point.norm () - radius);
    sphere_sum += e;
    sphere_max = std::max (sphere_max, e);
    const Eigen::Vector3d r_plane (r.x (), r.y (), r.z () - radius);
    const auto on_plane = project (plane, r_plane, parameters ());
    ASSERT_TRUE (on_plane.valid ());
    plane_sum += std::abs (on_plane.point.z ());
  }
  const double n = static_cast<double> (queries.size ());
  // mean |error| of a normal variable is 0.8 sigma; allow 2x for correlations of the samples
  EXPECT_LT (sphere_sum / n, 2.0 * 0.8 * expected_sigma);
  EXPECT_LT (plane_sum / n, 2.0 * 0.8 * expected_sigma);
  EXPECT_LT (sphere_max, amplitude); // never worse than the raw noise
}

TEST (Projection, NoisySphereCurvatureIsStillOneOverR)
{
  const auto all = test::sampleSphereCap (radius, spacing, 0.7, 0.02 * h, 33);
  double sum = 0.0;
  const auto queries = queriesNearPole (200, 0.3, 8);
  for (const auto& r : queries)
  {
    const auto result = mls::projectPoint (r, test::within (all, r, 3 * h), parameters (), 0.0, r);
    ASSERT_TRUE (result.valid ());
    sum += result.geometry.meanCurvature ();
  }
  EXPECT_NEAR (sum / static_cast<double> (queries.size ()), 1.0 / radius, 0.03 / radius);
}

// One step of Eq. (3) lands next to the fixed-point set, not on it: the plane of MLS(r) is not quite
// the plane of r. MLSSurface settles with a second step; here the bound that relies on.
TEST (Projection, OneStepLandsWithinATinyFractionOfItsMoveFromAFixedPoint)
{
  const auto all = test::sampleSphereCap (radius, spacing, 0.7, 0.1 * h, 41); // noisy on purpose
  for (const auto& r : queriesNearPole (200, 0.5, 9))
  {
    const auto once = project (all, r, parameters ());
    const auto twice = project (all, once.point, parameters ());
    const auto thrice = project (all, twice.point, parameters ());
    ASSERT_TRUE (thrice.valid ());
    const double first_move = (once.point - r).norm ();
    EXPECT_LT ((twice.point - once.point).norm (), 1e-3 * first_move + 1e-9 * h);
    EXPECT_LT ((thrice.point - twice.point).norm (), 1e-6 * h); // the settled point is a fixed point
  }
}

TEST (Projection, InvariantUnderRigidMotionAndUniformScaling)
{
  const auto all = test::sampleSphereCap (radius, spacing, 0.7, 0.05 * h, 51);
  const Eigen::Affine3d motion =
    Eigen::Translation3d (12.5, -3.0, 40.0) * Eigen::AngleAxisd (0.7, Eigen::Vector3d (1, 2, -0.5).normalized ());
  const double scale = 250.0;
  mls::Neighbourhood moved = all, scaled = all;
  for (auto& p : moved.positions)
    p = motion * p;
  for (auto& p : scaled.positions)
    p *= scale;
  auto scaled_params = parameters ();
  scaled_params.h = h * scale;
  for (const auto& r : queriesNearPole (100, 0.5, 10))
  {
    const auto base = project (all, r, parameters ());
    const auto in_motion = project (moved, motion * r, parameters ());
    const auto in_scale = project (scaled, scale * r, scaled_params);
    ASSERT_TRUE (base.valid () && in_motion.valid () && in_scale.valid ());
    EXPECT_LT ((in_motion.point - motion * base.point).norm (), 1e-6 * h);
    EXPECT_LT ((in_scale.point - scale * base.point).norm (), 1e-6 * h * scale);
    EXPECT_NEAR (std::abs (in_motion.geometry.meanCurvature ()), std::abs (base.geometry.meanCurvature ()), 1e-5 / h);
    EXPECT_NEAR (std::abs (in_scale.geometry.meanCurvature ()) * scale, std::abs (base.geometry.meanCurvature ()),
                 1e-5 / h);
  }
}

TEST (Projection, DisplacementMovesAlongThePlaneNormal)
{
  // Eq. (6): the displaced projection is the plain one plus Delta along n.
  const auto all = test::sampleSphereCap (radius, spacing, 0.7, 0.0, 61);
  const Eigen::Vector3d r = queriesNearPole (1, 0.4, 11).front ();
  const auto nb = test::within (all, r, 3 * h);
  const auto plain = mls::projectPoint (r, nb, parameters ());
  const auto displaced = mls::projectPoint (r, nb, parameters (), 0.01);
  ASSERT_TRUE (plain.valid () && displaced.valid ());
  EXPECT_LT ((displaced.point - (plain.point + 0.01 * plain.plane.normal ())).norm (), 1e-15);
}
