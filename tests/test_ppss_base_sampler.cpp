// SPDX-License-Identifier: BSD-3-Clause
// PPSSBaseSampler: the base point set of Sec. 4.2 as a PCL filter, on synthetic and real clouds.
#include "mls/analytic_surfaces.h"
#include "test_data.h"

#include <pcl_ppss/point_spacing.h>
#include <pcl_ppss/ppss_base_sampler.h>

#include <pcl/common/io.h>
#include <pcl/common/point_tests.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>

using namespace pcl_ppss;

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

Cloud::Ptr
toCloud (const mls::Neighbourhood& samples)
{
  auto cloud = pcl::make_shared<Cloud> ();
  for (const auto& p : samples.positions)
    cloud->push_back (
      pcl::PointXYZ (static_cast<float> (p.x ()), static_cast<float> (p.y ()), static_cast<float> (p.z ())));
  return cloud;
}

/** \brief The unit sphere near its north pole, out to 0.8 rad of arc: 6561 points, 0.02 apart. */
Cloud::Ptr
sphereCap ()
{
  return toCloud (test::sampleSphereCap (1.0, 0.02, 0.8, 0.0, 17));
}

template <typename PointT>
double
squaredDistance (const PointT& a, const PointT& b)
{
  return (a.getVector3fMap ().template cast<double> () - b.getVector3fMap ().template cast<double> ()).squaredNorm ();
}

/** \brief Smallest squared distance between two of the points \a indices (brute force). */
double
minimumPairDistance2 (const Cloud& cloud, const pcl::Indices& indices)
{
  double best = std::numeric_limits<double>::infinity ();
  for (std::size_t i = 0; i < indices.size (); ++i)
    for (std::size_t j = i + 1; j < indices.size (); ++j)
      best = std::min (best, squaredDistance (cloud[indices[i]], cloud[indices[j]]));
  return best;
}

/** \brief How many of the points \a reference are farther than \a h from every point \a base (brute force). */
std::size_t
uncoveredCount (const Cloud& cloud, const pcl::Indices& reference, const pcl::Indices& base, double h)
{
  std::size_t uncovered = 0;
  for (const auto r : reference)
  {
    bool covered = false;
    for (std::size_t b = 0; b < base.size () && !covered; ++b)
      covered = squaredDistance (cloud[r], cloud[base[b]]) <= h * h;
    uncovered += covered ? 0 : 1;
  }
  return uncovered;
}

pcl::Indices
allIndices (const Cloud& cloud)
{
  pcl::Indices indices (cloud.size ());
  for (std::size_t i = 0; i < indices.size (); ++i)
    indices[i] = static_cast<pcl::index_t> (i);
  return indices;
}

/** \brief Run a sampler with default settings, changed by \a configure. */
template <typename Configure>
pcl::Indices
sample (const Cloud::Ptr& cloud, Configure configure, PPSSBaseSampler<pcl::PointXYZ>* out_sampler = nullptr)
{
  PPSSBaseSampler<pcl::PointXYZ> local;
  PPSSBaseSampler<pcl::PointXYZ>& sampler = out_sampler ? *out_sampler : local;
  sampler.setInputCloud (cloud);
  configure (sampler);
  pcl::Indices indices;
  sampler.filter (indices);
  return indices;
}

const auto defaults = [] (PPSSBaseSampler<pcl::PointXYZ>&) {};

} // namespace

TEST (SeededPermutation, IsAPortablePermutation)
{
  // Fisher-Yates with a bounded draw on the raw output of std::mt19937_64 (fixed by the standard):
  // these values hold with every standard library (cross-checked with an independent implementation of
  // the generator and the shuffle when this test was written); std::shuffle would give others.
  const std::vector<std::size_t> expected = {3, 7, 6, 8, 1, 5, 4, 0, 9, 2};
  EXPECT_EQ (seededPermutation (10, 0x5eed), expected);
  EXPECT_TRUE (seededPermutation (0, 1).empty ());
  EXPECT_EQ (seededPermutation (1, 1), std::vector<std::size_t> (1, 0));
  auto big = seededPermutation (1000, 7);
  EXPECT_NE (big, seededPermutation (1000, 8));
  std::sort (big.begin (), big.end ());
  for (std::size_t i = 0; i < big.size (); ++i)
    ASSERT_EQ (big[i], i);
}

