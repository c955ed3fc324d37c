// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/mls/point_spacing.h>

#include <pcl/common/point_tests.h>
#include <pcl/kdtree/kdtree_flann.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

using namespace pcl_ppss;

namespace {

constexpr int k = 8;
constexpr std::size_t max_samples = 20000;

/** The estimate's definition on its own: the k + 1 smallest of FLANN's L2_Simple float squared
 * distances ((0 + dx^2) + dy^2) + dz^2 by sorting all of them, for every strided finite point. */
double
bruteForceSpacing (const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  std::vector<pcl::PointXYZ> finite;
  for (const auto& p : cloud)
    if (pcl::isFinite (p))
      finite.push_back (p);
  if (finite.size () <= static_cast<std::size_t> (k))
    return 0.0;
  const std::size_t stride = (finite.size () + max_samples - 1) / max_samples;
  std::vector<float> d (finite.size ());
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < finite.size (); i += stride)
  {
    for (std::size_t j = 0; j < finite.size (); ++j)
    {
      const float q[3] = {finite[i].x, finite[i].y, finite[i].z};
      const float p[3] = {finite[j].x, finite[j].y, finite[j].z};
      float result = 0.0f;
      for (int c = 0; c < 3; ++c)
      {
        const float diff = q[c] - p[c];
        result += diff * diff;
      }
      d[j] = result;
    }
    std::nth_element (d.begin (), d.begin () + k, d.end ());
    sum += std::sqrt (static_cast<double> (d[k]));
    ++count;
  }
  if (!(sum > 0.0))
    return 0.0;
  return (sum / static_cast<double> (count)) / std::sqrt (k / M_PI);
}

/** The estimate as it was first written, through PCL's KdTreeFLANN (the values old streams hold). */
double
kdTreeFlannSpacing (const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  auto finite = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  for (const auto& p : cloud)
    if (pcl::isFinite (p))
      finite->push_back (p);
  if (finite->size () <= static_cast<std::size_t> (k))
    return 0.0;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (finite);
  const std::size_t stride = (finite->size () + max_samples - 1) / max_samples;
  pcl::Indices indices (k + 1);
  std::vector<float> squared_distances (k + 1);
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < finite->size (); i += stride)
    if (tree.nearestKSearch ((*finite)[i], k + 1, indices, squared_distances) == k + 1)
    {
      sum += std::sqrt (static_cast<double> (squared_distances[k]));
      ++count;
    }
  if (count == 0 || !(sum > 0.0))
    return 0.0;
  return (sum / static_cast<double> (count)) / std::sqrt (k / M_PI);
}

/** n points near a wavy sheet of extent \a scale about \a offset (float precision far from 0). */
pcl::PointCloud<pcl::PointXYZ>
randomSheet (std::size_t n, std::uint64_t seed, double scale, double offset)
{
  std::mt19937_64 rng (seed);
  std::uniform_real_distribution<double> unit (-1.0, 1.0);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (std::size_t i = 0; i < n; ++i)
  {
    const double u = unit (rng), v = unit (rng);
    const double w = 0.1 * std::sin (3.0 * u) * std::cos (2.0 * v) + 0.01 * unit (rng);
    cloud.push_back (pcl::PointXYZ (static_cast<float> (offset + scale * u), static_cast<float> (offset + scale * v),
                                    static_cast<float> (offset + scale * w)));
  }
  return cloud;
}

/** Every other point repeated (exact ties) and a NaN or an infinite coordinate every 7th point. */
pcl::PointCloud<pcl::PointXYZ>
withDuplicatesAndNaN (const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  pcl::PointCloud<pcl::PointXYZ> out;
  const float nan = std::numeric_limits<float>::quiet_NaN (), inf = std::numeric_limits<float>::infinity ();
  for (std::size_t i = 0; i < cloud.size (); ++i)
  {
    out.push_back (cloud[i]);
    if (i % 2 == 0)
      out.push_back (cloud[i]);
    if (i % 7 == 0)
      out.push_back (i % 14 == 0 ? pcl::PointXYZ (nan, cloud[i].y, cloud[i].z) : pcl::PointXYZ (cloud[i].x, inf, 0.0f));
  }
  return out;
}

/** A regular lattice (many equal distances and points exactly on the tree's cuts), \a n per side. */
pcl::PointCloud<pcl::PointXYZ>
lattice (int n, float step)
{
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      cloud.push_back (pcl::PointXYZ (step * static_cast<float> (i), step * static_cast<float> (j),
                                      step * static_cast<float> ((i + j) % 3)));
  return cloud;
}

} // namespace

TEST (PointSpacing, EqualsTheBruteForceKthDistanceExactly)
{
  for (std::uint64_t seed = 1; seed <= 12; ++seed)
  {
    const std::size_t n = 9 + 37 * seed;
    const auto cloud = randomSheet (n, seed, seed % 2 ? 1.0 : 0.01, seed % 3 ? 0.0 : 100.0);
    const double expected = bruteForceSpacing (cloud);
    EXPECT_GT (expected, 0.0);
    EXPECT_EQ (mls::estimatePointSpacing (cloud), expected) << "seed " << seed;
    const auto messy = withDuplicatesAndNaN (cloud);
    EXPECT_EQ (mls::estimatePointSpacing (messy), bruteForceSpacing (messy)) << "seed " << seed;
  }
  const auto grid = lattice (30, 0.1f);
  EXPECT_EQ (mls::estimatePointSpacing (grid), bruteForceSpacing (grid));
}

