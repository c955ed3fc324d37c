// SPDX-License-Identifier: BSD-3-Clause
#include "analytic_surfaces.h"

#include <pcl_ppss/mls/reference_plane.h>

#include <gtest/gtest.h>

using namespace pcl_ppss;
using mls::PlaneStatus;

namespace {

mls::MLSParameters
parameters (double h)
{
  mls::MLSParameters p;
  p.h = h;
  return p;
}

} // namespace

TEST (ReferencePlane, PlaneIsFoundExactly)
{
  const double s = 0.05, h = 0.1;
  const auto all = test::samplePlane (s, 0.6, 0.0, 1);
  const Eigen::Vector3d r (0.013, -0.021, 0.032);
  const auto plane = mls::computeReferencePlane (r, test::within (all, r, 3 * h), parameters (h));
  ASSERT_EQ (plane.status, PlaneStatus::Converged);
  EXPECT_LT (plane.normal ().cross (Eigen::Vector3d::UnitZ ()).norm (), 1e-9);
  EXPECT_NEAR (plane.q.z (), 0.0, 1e-9);
  EXPECT_NEAR (plane.q.x (), r.x (), 1e-9);
  EXPECT_NEAR (plane.q.y (), r.y (), 1e-9);
  EXPECT_NEAR (std::abs (plane.t), 0.032, 1e-9);
  EXPECT_NEAR (plane.energy, 0.0, 1e-12);
}

TEST (ReferencePlane, EnergyOfEquationOneNeverIncreasesAcrossRounds)
{
  const double R = 1.0, s = 0.05, h = 0.1;
  const auto all = test::sampleSphereCap (R, s, 0.7, 0.2 * h, 11); // noisy
  std::mt19937_64 rng (3);
  std::vector<double> trace;
  int multi_round = 0;
  for (int k = 0; k < 300; ++k)
  {
    const Eigen::Vector3d on (0.2 * test::symmetricUnit (rng), 0.2 * test::symmetricUnit (rng), 0.0);
    const Eigen::Vector3d p = Eigen::Vector3d (on.x (), on.y (), std::sqrt (R * R - on.squaredNorm ()));
    const Eigen::Vector3d r = p + 0.5 * h * test::symmetricUnit (rng) * p.normalized () +
                              0.2 * h * Eigen::Vector3d (test::symmetricUnit (rng), test::symmetricUnit (rng), 0);
    const auto plane =
      mls::computeReferencePlane (r, test::within (all, r, 3 * h), parameters (h), Eigen::Vector3d::Zero (), &trace);
    ASSERT_TRUE (plane.valid ());
    ASSERT_EQ (trace.size (), static_cast<std::size_t> (plane.rounds + 1));
    for (std::size_t i = 1; i < trace.size (); ++i)
      ASSERT_LE (trace[i], trace[i - 1]) << "round " << i << " of query " << k;
    EXPECT_EQ (trace.back (), plane.energy);
    // the public Eq. (1) evaluates the same energy at the plane found
    EXPECT_NEAR (mls::planeEnergy (r, test::within (all, r, 3 * h), plane.normal (), plane.t, h), plane.energy,
                 1e-9 * (1.0 + plane.energy));
    multi_round += plane.rounds > 1;
  }
  EXPECT_GT (multi_round, 0); // the alternation was exercised, not a single step
}

TEST (ReferencePlane, ConvergesFromHalfAnHOffTheSurface)
{
  const double R = 1.0, s = 0.05, h = 0.1;
  const auto all = test::sampleSphereCap (R, s, 0.7, 0.0, 5);
  for (double offset : {-0.5, -0.25, 0.0, 0.25, 0.5})
  {
    const Eigen::Vector3d foot = Eigen::Vector3d (0.1, -0.05, 0.0) + Eigen::Vector3d (0, 0, std::sqrt (1 - 0.0125));
    const Eigen::Vector3d r = foot + offset * h * foot.normalized ();
    const auto plane = mls::computeReferencePlane (r, test::within (all, r, 3 * h), parameters (h));
    EXPECT_EQ (plane.status, PlaneStatus::Converged) << "offset " << offset;
    // The plane's normal is the sphere's normal at the foot, up to the curvature's small bias.
    EXPECT_GT (std::abs (plane.normal ().dot (foot.normalized ())), 1.0 - 1e-4) << "offset " << offset;
    // q lies on the normal line through r, within one h of it.
    EXPECT_LE (std::abs (plane.t), h);
  }
}

TEST (ReferencePlane, OrientationFollowsTheHint)
{
  const auto all = test::samplePlane (0.05, 0.5, 0.0, 2);
  const Eigen::Vector3d r (0, 0, 0.01);
  const auto up = mls::computeReferencePlane (r, all, parameters (0.1), Eigen::Vector3d (0.1, 0, 1));
  const auto down = mls::computeReferencePlane (r, all, parameters (0.1), Eigen::Vector3d (0, 0.2, -1));
  EXPECT_GT (up.normal ().z (), 0.99);
  EXPECT_LT (down.normal ().z (), -0.99);
  EXPECT_NEAR ((up.q - down.q).norm (), 0.0, 1e-12);
  // Without a hint the sign is a fixed function of the data: the largest component is positive.
  const auto none = mls::computeReferencePlane (r, all, parameters (0.1));
  EXPECT_GT (none.normal ().z (), 0.99);
}