TEST (PPSSBaseSampler, NoTwoBasePointsAreWithinH)
{
  PCL_PPSS_REQUIRE_DATA ();
  for (const bool coverage : {false, true})
  {
    PPSSBaseSampler<pcl::PointXYZ> sampler;
    const auto bunny = test::loadCloud ("bunny.pcd");
    const auto base = sample (
      bunny, [&] (auto& s) { s.setCoveragePass (coverage); }, &sampler);
    const double h = sampler.getUsedGaussianWidth ();
    ASSERT_GT (base.size (), bunny->size () / 50);
    EXPECT_GT (minimumPairDistance2 (*bunny, base), h * h) << "coverage " << coverage;

    const auto cap = sphereCap ();
    const auto cap_base = sample (cap, [&] (auto& s) {
      s.setGaussianWidth (0.08);
      s.setCoveragePass (coverage);
    });
    ASSERT_GT (cap_base.size (), 50u);
    EXPECT_GT (minimumPairDistance2 (*cap, cap_base), 0.08 * 0.08) << "coverage " << coverage;
  }
}

TEST (PPSSBaseSampler, CoveragePassCoversEveryReferencePointWithinH)
{
  PCL_PPSS_REQUIRE_DATA ();
  for (const char* name : {"bunny.pcd", "fandisk.pcd"})
  {
    PPSSBaseSampler<pcl::PointXYZ> sampler;
    const auto cloud = test::loadCloud (name);
    const auto base = sample (cloud, defaults, &sampler);
    ASSERT_FALSE (base.empty ());
    EXPECT_EQ (uncoveredCount (*cloud, allIndices (*cloud), base, sampler.getUsedGaussianWidth ()), 0u) << name;
    EXPECT_GT (sampler.getStatistics ().coverage_added, 0u) << name;
  }
}

TEST (PPSSBaseSampler, WithoutCoverageCurvedAndSharpPartsAreLeftOpen)
{
  PCL_PPSS_REQUIRE_DATA ();
  // A thin cylinder (radius 0.05, the whole circumference; h = 0.04: the 3h neighbourhood wraps around
  // it) and the sharp-edged fandisk: there the two planes disagree and the paper's rule leaves holes.
  const auto cylinder = toCloud (test::sampleCylinder (0.05, 0.01, M_PI * 0.05, 0.0, 3));
  const auto fandisk = test::loadCloud ("fandisk.pcd");
  for (const auto& cloud : {cylinder, fandisk})
  {
    const double h = cloud == cylinder ? 0.04 : 0.0;
    PPSSBaseSampler<pcl::PointXYZ> open, covered;
    // One h for both (the uniform schedule: the local one's base-scale check would refine the open
    // base set's holes at a finer scale).
    const auto paper = sample (
      cloud,
      [&] (auto& s) {
        s.setGaussianWidth (h);
        s.setCoveragePass (false);
        s.setLevelSchedule (codec::LevelSchedule::Uniform);
      },
      &open);
    const auto full = sample (
      cloud,
      [&] (auto& s) {
        s.setGaussianWidth (h);
        s.setLevelSchedule (codec::LevelSchedule::Uniform);
      },
      &covered);
    const double used_h = open.getUsedGaussianWidth ();
    EXPECT_GT (open.getStatistics ().rejected_deviation, 0u);
    EXPECT_GT (uncoveredCount (*cloud, allIndices (*cloud), paper, used_h), 0u);
    EXPECT_EQ (uncoveredCount (*cloud, allIndices (*cloud), full, used_h), 0u);
    // The coverage pass only adds: the selection pass is the same.
    EXPECT_GT (full.size (), paper.size ());
    EXPECT_TRUE (std::includes (full.begin (), full.end (), paper.begin (), paper.end ()));
    EXPECT_EQ (covered.getStatistics ().coverage_added, full.size () - paper.size ());
  }
}

