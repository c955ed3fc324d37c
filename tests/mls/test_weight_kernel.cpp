// SPDX-License-Identifier: BSD-3-Clause
#include "analytic_surfaces.h"

#include <pcl_ppss/mls/mls_parameters.h>
#include <pcl_ppss/mls/reference_plane.h>
#include <pcl_ppss/mls/weight_kernel.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace pcl_ppss;
using mls::WeightKernel;

TEST (WeightKernel, CompactIsOneAtTheCentreZeroFromItsSupportAndDecreasing)
{
  EXPECT_EQ (mls::compactWeight (0.0), 1.0);
  EXPECT_EQ (mls::compactWeight (mls::compact_support2), 0.0);
  EXPECT_EQ (mls::compactWeight (10.0), 0.0);
  EXPECT_EQ (mls::compactWeight (std::nan ("")), 0.0);
  double previous = 2.0;
  for (double s = 0.0; s < mls::compact_support2; s += 0.01)
  {
    const double w = mls::compactWeight (s);
    EXPECT_LT (w, previous) << s;
    EXPECT_GT (w, 0.0) << s;
    previous = w;
  }
  EXPECT_DOUBLE_EQ (mls::compact_support * mls::compact_support, mls::compact_support2);
}

TEST (WeightKernel, CompactDerivativesMatchFiniteDifferencesAndVanishAtTheEdge)
{
  const double step = 1e-6;
  for (double s = 0.05; s < mls::compact_support2 - 0.05; s += 0.37)
  {
    const auto k = mls::compactWeightDerivatives (s);
    EXPECT_EQ (k.w, mls::compactWeight (s));
    const double dw = (mls::compactWeight (s + step) - mls::compactWeight (s - step)) / (2 * step);
    const auto up = mls::compactWeightDerivatives (s + step), down = mls::compactWeightDerivatives (s - step);
    EXPECT_NEAR (k.dw, dw, 1e-8);
    EXPECT_NEAR (k.ddw, (up.dw - down.dw) / (2 * step), 1e-7);
  }
  // C^2 at the support's edge: value, slope and curvature all go to 0 continuously.
  const auto edge = mls::compactWeightDerivatives (mls::compact_support2 - 1e-9);
  EXPECT_LT (edge.w, 1e-30);
  EXPECT_LT (std::abs (edge.dw), 1e-20);
  EXPECT_LT (std::abs (edge.ddw), 1e-10);
}

TEST (WeightKernel, BothKernelsHaveTheSecondMomentHSquaredOverThePlane)
{
  // Mean of d^2 under theta over the plane: integral of theta(d) d^2 2 pi d dd / integral of theta 2 pi d dd.
  for (const WeightKernel kernel : {WeightKernel::Gaussian, WeightKernel::Compact})
  {
    double mass = 0.0, moment = 0.0;
    const double dd = 1e-4;
    for (double d = 0.5 * dd; d < 6.0; d += dd)
    {
      const double w = mls::kernelWeight (kernel, d * d) * d;
      mass += w;
      moment += w * d * d;
    }
    EXPECT_NEAR (moment / mass, 1.0, 1e-4) << mls::toString (kernel);
  }
}

TEST (WeightKernel, SearchRadiusIsTheSupportForCompactAndTheCutoffForGaussian)
{
  mls::MLSParameters p;
  p.h = 0.5;
  EXPECT_EQ (p.kernel, WeightKernel::Compact); // the default
  EXPECT_DOUBLE_EQ (p.searchRadius (), mls::compact_support * 0.5);
  p.kernel = WeightKernel::Gaussian;
  p.cutoff = 3.0;
  EXPECT_DOUBLE_EQ (p.searchRadius (), 1.5);
}

TEST (WeightKernel, ThePlaneFoundIsALocalMinimumOfEquationOneForEitherKernel)
{
  // Wrong derivatives in Newton's method stop it short of the minimum: a nearby plane would then
  // have a lower energy.
  const double R = 1.0, s = 0.05, h = 0.1;
  const auto all = test::sampleSphereCap (R, s, 0.7, 0.2 * h, 5);
  std::mt19937_64 rng (9);
  for (const WeightKernel kernel : {WeightKernel::Gaussian, WeightKernel::Compact})
  {
    mls::MLSParameters params;
    params.h = h;
    params.kernel = kernel;
    for (int k = 0; k < 40; ++k)
    {
      const Eigen::Vector3d on (0.2 * test::symmetricUnit (rng), 0.2 * test::symmetricUnit (rng), 0.0);
      const Eigen::Vector3d p (on.x (), on.y (), std::sqrt (R * R - on.squaredNorm ()));
      const Eigen::Vector3d r = p + 0.4 * h * test::symmetricUnit (rng) * p.normalized () +
                                0.3 * h * Eigen::Vector3d (test::symmetricUnit (rng), test::symmetricUnit (rng), 0.0);
      const auto nb = test::within (all, r, params.searchRadius ());
      const auto plane = mls::computeReferencePlane (r, nb, params);
      ASSERT_EQ (plane.status, mls::PlaneStatus::Converged) << mls::toString (kernel) << " query " << k;
      const double e = mls::planeEnergy (r, nb, plane.normal (), plane.t, h, kernel);
      EXPECT_NEAR (e, plane.energy, 1e-12 * (1.0 + e));
      const double slack = 1e-12 * (1.0 + e);
      for (const double dt : {-1e-4 * h, 1e-4 * h})
        EXPECT_GE (mls::planeEnergy (r, nb, plane.normal (), plane.t + dt, h, kernel), e - slack);
      for (const Eigen::Vector3d& v : {plane.frame.e1, plane.frame.e2, Eigen::Vector3d (-plane.frame.e1)})
        EXPECT_GE (mls::planeEnergy (r, nb, (plane.normal () + 1e-4 * v).normalized (), plane.t, h, kernel), e - slack)
          << mls::toString (kernel) << " query " << k;
    }
  }
}

TEST (WeightKernel, CompactAndGaussianSurfacesAgreeOnASphere)
{
  // Same second moment: on a clean sphere both project r onto the sphere to within a small fraction of h.
  const double R = 1.0, s = 0.02, h = 0.05;
  const auto all = test::sampleSphereCap (R, s, 0.4, 0.0, 2);
  const Eigen::Vector3d r (0.03, -0.05, 1.02);
  for (const WeightKernel kernel : {WeightKernel::Gaussian, WeightKernel::Compact})
  {
    mls::MLSParameters params;
    params.h = h;
    params.kernel = kernel;
    const auto plane = mls::computeReferencePlane (r, test::within (all, r, params.searchRadius ()), params);
    ASSERT_TRUE (plane.valid ());
    EXPECT_GT (std::abs (plane.normal ().dot (r.normalized ())), 1.0 - 1e-3) << mls::toString (kernel);
  }
}
