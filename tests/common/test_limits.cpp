// SPDX-License-Identifier: BSD-3-Clause
// The front ends' limits (pcl_ppss/common/limits.h, thread_count.h): each check accepts its range's
// ends, refuses the values just outside and the non-finite ones, and names the option it is given.
#include <pcl_ppss/common/limits.h>
#include <pcl_ppss/common/thread_count.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace pcl_ppss;

TEST (FrontEndLimits, ThreadsAcceptTheRangeAndNameTheOption)
{
  EXPECT_EQ (threadsError ("threads", 0), "");
  EXPECT_EQ (threadsError ("threads", max_threads), "");
  EXPECT_EQ (threadsError ("-threads", max_threads + 1),
             "-threads: expected a thread count in [0, 256] (0: one per core), got 257");
  EXPECT_NE (threadsError ("threads", -1).find ("threads: "), std::string::npos);
  EXPECT_NE (threadsError ("threads", 1000000).find ("got 1000000"), std::string::npos);
}

TEST (FrontEndLimits, LevelsAndGains)
{
  EXPECT_EQ (levelsError ("levels", 0, 0, max_refine_levels), "");
  EXPECT_EQ (levelsError ("levels", 12, 0, max_refine_levels), "");
  EXPECT_EQ (levelsError ("levels", 13, 0, max_refine_levels), "levels: expected a level count in [0, 12], got 13");
  EXPECT_NE (levelsError ("-levels", -1, 0, max_encode_levels), "");
  EXPECT_EQ (gainsError ("gains", {-max_gain, 0.0, max_gain}), "");
  for (const double bad : {std::nextafter (max_gain, 2 * max_gain), -1e39, std::numeric_limits<double>::quiet_NaN (),
                           std::numeric_limits<double>::infinity ()})
    EXPECT_EQ (gainsError ("-gains", {1.0, bad}).rfind ("-gains: ", 0), 0u) << bad;
}

TEST (FrontEndLimits, TheEstimatesCountFourTimesThePointsPerLevel)
{
  // n base points and L levels of 4, 16, 64, ... times n: n (4^(L+1) - 1) / 3.
  EXPECT_DOUBLE_EQ (refinedPoints (100.0, 0, 1.0), 100.0);
  EXPECT_DOUBLE_EQ (refinedPoints (100.0, 2, 1.0), 100.0 + 400.0 + 1600.0);
  EXPECT_DOUBLE_EQ (refinedPoints (100.0, 1, 9.0), 100.0 + 3600.0);
  EXPECT_DOUBLE_EQ (encodedPoints (300.0, 3, 1.0), 300.0 + 400.0);
  // A sampling interval 1/k of the default makes every level k^2 times denser; a larger one changes nothing.
  EXPECT_DOUBLE_EQ (densityScale (1.0, 0.25), 16.0);
  EXPECT_DOUBLE_EQ (densityScale (1.0, 2.0), 1.0);
  EXPECT_DOUBLE_EQ (densityScale (1.0, 0.0), 1.0);
  EXPECT_DOUBLE_EQ (refineDensityScale (0.5, 0.0, 0.125), 4.0); // h0 = 2 x 0.5, default rho 0.25
  EXPECT_DOUBLE_EQ (refineDensityScale (0.5, 2.0, 0.25), 4.0);  // h0 = 2, default rho 0.5
}

TEST (FrontEndLimits, TheMemoryCheckGivesTheLargestLevelsThatFit)
{
  const double budget = memoryBudgetBytes ();
  ASSERT_GT (budget, 0.0);
  // One byte a point and budget / 2 points a level: levels 0 and 1 fit, 2 does not.
  const auto points = [budget] (int l) { return l * budget / 2.0; };
  EXPECT_EQ (memoryError ({"levels", "", 0.0}, 2, points, 1.0), "");
  const std::string error = memoryError ({"levels", "", 0.0}, 3, points, 1.0);
  EXPECT_EQ (error.rfind ("levels 3: about ", 0), 0u) << error;
  EXPECT_NE (error.find ("give levels 2 or fewer"), std::string::npos) << error;
  const std::string with_rho = memoryError ({"-levels", "-rho", 1e-7}, 3, points, 1.0);
  EXPECT_EQ (with_rho.rfind ("-levels 3 with -rho 1e-07: about ", 0), 0u) << with_rho;
  EXPECT_NE (with_rho.find ("or a larger -rho"), std::string::npos) << with_rho;
}