TEST (PPSSBaseSampler, BaseSetShrinksAsHGrows)
{
  PCL_PPSS_REQUIRE_DATA ();
  const auto bunny = test::loadCloud ("bunny.pcd");
  const double spacing = estimatePointSpacing (*bunny);
  std::vector<std::size_t> counts;
  for (const double factor : {2.0, 3.0, 4.0})
    counts.push_back (sample (bunny, [&] (auto& s) { s.setGaussianWidth (factor * spacing); }).size ());
  EXPECT_GT (counts[0], counts[1]);
  EXPECT_GT (counts[1], counts[2]);
  // A packing of h-discs: the count goes as 1 / h^2, (4/2)^2 = 4 (measured 5364 / 1462 = 3.7).
  EXPECT_GT (counts[0], 3 * counts[2]);
}

TEST (PPSSBaseSampler, ResultDoesNotDependOnTheThreads)
{
  PCL_PPSS_REQUIRE_DATA ();
  const auto bunny = test::loadCloud ("bunny.pcd");
  PPSSBaseSampler<pcl::PointXYZ> one, two;
  const auto a = sample (
    bunny, [] (auto& s) { s.setNumberOfThreads (1); }, &one);
  const auto b = sample (
    bunny, [] (auto& s) { s.setNumberOfThreads (2); }, &two);
  ASSERT_FALSE (a.empty ());
  EXPECT_EQ (a, b);
  EXPECT_EQ (one.getSelectionOrder (), two.getSelectionOrder ());
  const auto& x = one.getStatistics ();
  const auto& y = two.getStatistics ();
  EXPECT_EQ (x.tested, y.tested);
  EXPECT_EQ (x.rejected_deviation, y.rejected_deviation);
  EXPECT_EQ (x.speculative_tests, y.speculative_tests);
  EXPECT_EQ (x.h, y.h);
}

TEST (PPSSBaseSampler, SeedDecidesTheResult)
{
  PCL_PPSS_REQUIRE_DATA ();
  const auto bunny = test::loadCloud ("bunny.pcd");
  const auto a = sample (bunny, [] (auto& s) { s.setSeed (1); });
  const auto b = sample (bunny, [] (auto& s) { s.setSeed (1); });
  const auto c = sample (bunny, [] (auto& s) { s.setSeed (2); });
  ASSERT_FALSE (a.empty ());
  EXPECT_EQ (a, b);
  EXPECT_NE (a, c);
  // Another draw of the same process: about as many points.
  EXPECT_NEAR (static_cast<double> (c.size ()), static_cast<double> (a.size ()),
               0.05 * static_cast<double> (a.size ()));
}

TEST (PPSSBaseSampler, EqualsTheSequentialRuleWhenEveryTestPasses)
{
  // epsilon = 1 accepts every valid pair of planes: the rule is then a greedy packing in visiting
  // order, computed here point by point. The speculative batches must change nothing.
  const auto cap = sphereCap ();
  const double h = 0.08;
  PPSSBaseSampler<pcl::PointXYZ> sampler;
  const auto configure = [&] (auto& s) {
    s.setGaussianWidth (h);
    s.setMaxNormalDeviation (1.0);
    s.setCoveragePass (false);
    s.setNumberOfThreads (2);
  };
  sample (cap, configure, &sampler);
  ASSERT_EQ (sampler.getStatistics ().rejected_degenerate, 0u);
  pcl::Indices expected;
  for (const auto k : seededPermutation (cap->size (), sampler.getSeed ()))
  {
    bool allowed = true;
    for (std::size_t b = 0; b < expected.size () && allowed; ++b)
      allowed = squaredDistance ((*cap)[k], (*cap)[expected[b]]) > h * h;
    if (allowed)
      expected.push_back (static_cast<pcl::index_t> (k));
  }
  EXPECT_EQ (sampler.getSelectionOrder (), expected);
  EXPECT_EQ (sampler.getStatistics ().tested, expected.size ());
  EXPECT_GT (sampler.getStatistics ().speculative_tests, 256u); // several batches
}

