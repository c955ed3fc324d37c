// SPDX-License-Identifier: BSD-3-Clause
#include "analytic_surfaces.h"

#include <pcl_ppss/mls/gaussian_weight.h>

#include <gtest/gtest.h>

#include <limits>

using pcl_ppss::mls::expNonPositive;

TEST (GaussianWeight, MatchesTheLibraryExponentialToAFewUlps)
{
  std::mt19937_64 rng (1);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i)
  {
    // dense near 0 (where the weights live), and across the whole range
    const double x = i % 2 == 0 ? -12.0 * (0.5 + 0.5 * pcl_ppss::test::symmetricUnit (rng))
                                : -707.0 * (0.5 + 0.5 * pcl_ppss::test::symmetricUnit (rng));
    const double expected = std::exp (x);
    worst = std::max (worst, std::abs (expNonPositive (x) - expected) / expected);
  }
  EXPECT_LT (worst, 1e-15);
  EXPECT_EQ (expNonPositive (0.0), 1.0);
  EXPECT_EQ (expNonPositive (-0.0), 1.0);
  EXPECT_NEAR (expNonPositive (-1.0), 0.36787944117144233, 1e-16);
}

TEST (GaussianWeight, EdgesAreSafe)
{
  EXPECT_EQ (expNonPositive (-709.0), 0.0);
  EXPECT_EQ (expNonPositive (-std::numeric_limits<double>::infinity ()), 0.0);
  EXPECT_EQ (expNonPositive (std::numeric_limits<double>::quiet_NaN ()), 0.0);
  EXPECT_EQ (expNonPositive (1e-18), 1.0); // rounding noise above 0 is clamped
  // monotone across the reduction's interval boundaries
  double previous = 1.0;
  for (double x = 0.0; x > -40.0; x -= 0.001)
  {
    const double v = expNonPositive (x);
    ASSERT_LE (v, previous) << x;
    previous = v;
  }
}
