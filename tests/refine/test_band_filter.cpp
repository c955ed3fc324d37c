// SPDX-License-Identifier: BSD-3-Clause
// The band filter: unit level gains change nothing, zero gains are the reference-free upsampler,
// gain 2 sharpens the bunny and gain 0 on its fine levels smooths it, the result does not depend on
// the thread count, and bad gains or hierarchies are refused.
#include "test_data.h"

#include <pcl_ppss/point_spacing.h>
#include <pcl_ppss/ppss_base_sampler.h>
#include <pcl_ppss/ppss_refiner.h>
#include <pcl_ppss/refine/band_filter.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

using namespace pcl_ppss;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Output = pcl::PointCloud<pcl::PointNormal>;

namespace {

struct Bunny
{
  Cloud::Ptr reference = pcl::make_shared<Cloud> ();
  Cloud::Ptr base = pcl::make_shared<Cloud> ();
  double spacing = 0.0;
};

const Bunny&
bunny ()
{
  static const Bunny model = [] {
    Bunny b;
    b.reference = test::loadCloud ("bunny.pcd");
    b.spacing = estimatePointSpacing (*b.reference);
    PPSSBaseSampler<pcl::PointXYZ> sampler;
    sampler.setInputCloud (b.reference);
    sampler.setGaussianWidth (3.25 * b.spacing);
    sampler.filter (*b.base);
    return b;
  }();
  return model;
}

/** The bench's refiner on the bunny's base set; \a with_reference false: the upsampler. */
PPSSRefiner<pcl::PointXYZ, pcl::PointNormal>
bunnyRefiner (bool with_reference, const std::vector<double>& gains, unsigned int threads = 0)
{
  PPSSRefiner<pcl::PointXYZ, pcl::PointNormal> refiner;
  refiner.setInputCloud (bunny ().base);
  if (with_reference)
    refiner.setReferenceCloud (bunny ().reference);
  refiner.setNumberOfLevels (3);
  refiner.setSamplingInterval (3.2 * bunny ().spacing);
  refiner.setLevelGains (gains);
  refiner.setCurvatureField (CurvatureField::MeanCurvature);
  refiner.setNumberOfThreads (threads);
  return refiner;
}

bool
sameBits (const Output& a, const Output& b)
{
  return a.size () == b.size () && std::memcmp (a.data (), b.data (), a.size () * sizeof (pcl::PointNormal)) == 0;
}

/** Mean |H| of the output's levels 2..L (the fine bands). */
double
fineMeanAbsCurvature (const Output& out, const refine::Hierarchy& h)
{
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = h.level_offsets[2]; i < out.size (); ++i, ++n)
    sum += std::abs (out[i].curvature);
  return n > 0 ? sum / static_cast<double> (n) : 0.0;
}

} // namespace

TEST (BandFilter, UnitGainsGiveThePlainResultBitForBit)
{
  PCL_PPSS_REQUIRE_DATA ();
  Output plain, unit, extra;
  auto a = bunnyRefiner (true, {});
  a.process (plain);
  auto b = bunnyRefiner (true, {1.0, 1.0, 1.0});
  b.process (unit);
  auto c = bunnyRefiner (true, {1.0, 1.0, 1.0, 1.0, 1.0}); // entries beyond the levels are ignored
  c.process (extra);
  ASSERT_GT (plain.size (), bunny ().base->size ());
  EXPECT_TRUE (sameBits (plain, unit));
  EXPECT_TRUE (sameBits (plain, extra));
  EXPECT_EQ (a.getHierarchy ().displacements, b.getHierarchy ().displacements);
}