TEST (PPSSBaseSampler, IndicesRestrictTheReferenceSet)
{
  PCL_PPSS_REQUIRE_DATA ();
  const auto bunny = test::loadCloud ("bunny.pcd");
  // The half of the bunny with x below its mean, as indices.
  double mean_x = 0.0;
  for (const auto& p : *bunny)
    mean_x += p.x;
  mean_x /= static_cast<double> (bunny->size ());
  auto half = pcl::make_shared<pcl::Indices> ();
  for (std::size_t i = 0; i < bunny->size (); ++i)
    if ((*bunny)[i].x < mean_x)
      half->push_back (static_cast<pcl::index_t> (i));
  PPSSBaseSampler<pcl::PointXYZ> sampler;
  const auto base = sample (
    bunny, [&] (auto& s) { s.setIndices (half); }, &sampler);
  ASSERT_FALSE (base.empty ());
  EXPECT_TRUE (std::includes (half->begin (), half->end (), base.begin (), base.end ()));
  EXPECT_EQ (sampler.getStatistics ().reference_points, half->size ());
  EXPECT_EQ (uncoveredCount (*bunny, *half, base, sampler.getUsedGaussianWidth ()), 0u);

  // The same as sampling a copy of the half: R is all that counts.
  auto copy = pcl::make_shared<Cloud> ();
  pcl::copyPointCloud (*bunny, *half, *copy);
  const auto copy_base = sample (copy, defaults);
  ASSERT_EQ (copy_base.size (), base.size ());
  for (std::size_t i = 0; i < base.size (); ++i)
    ASSERT_EQ ((*half)[copy_base[i]], base[i]);
}

TEST (PPSSBaseSampler, NegativeModeKeepsTheOtherFinitePoints)
{
  auto cloud = sphereCap ();
  const float nan = std::numeric_limits<float>::quiet_NaN ();
  for (const std::size_t at : {3u, 500u, 4000u})
    (*cloud)[at].x = nan;
  cloud->is_dense = false;
  const auto base = sample (cloud, [] (auto& s) { s.setGaussianWidth (0.08); });
  const auto rest = sample (cloud, [] (auto& s) {
    s.setGaussianWidth (0.08);
    s.setNegative (true);
  });
  ASSERT_FALSE (base.empty ());
  EXPECT_TRUE (std::is_sorted (rest.begin (), rest.end ()));
  EXPECT_EQ (base.size () + rest.size (), cloud->size () - 3);
  std::vector<int> seen (cloud->size (), 0);
  for (const auto i : base)
    ++seen[i];
  for (const auto i : rest)
    ++seen[i];
  for (std::size_t i = 0; i < cloud->size (); ++i)
    ASSERT_EQ (seen[i], pcl::isFinite ((*cloud)[i]) ? 1 : 0) << i;
}

TEST (PPSSBaseSampler, KeptPlusRemovedIsTheInput)
{
  auto cloud = sphereCap ();
  (*cloud)[10].y = std::numeric_limits<float>::infinity ();
  cloud->is_dense = false;
  auto some = pcl::make_shared<pcl::Indices> ();
  for (std::size_t i = 0; i < cloud->size (); i += 2)
    some->push_back (static_cast<pcl::index_t> (i));
  for (const bool negative : {false, true})
    for (const bool restricted : {false, true})
    {
      PPSSBaseSampler<pcl::PointXYZ> sampler (true);
      sampler.setInputCloud (cloud);
      sampler.setGaussianWidth (0.08);
      sampler.setNegative (negative);
      if (restricted)
        sampler.setIndices (some);
      pcl::Indices kept;
      sampler.filter (kept);
      const pcl::Indices& removed = *sampler.getRemovedIndices ();
      ASSERT_FALSE (kept.empty ());
      ASSERT_FALSE (removed.empty ());
      std::set<pcl::index_t> all (kept.begin (), kept.end ());
      all.insert (removed.begin (), removed.end ());
      EXPECT_EQ (all.size (), kept.size () + removed.size ()); // disjoint
      const pcl::Indices input = restricted ? *some : allIndices (*cloud);
      EXPECT_EQ (pcl::Indices (all.begin (), all.end ()), input);
      EXPECT_TRUE (std::binary_search (removed.begin (), removed.end (), 10)); // the non-finite point
    }
}

