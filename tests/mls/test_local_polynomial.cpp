// SPDX-License-Identifier: BSD-3-Clause
#include "analytic_surfaces.h"

#include <pcl_ppss/mls/local_polynomial.h>

#include <gtest/gtest.h>

using namespace pcl_ppss;

namespace {

mls::ReferencePlane
planeAtOrigin ()
{
  mls::ReferencePlane plane;
  plane.q = Eigen::Vector3d::Zero ();
  plane.frame = mls::makeLocalFrame (Eigen::Vector3d::UnitZ ()); // e1 = x, e2 = y
  plane.status = mls::PlaneStatus::Converged;
  return plane;
}

// A polynomial in scaled coordinates, written out by hand (not through the code under test).
double
knownPolynomial (int degree, double x, double y)
{
  double z = 0.02 + 0.1 * x - 0.3 * y;
  if (degree >= 2)
    z += 0.25 * x * x - 0.1 * x * y + 0.4 * y * y;
  if (degree >= 3)
    z += 0.05 * x * x * x - 0.02 * x * x * y + 0.03 * x * y * y + 0.01 * y * y * y;
  if (degree >= 4)
    z += 0.004 * x * x * x * x + 0.003 * x * x * y * y - 0.002 * y * y * y * y + 0.001 * x * y * y * y;
  return z;
}

} // namespace

TEST (LocalPolynomial, RecoversAPolynomialOfEachDegreeExactly)
{
  const double h = 0.5;
  for (int degree = 1; degree <= 4; ++degree)
  {
    mls::Neighbourhood nb;
    std::mt19937_64 rng (degree);
    for (int i = 0; i < 200; ++i)
    {
      const double x = 1.5 * test::symmetricUnit (rng), y = 1.5 * test::symmetricUnit (rng);
      nb.positions.emplace_back (h * x, h * y, h * knownPolynomial (degree, x, y));
    }
    mls::MLSParameters params;
    params.h = h;
    params.order = degree;
    const auto fit = mls::fitLocalPolynomial (planeAtOrigin (), nb, params);
    ASSERT_EQ (fit.status, mls::FitStatus::Ok);
    ASSERT_EQ (fit.polynomial.degree, degree);
    for (int k = 0; k < 20; ++k)
    {
      const double x = test::symmetricUnit (rng), y = test::symmetricUnit (rng);
      EXPECT_NEAR (fit.polynomial.evaluate (x, y), knownPolynomial (degree, x, y), 1e-10) << "degree " << degree;
    }
    EXPECT_NEAR (fit.polynomial.heightAtOrigin (), h * 0.02, 1e-10);
    EXPECT_NEAR (fit.polynomial.gradientAtOrigin ().x (), 0.1, 1e-9);
    EXPECT_NEAR (fit.polynomial.gradientAtOrigin ().y (), -0.3, 1e-9);
    if (degree >= 2)
    {
      const Eigen::Matrix2d hessian = fit.polynomial.hessianAtOrigin ();
      EXPECT_NEAR (hessian (0, 0), 0.5 / h, 1e-8);
      EXPECT_NEAR (hessian (0, 1), -0.1 / h, 1e-8);
      EXPECT_NEAR (hessian (1, 1), 0.8 / h, 1e-8);
    }
  }
}

TEST (LocalPolynomial, TooFewNeighboursFallBackToALowerDegree)
{
  mls::MLSParameters params;
  params.h = 1.0;
  params.order = 2; // needs 6 + 2 = 8 neighbours
  mls::Neighbourhood nb;
  std::mt19937_64 rng (4);
  for (int i = 0; i < 7; ++i)
  {
    const double x = test::symmetricUnit (rng), y = test::symmetricUnit (rng);
    nb.positions.emplace_back (x, y, 0.2 * x - 0.1 * y + 0.05);
  }
  const auto fit = mls::fitLocalPolynomial (planeAtOrigin (), nb, params);
  EXPECT_EQ (fit.status, mls::FitStatus::ReducedDegree);
  EXPECT_EQ (fit.polynomial.degree, 1);
  EXPECT_NEAR (fit.polynomial.heightAtOrigin (), 0.05, 1e-12); // a plane is still fitted exactly
}

TEST (LocalPolynomial, RankDeficientDesignFallsBackAndStaysFinite)
{
  // All samples on the line y = 0 of the plane: no polynomial in y is determined.
  mls::MLSParameters params;
  params.h = 1.0;
  params.order = 2;
  mls::Neighbourhood nb;
  for (int i = -10; i <= 10; ++i)
    nb.positions.emplace_back (0.1 * i, 0.0, 0.3);
  const auto fit = mls::fitLocalPolynomial (planeAtOrigin (), nb, params);
  EXPECT_EQ (fit.status, mls::FitStatus::ReducedDegree);
  EXPECT_EQ (fit.polynomial.degree, 0);
  EXPECT_TRUE (fit.polynomial.coefficients.allFinite ());
  EXPECT_NEAR (fit.polynomial.heightAtOrigin (), 0.3, 1e-12);
}

TEST (LocalPolynomial, NoNeighboursIsReported)
{
  mls::MLSParameters params;
  params.h = 1.0;
  const auto fit = mls::fitLocalPolynomial (planeAtOrigin (), mls::Neighbourhood{}, params);
  EXPECT_EQ (fit.status, mls::FitStatus::NoNeighbours);
  EXPECT_EQ (fit.polynomial.heightAtOrigin (), 0.0);
}