TEST (BandFilter, ZeroGainsGiveTheReferenceFreeUpsamplingOfTheBaseSet)
{
  PCL_PPSS_REQUIRE_DATA ();
  Output zero, upsampled, plain;
  // The uniform schedule: the reference-free upsampling is uniform, while the local schedule's levels
  // follow R's spacing map whatever the gains.
  auto a = bunnyRefiner (true, {0.0, 0.0, 0.0});
  a.setLevelSchedule (codec::LevelSchedule::Uniform);
  a.process (zero);
  auto b = bunnyRefiner (false, {});
  b.process (upsampled);
  auto c = bunnyRefiner (true, {});
  c.setLevelSchedule (codec::LevelSchedule::Uniform);
  c.process (plain);
  ASSERT_GT (upsampled.size (), bunny ().base->size ());
  EXPECT_TRUE (sameBits (zero, upsampled));
  EXPECT_FALSE (sameBits (zero, plain)); // the displacements did matter
  EXPECT_EQ (a.getHierarchy ().level_offsets, b.getHierarchy ().level_offsets);
  // The refiner skips the reference for all-zero gains; the filter itself, on the plain hierarchy,
  // rebuilds the same upsampling.
  refine::BandFilterOptions options;
  options.gains = {0.0, 0.0, 0.0};
  options.final_width = c.getUsedFinalGaussianWidth ();
  options.curvature_field = CurvatureField::MeanCurvature;
  refine::Hierarchy filtered;
  std::string error;
  ASSERT_TRUE (refine::filterHierarchy (c.getHierarchy (), options, filtered, error)) << error;
  const refine::Hierarchy& up = b.getHierarchy ();
  ASSERT_EQ (filtered.points.size (), up.points.size ());
  EXPECT_EQ (std::memcmp (filtered.points.data (), up.points.data (), up.points.size () * sizeof (pcl::PointXYZ)), 0);
  EXPECT_EQ (std::memcmp (filtered.normals.data (), up.normals.data (), up.normals.size () * sizeof (Eigen::Vector3f)),
             0);
  EXPECT_EQ (filtered.curvatures, up.curvatures);
}

TEST (BandFilter, ZeroGainOnTheFinestLevelsKeepsTheCoarseOnesAndSmooths)
{
  PCL_PPSS_REQUIRE_DATA ();
  Output plain, smoothed;
  auto a = bunnyRefiner (true, {});
  a.process (plain);
  auto b = bunnyRefiner (true, {1.0, 0.0, 0.0});
  b.process (smoothed);
  const auto& hp = a.getHierarchy ();
  const auto& hs = b.getHierarchy ();
  // P_0 and P_1 untouched, bit for bit.
  ASSERT_EQ (hs.level_offsets[2], hp.level_offsets[2]);
  for (std::size_t i = 0; i < hp.level_offsets[2]; ++i)
    ASSERT_EQ (std::memcmp (&hs.points[i], &hp.points[i], sizeof (pcl::PointXYZ)), 0) << i;
  // The fine levels exist (rebuilt by upsampling) and their displacements are 0.
  ASSERT_EQ (hs.levelCount (), 4);
  EXPECT_GT (hs.points.size (), 2 * hs.level_offsets[2]);
  for (std::size_t i = hs.level_offsets[2]; i < hs.points.size (); ++i)
    ASSERT_EQ (hs.displacements[i], 0.0);
  // Removing the fine bands lowers the fine levels' curvature.
  EXPECT_LT (fineMeanAbsCurvature (smoothed, hs), 0.9 * fineMeanAbsCurvature (plain, hp));
}

TEST (BandFilter, GainTwoRaisesTheFineLevelsMeanCurvatureOnTheBunny)
{
  PCL_PPSS_REQUIRE_DATA ();
  Output plain, enhanced;
  auto a = bunnyRefiner (true, {});
  a.process (plain);
  auto b = bunnyRefiner (true, {1.0, 2.0, 2.0});
  b.process (enhanced);
  const auto& hp = a.getHierarchy ();
  const auto& he = b.getHierarchy ();
  // Same structure: the filter moves points, it does not add or drop any.
  ASSERT_EQ (he.level_offsets, hp.level_offsets);
  EXPECT_EQ (he.parents, hp.parents);
  for (std::size_t i = hp.level_offsets[2]; i < hp.points.size (); ++i)
    ASSERT_EQ (he.displacements[i], 2.0 * hp.displacements[i]);
  const double before = fineMeanAbsCurvature (plain, hp), after = fineMeanAbsCurvature (enhanced, he);
  std::cout << "fine levels' mean |H|: plain " << before << ", gains 1,2,2 " << after << std::endl;
  EXPECT_GT (after, 1.15 * before);
  // Level 1 (gain 1, no filtered ancestor) stays where it was.
  for (std::size_t i = 0; i < hp.level_offsets[2]; ++i)
    ASSERT_EQ (std::memcmp (&he.points[i], &hp.points[i], sizeof (pcl::PointXYZ)), 0) << i;
}