TEST (PPSSBaseSampler, FilteredCloudKeepsEveryField)
{
  const auto samples = test::sampleSphereCap (1.0, 0.02, 0.5, 0.0, 5);
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGBNormal>> ();
  for (std::size_t i = 0; i < samples.size (); ++i)
  {
    pcl::PointXYZRGBNormal p;
    p.getVector3fMap () = samples.positions[i].cast<float> ();
    p.getNormalVector3fMap () = samples.positions[i].cast<float> ();
    p.r = static_cast<std::uint8_t> (i % 251);
    p.g = static_cast<std::uint8_t> (i % 7);
    p.b = 9;
    p.curvature = static_cast<float> (i);
    cloud->push_back (p);
  }
  PPSSBaseSampler<pcl::PointXYZRGBNormal> sampler (true); // removed indices: needed by keep-organized
  sampler.setInputCloud (cloud);
  sampler.setGaussianWidth (0.08);
  pcl::Indices indices;
  sampler.filter (indices);
  pcl::PointCloud<pcl::PointXYZRGBNormal> out;
  sampler.filter (out);
  ASSERT_FALSE (indices.empty ());
  ASSERT_EQ (out.size (), indices.size ());
  for (std::size_t i = 0; i < out.size (); ++i)
  {
    const auto& in = (*cloud)[indices[i]];
    EXPECT_EQ (std::memcmp (&out[i], &in, sizeof (in)), 0) << i;
    EXPECT_EQ (out[i].r, in.r);
    EXPECT_EQ (out[i].normal_z, in.normal_z);
  }

  // Organized output: every point stays, the removed ones become NaN.
  sampler.setKeepOrganized (true);
  sampler.filter (out);
  ASSERT_EQ (out.size (), cloud->size ());
  std::size_t finite = 0;
  for (const auto& p : out)
    finite += pcl::isFinite (p) ? 1 : 0;
  EXPECT_EQ (finite, indices.size ());
}

TEST (PPSSBaseSampler, BadInputKeepsNothing)
{
  const float nan = std::numeric_limits<float>::quiet_NaN ();
  const auto good = sphereCap ();
  auto all_nan = pcl::make_shared<Cloud> ();
  all_nan->resize (100, pcl::PointXYZ (nan, nan, nan));
  auto two = pcl::make_shared<Cloud> (*all_nan);
  (*two)[3] = pcl::PointXYZ (0, 0, 0);
  (*two)[7] = pcl::PointXYZ (1, 0, 0);
  auto five = pcl::make_shared<Cloud> ();
  for (int i = 0; i < 5; ++i)
    five->push_back (pcl::PointXYZ (0.1f * static_cast<float> (i), 0.3f * static_cast<float> (i % 2), 0.0f));

  struct Case
  {
    const char* what;
    Cloud::Ptr cloud;
    double h, epsilon, cutoff;
  };
  const double inf = std::numeric_limits<double>::infinity ();
  const std::vector<Case> cases = {
    {"empty", pcl::make_shared<Cloud> (), 0.08, 0.01, 3.0},
    {"all NaN", all_nan, 0.08, 0.01, 3.0},
    {"two finite points", two, 0.08, 0.01, 3.0},
    {"h < 0", good, -0.08, 0.01, 3.0},
    {"h NaN", good, std::nan (""), 0.01, 3.0},
    {"h infinite", good, inf, 0.01, 3.0},
    {"h not derivable", five, 0.0, 0.01, 3.0},
    {"epsilon < 0", good, 0.08, -0.1, 3.0},
    {"epsilon > 1", good, 0.08, 1.5, 3.0},
    {"epsilon NaN", good, 0.08, std::nan (""), 3.0},
    {"cutoff 1", good, 0.08, 0.01, 1.0},
  };
  for (const auto& c : cases)
    for (const bool negative : {false, true})
    {
      PPSSBaseSampler<pcl::PointXYZ> sampler (true);
      sampler.setInputCloud (c.cloud);
      sampler.setGaussianWidth (c.h);
      sampler.setMaxNormalDeviation (c.epsilon);
      sampler.setCutoff (c.cutoff);
      sampler.setNegative (negative);
      pcl::Indices indices (3, 0);
      sampler.filter (indices);
      EXPECT_TRUE (indices.empty ()) << c.what;
      Cloud out;
      sampler.filter (out);
      EXPECT_TRUE (out.empty ()) << c.what;
      EXPECT_EQ (sampler.getUsedGaussianWidth (), 0.0) << c.what;
      EXPECT_EQ (sampler.getRemovedIndices ()->size (), c.cloud->size ()) << c.what; // nothing kept
      // The same sampler with the setting repaired works: the failure was the input's.
      if (c.cloud == good)
      {
        sampler.setGaussianWidth (0.08);
        sampler.setMaxNormalDeviation (0.01);
        sampler.setCutoff (3.0);
        sampler.filter (indices);
        EXPECT_FALSE (indices.empty ()) << c.what;
      }
    }
}