TEST (PointSpacing, EqualsPclKdTreeFlannExactly)
{
  // Up to 20,000 queries (every point), then strided (50,000 and more finite points).
  const std::size_t sizes[] = {500, 4000, 19999, 20001, 50000, 120000};
  std::uint64_t seed = 100;
  for (const std::size_t n : sizes)
  {
    for (const double offset : {0.0, 1000.0})
    {
      const auto cloud = randomSheet (n, ++seed, 1.0, offset);
      const double expected = kdTreeFlannSpacing (cloud);
      EXPECT_GT (expected, 0.0);
      EXPECT_EQ (mls::estimatePointSpacing (cloud), expected) << n << " points about " << offset;
      // The searches in parallel: the same value for every thread count.
      EXPECT_EQ (mls::estimatePointSpacing (cloud, 2), expected) << n << " points, 2 threads";
      EXPECT_EQ (mls::estimatePointSpacing (cloud, 3), expected) << n << " points, 3 threads";
      const auto messy = withDuplicatesAndNaN (cloud);
      EXPECT_EQ (mls::estimatePointSpacing (messy), kdTreeFlannSpacing (messy)) << n << " points, messy";
      EXPECT_EQ (mls::estimateSpacings (messy, 2).without_far, mls::estimateSurfaceSpacing (messy)) << n;
    }
  }
  for (const int n : {60, 200})
  {
    const auto grid = lattice (n, 0.37f);
    EXPECT_EQ (mls::estimatePointSpacing (grid), kdTreeFlannSpacing (grid)) << n << " x " << n;
    const auto messy = withDuplicatesAndNaN (grid);
    EXPECT_EQ (mls::estimatePointSpacing (messy), kdTreeFlannSpacing (messy)) << n << " x " << n << ", messy";
  }
}

TEST (PointSpacing, DegenerateClouds)
{
  pcl::PointCloud<pcl::PointXYZ> cloud;
  EXPECT_EQ (mls::estimatePointSpacing (cloud), 0.0);
  for (int i = 0; i < 9; ++i)
    cloud.push_back (pcl::PointXYZ (static_cast<float> (i), 0.0f, 0.0f));
  const float nan = std::numeric_limits<float>::quiet_NaN ();
  pcl::PointCloud<pcl::PointXYZ> eight = cloud;
  eight.back () = pcl::PointXYZ (nan, nan, nan);
  EXPECT_EQ (mls::estimatePointSpacing (eight), 0.0);
  EXPECT_EQ (mls::estimatePointSpacing (cloud), kdTreeFlannSpacing (cloud));
  EXPECT_GT (mls::estimatePointSpacing (cloud), 0.0);
  // All at one place: no extent.
  pcl::PointCloud<pcl::PointXYZ> same;
  for (int i = 0; i < 100; ++i)
    same.push_back (pcl::PointXYZ (1.0f, 2.0f, 3.0f));
  EXPECT_EQ (mls::estimatePointSpacing (same), 0.0);
  // Squared distances that overflow float: the value PCL's search gave.
  pcl::PointCloud<pcl::PointXYZ> huge = cloud;
  for (int i = 0; i < 20; ++i)
    huge.push_back (pcl::PointXYZ (3e37f * static_cast<float> (i % 5 - 2), 1e20f * static_cast<float> (i), 0.0f));
  EXPECT_EQ (mls::estimatePointSpacing (huge), kdTreeFlannSpacing (huge));
  // The searches that found fewer than 9 points take the previous search's distance, as in order.
  EXPECT_EQ (mls::estimatePointSpacing (huge, 2), kdTreeFlannSpacing (huge));
  EXPECT_EQ (mls::estimatePointSpacing (huge, 4), kdTreeFlannSpacing (huge));
}

TEST (SurfaceSpacing, EqualsThePointSpacingExactlyWithoutFarPoints)
{
  for (std::uint64_t seed = 1; seed <= 6; ++seed)
  {
    const auto sheet = randomSheet (500 + 300 * seed, seed, 1.0, 0.0);
    EXPECT_EQ (mls::estimateSurfaceSpacing (sheet), mls::estimatePointSpacing (sheet)) << seed;
  }
  const auto grid = lattice (40, 0.01f);
  EXPECT_EQ (mls::estimateSurfaceSpacing (grid), mls::estimatePointSpacing (grid));
}

TEST (SurfaceSpacing, AFewFarOutliersDoNotMoveIt)
{
  // A lattice of step 0.01 (a known spacing), then 1% of its points again 100 to 1,000 units away.
  const auto clean = lattice (60, 0.01f);
  auto noisy = clean;
  std::mt19937_64 rng (3);
  std::uniform_real_distribution<double> far (100.0, 1000.0), sign (-1.0, 1.0);
  for (int i = 0; i < 36; ++i)
    noisy.push_back (pcl::PointXYZ (static_cast<float> (far (rng) * (sign (rng) < 0 ? -1 : 1)),
                                    static_cast<float> (far (rng)), static_cast<float> (far (rng))));
  const double s = mls::estimatePointSpacing (clean);
  EXPECT_NEAR (mls::estimateSurfaceSpacing (noisy), s, 0.01 * s);
  EXPECT_GT (mls::estimatePointSpacing (noisy), 10.0 * s); // the plain mean, which they inflate
  EXPECT_EQ (mls::estimateSurfaceSpacing (pcl::PointCloud<pcl::PointXYZ> ()), 0.0);
}

TEST (SurfaceSpacing, BothEstimatesFromOneSearchAreTheTwoFunctions)
{
  auto cloud = lattice (30, 0.02f);
  cloud.push_back (pcl::PointXYZ (500.0f, 500.0f, 500.0f));
  for (const auto& c : {cloud, randomSheet (900, 4, 1.0, 0.0)})
  {
    const mls::SpacingEstimates both = mls::estimateSpacings (c);
    EXPECT_EQ (both.mean, mls::estimatePointSpacing (c));
    EXPECT_EQ (both.without_far, mls::estimateSurfaceSpacing (c));
  }
}