TEST (BandFilter, ResultDoesNotDependOnTheThreadCount)
{
  PCL_PPSS_REQUIRE_DATA ();
  Output one, two;
  auto a = bunnyRefiner (true, {1.5, 2.0, 0.0}, 1);
  a.process (one);
  auto b = bunnyRefiner (true, {1.5, 2.0, 0.0}, 2);
  b.process (two);
  ASSERT_FALSE (one.empty ());
  EXPECT_TRUE (sameBits (one, two));
}

TEST (BandFilter, ReportsMonotoneProgressInTheUnitIntervalAndCancels)
{
  PCL_PPSS_REQUIRE_DATA ();
  Output plain;
  auto refiner = bunnyRefiner (true, {});
  refiner.process (plain);
  // Two filtered steps and the final geometry; one filtered step and the rebuilt zero bands.
  for (const std::vector<double>& gains : {std::vector<double>{1.0, 0.5, 2.0}, std::vector<double>{0.5, 0.0, 0.0}})
  {
    refine::BandFilterOptions options;
    options.gains = gains;
    options.final_width = refiner.getUsedFinalGaussianWidth ();
    std::vector<std::pair<std::size_t, std::size_t>> reports;
    options.progress = [&reports] (std::size_t done, std::size_t total) {
      reports.emplace_back (done, total);
      return true;
    };
    refine::Hierarchy filtered;
    std::string error;
    ASSERT_TRUE (refine::filterHierarchy (refiner.getHierarchy (), options, filtered, error)) << error;
    ASSERT_FALSE (reports.empty ());
    double last = 0.0;
    for (const auto& [done, total] : reports)
    {
      ASSERT_EQ (total, reports.front ().second) << "gain " << gains[1];
      const double fraction = static_cast<double> (done) / static_cast<double> (total);
      EXPECT_GE (fraction, last) << "gain " << gains[1];
      EXPECT_LE (fraction, 1.0) << "gain " << gains[1];
      last = fraction;
    }
    EXPECT_EQ (last, 1.0) << "gain " << gains[1];
    // false from the callback cancels.
    options.progress = [] (std::size_t, std::size_t) { return false; };
    EXPECT_FALSE (refine::filterHierarchy (refiner.getHierarchy (), options, filtered, error));
    EXPECT_EQ (error, "cancelled") << "gain " << gains[1];
  }
}

TEST (BandFilter, RefusesBadGainsAndMalformedHierarchies)
{
  PCL_PPSS_REQUIRE_DATA ();
  auto a = bunnyRefiner (true, {});
  Output plain;
  a.process (plain);
  const refine::Hierarchy& h = a.getHierarchy ();
  refine::Hierarchy out;
  std::string error;
  refine::BandFilterOptions options;
  options.gains = {1.0, std::numeric_limits<double>::quiet_NaN ()};
  EXPECT_FALSE (refine::filterHierarchy (h, options, out, error));
  EXPECT_NE (error.find ("finite"), std::string::npos) << error;
  options.gains = {2.0};
  refine::Hierarchy broken = h;
  broken.parents.back () = static_cast<pcl::index_t> (broken.points.size ()); // a parent after its child
  EXPECT_FALSE (refine::filterHierarchy (broken, options, out, error));
  EXPECT_NE (error.find ("parent"), std::string::npos) << error;
  broken = h;
  broken.insertion_normals.pop_back ();
  EXPECT_FALSE (refine::filterHierarchy (broken, options, out, error));
  EXPECT_FALSE (refine::filterHierarchy (refine::Hierarchy (), options, out, error));
  EXPECT_TRUE (out.points.empty ());
  // Through the refiner: a clear message and no output.
  auto bad = bunnyRefiner (true, {std::numeric_limits<double>::infinity ()});
  Output nothing;
  bad.process (nothing);
  EXPECT_TRUE (nothing.empty ());
  EXPECT_NE (bad.getErrorMessage ().find ("finite"), std::string::npos) << bad.getErrorMessage ();
}