TEST (PPSSBaseSampler, ProgressIsReportedAndCanCancel)
{
  const auto cap = sphereCap ();
  std::size_t calls = 0, last = 0;
  const auto base = sample (cap, [&] (auto& s) {
    s.setGaussianWidth (0.08);
    s.setProgressCallback ([&] (std::size_t done, std::size_t total) {
      EXPECT_EQ (total, cap->size ());
      EXPECT_GT (done, last);
      last = done;
      ++calls;
      return true;
    });
  });
  EXPECT_FALSE (base.empty ());
  EXPECT_GT (calls, 1u);
  EXPECT_EQ (last, cap->size ());
  const auto cancelled = sample (cap, [&] (auto& s) {
    s.setGaussianWidth (0.08);
    s.setProgressCallback ([] (std::size_t, std::size_t) { return false; });
  });
  EXPECT_TRUE (cancelled.empty ());
}

TEST (PPSSBaseSampler, BunnyBaseSetIsThreeToSixPercent)
{
  PCL_PPSS_REQUIRE_DATA ();
  const auto bunny = test::loadCloud ("bunny.pcd");
  PPSSBaseSampler<pcl::PointXYZ> sampler;
  const auto base = sample (bunny, defaults, &sampler);
  const auto& stats = sampler.getStatistics ();
  const double fraction = static_cast<double> (base.size ()) / static_cast<double> (bunny->size ());
  RecordProperty ("base_fraction", std::to_string (fraction));
  // Measured 4.07% (1410 accepted + 52 added by the coverage pass of 35,947) with the uniform schedule's
  // h = 4 x the mean spacing when this test was written; the local schedule's 3.4 x its spacing keeps more.
  EXPECT_GE (fraction, 0.03);
  EXPECT_LE (fraction, 0.06);
  // The local schedule's derived h: the encoder's, at the base scale its check chose (the bunny is
  // evenly sampled: its reconstruction at scale 1 covers it, as the encoder's does). The spacing is
  // measured on R relative to its box corner, as the encoder measures it: the same to float rounding.
  EXPECT_EQ (sampler.getUsedBaseScale (), 1.0);
  const double width = codec::localBaseWidth (mls::estimateSurfaceSpacing (*bunny), 1.0);
  EXPECT_NEAR (sampler.getUsedGaussianWidth (), width, 1e-6 * width);
  EXPECT_GE (sampler.getBaseScaleCoverage ().point_ratio, codec::least_point_ratio);
  EXPECT_EQ (stats.reference_points, bunny->size ());
  EXPECT_EQ (stats.visited, bunny->size ());
  EXPECT_EQ (stats.tested, stats.accepted + stats.rejected_deviation + stats.rejected_degenerate);
  EXPECT_EQ (base.size (), stats.accepted + stats.coverage_added);
  EXPECT_GT (stats.accepted, 10 * stats.coverage_added); // on a smooth scan the paper's rule does most
  EXPECT_TRUE (std::is_sorted (base.begin (), base.end ()));
}
