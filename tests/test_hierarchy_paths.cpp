// SPDX-License-Identifier: BSD-3-Clause
// One hierarchy for all paths: PPSSBaseSampler + PPSSRefiner (with R as the reference) build by default
// the base set and levels PPSSCodec decodes, up to its quantization; the uniform schedule keeps the
// global halving schedule of before.
#include <pcl_ppss/codec/local_hierarchy.h>
#include <pcl_ppss/point_spacing.h>
#include <pcl_ppss/ppss_base_sampler.h>
#include <pcl_ppss/ppss_codec.h>
#include <pcl_ppss/ppss_refiner.h>
#include <pcl_ppss/refine/base_selection.h>
#include <pcl_ppss/refine/level_schedule.h>
#include <pcl_ppss/refine/refinement.h>

#include <pcl/common/common.h>
#include <pcl/search/kdtree.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using pcl_ppss::PPSSBaseSampler;
using pcl_ppss::PPSSCodec;
using pcl_ppss::PPSSRefiner;
using pcl_ppss::codec::LevelSchedule;

/** \brief A uniform double in [0, 1) from the generator's top 53 bits (the same on every platform). */
double
unit (std::mt19937_64& rng)
{
  return static_cast<double> (rng () >> 11) * 0x1p-53;
}

/** \brief \a n points of a wavy sheet over the unit square, seeded, whose density grows 10x from x = 0
 * to x = 1 (x = log10 (1 + 9 u) has the density 10^x up to a constant): a spacing spread of about
 * sqrt(10) across it, as an unevenly sampled scan. */
Cloud::Ptr
unevenSheet (std::size_t n, std::uint64_t seed)
{
  std::mt19937_64 rng (seed);
  auto cloud = pcl::make_shared<Cloud> ();
  for (std::size_t i = 0; i < n; ++i)
  {
    const double x = 1.0 - std::log10 (1.0 + 9.0 * unit (rng)); // dense at x = 1
    const double y = unit (rng);
    const double z = 0.08 * std::sin (3.0 * x) * std::cos (4.0 * y);
    cloud->push_back (pcl::PointXYZ (static_cast<float> (x), static_cast<float> (y), static_cast<float> (z)));
  }
  return cloud;
}

/** \brief The point counts of each level of \a hierarchy (level 0: the base set). */
std::vector<std::size_t>
levelCounts (const pcl_ppss::refine::Hierarchy& hierarchy)
{
  std::vector<std::size_t> counts;
  for (int k = 0; k < hierarchy.levelCount (); ++k)
    counts.push_back (hierarchy.level_offsets[k + 1] - hierarchy.level_offsets[k]);
  return counts;
}

/** \brief The distance from each point of \a from to its nearest point of \a to, sorted. */
std::vector<double>
nearestDistances (const Cloud& from, const Cloud::Ptr& to)
{
  pcl::search::KdTree<pcl::PointXYZ> tree;
  tree.setInputCloud (to);
  std::vector<double> distances;
  pcl::Indices index (1);
  std::vector<float> d2 (1);
  for (const auto& p : from)
  {
    tree.nearestKSearch (p, 1, index, d2);
    distances.push_back (std::sqrt (static_cast<double> (d2[0])));
  }
  std::sort (distances.begin (), distances.end ());
  return distances;
}

Cloud::Ptr
pointsOf (const pcl_ppss::refine::Hierarchy& hierarchy, std::size_t begin, std::size_t end)
{
  auto cloud = pcl::make_shared<Cloud> ();
  for (std::size_t k = begin; k < end; ++k)
    cloud->push_back (hierarchy.points[k]);
  return cloud;
}

const Cloud::Ptr&
sheet ()
{
  static const Cloud::Ptr cloud = unevenSheet (20000, 29);
  return cloud;
}

} // namespace

TEST (HierarchyPaths, TheClassesBuildTheCodecsHierarchyOnAnUnevenCloud)
{
  const Cloud::Ptr& r = sheet ();
  // The codec at a fine bound: e D is under 2% of R's spacing, where its width of S_R is the narrowest
  // (the classes' unquantized one), and its quantization moves points by at most e D.
  const double e = 1e-6;
  PPSSCodec<pcl::PointXYZ> encoder;
  encoder.setErrorBound (e);
  encoder.setNumberOfThreads (2);
  std::vector<std::uint8_t> stream;
  ASSERT_TRUE (encoder.encode (*r, stream)) << encoder.getErrorMessage ();
  PPSSCodec<pcl::PointXYZ> decoder;
  pcl::PointCloud<pcl::PointNormal> decoded;
  ASSERT_TRUE (decoder.decode (stream.data (), stream.size (), decoded)) << decoder.getErrorMessage ();
  const pcl_ppss::refine::Hierarchy& coded = decoder.getHierarchy ();
  const double bound = decoder.getStatistics ().guaranteed_error;
  const std::vector<std::size_t> theirs = levelCounts (coded);

  // The same base set: R's points at the same base scale, the codec's on its grid (within e D).
  PPSSBaseSampler<pcl::PointXYZ> sampler;
  sampler.setInputCloud (r);
  sampler.setNumberOfThreads (2);
  auto base = pcl::make_shared<Cloud> ();
  sampler.filter (*base);
  ASSERT_FALSE (base->empty ()) << sampler.getErrorMessage ();
  EXPECT_DOUBLE_EQ (encoder.getStatistics ().base_scale, sampler.getUsedBaseScale ());
  ASSERT_EQ (base->size (), theirs[0]);
  pcl::search::KdTree<pcl::PointXYZ> tree;
  tree.setInputCloud (base);
  // The base set in the codec's order (its grid cells' Morton order): each level is built point by
  // point in the order of the one before, so only the same order gives the same points.
  auto ordered = pcl::make_shared<Cloud> ();
  std::vector<bool> taken (base->size (), false);
  pcl::Indices index (1);
  std::vector<float> d2 (1);
  for (std::size_t k = 0; k < theirs[0]; ++k)
  {
    tree.nearestKSearch (coded.points[k], 1, index, d2);
    EXPECT_LE (std::sqrt (d2[0]), bound) << "base point " << k;
    EXPECT_FALSE (taken[static_cast<std::size_t> (index[0])]) << "base point " << k;
    taken[static_cast<std::size_t> (index[0])] = true;
    ordered->push_back ((*base)[static_cast<std::size_t> (index[0])]);
  }
  // The codec orients its normals towards the box's corner (its positions are relative to it).
  pcl::PointXYZ lo, hi;
  pcl::getMinMax3D (*r, lo, hi);
  ordered->sensor_origin_ = Eigen::Vector4f (lo.x, lo.y, lo.z, 0.0f);

  PPSSRefiner<pcl::PointXYZ, pcl::PointNormal> refiner;
  refiner.setInputCloud (ordered);
  refiner.setReferenceCloud (r);
  refiner.setNumberOfThreads (2);
  pcl::PointCloud<pcl::PointNormal> refined;
  refiner.process (refined);
  ASSERT_FALSE (refined.empty ()) << refiner.getErrorMessage ();
  const pcl_ppss::refine::Hierarchy& classes = refiner.getHierarchy ();

  // The same base scale and schedule: the refiner reads the sampler's scale back from its base set.
  EXPECT_DOUBLE_EQ (refiner.getUsedBaseScale (), sampler.getUsedBaseScale ());
  const auto& schedule = refiner.getUsedSchedule ();
  const auto& levels = decoder.getStatistics ().levels;
  ASSERT_EQ (schedule.size (), levels.size ());
  for (std::size_t i = 0; i < schedule.size (); ++i)
  {
    // rho_0 is R's spacing x 3.2 x the scale on both; h_0 twice the base set's spacing (the codec's
    // on its grid, within e D of the sampler's points), so the same to the grid's share of a spacing.
    EXPECT_NEAR (schedule[i].rho, levels[i].rho, 1e-6 * levels[i].rho) << "level " << i + 1;
    EXPECT_NEAR (schedule[i].h, levels[i].h, 1e-3 * levels[i].h) << "level " << i + 1;
  }

  // The same point counts per level, up to quantization: the base grid moves each base point by up to
  // e D and each displacement is rounded by up to e D, so a candidate within e D of a decision's
  // threshold (rho from an accepted one, the hull's edge, the target's keep share) can fall the
  // other way; those are a small share of a level (measured: at most 0.16% when this test was
  // written), 1% is allowed.
  const std::vector<std::size_t> ours = levelCounts (classes);
  ASSERT_EQ (ours.size (), theirs.size ());
  for (std::size_t k = 0; k < ours.size (); ++k)
  {
    const double relative = std::abs (static_cast<double> (ours[k]) - static_cast<double> (theirs[k])) /
                            static_cast<double> (std::max<std::size_t> (theirs[k], 1));
    RecordProperty ("level" + std::to_string (k) + "_points",
                    std::to_string (ours[k]) + "/" + std::to_string (theirs[k]));
    EXPECT_LE (relative, 0.01) << "level " << k << ": " << ours[k] << " against " << theirs[k];
  }

  // Positions within the bound: each level's points where the codec's are, to the quantization of
  // the base set and of the displacements (a point is placed from its parent's plane, itself within
  // about e D, then displaced to within e D of S_R), except near the few decisions that fell the
  // other way (measured: median 0.58-0.75 e D, and 96-100% of each level within 2 e D).
  for (std::size_t k = 1; k < ours.size (); ++k)
  {
    const auto distances =
      nearestDistances (*pointsOf (classes, classes.level_offsets[k], classes.level_offsets[k + 1]),
                        pointsOf (coded, coded.level_offsets[k], coded.level_offsets[k + 1]));
    const double median = distances[distances.size () / 2];
    const double within =
      static_cast<double> (std::upper_bound (distances.begin (), distances.end (), 2.0 * bound) - distances.begin ()) /
      static_cast<double> (distances.size ());
    RecordProperty ("level" + std::to_string (k) + "_within_2eD", std::to_string (within));
    EXPECT_LE (median, bound) << "level " << k;
    EXPECT_GE (within, 0.9) << "level " << k;
  }

  // The last level ends at R's density: 95-115% of R's points, on both paths.
  for (const auto* h : {&classes, &coded})
  {
    const double ratio = static_cast<double> (h->points.size ()) / static_cast<double> (r->size ());
    EXPECT_GE (ratio, 0.95);
    EXPECT_LE (ratio, 1.15);
  }
}

TEST (HierarchyPaths, TheClassesDefaultsEndAtTheInputsDensityForAnyThreadCount)
{
  // ppss_base then ppss_refine -reference IN: the sampler's output in index order, every default.
  const Cloud::Ptr& r = sheet ();
  std::vector<Cloud> outputs;
  for (const unsigned int threads : {1u, 2u})
  {
    PPSSBaseSampler<pcl::PointXYZ> sampler;
    sampler.setInputCloud (r);
    sampler.setNumberOfThreads (threads);
    auto base = pcl::make_shared<Cloud> ();
    sampler.filter (*base);
    ASSERT_FALSE (base->empty ()) << sampler.getErrorMessage ();
    EXPECT_GE (sampler.getBaseScaleCoverage ().point_ratio, pcl_ppss::codec::least_point_ratio);
    PPSSRefiner<pcl::PointXYZ, pcl::PointXYZ> refiner;
    refiner.setInputCloud (base);
    refiner.setReferenceCloud (r);
    refiner.setNumberOfThreads (threads);
    outputs.emplace_back ();
    refiner.process (outputs.back ());
    ASSERT_FALSE (outputs.back ().empty ()) << refiner.getErrorMessage ();
    const double ratio = static_cast<double> (outputs.back ().size ()) / static_cast<double> (r->size ());
    EXPECT_GE (ratio, 0.95);
    EXPECT_LE (ratio, 1.15);
    // The sampler's check measured the refinement of this very base set (in index order, as the
    // encoder's check refines its own): the refiner's count is the one it saw, to the normals'
    // orientation hints (the check's face R's box corner as the encoder's do, the refiner's the
    // sensor origin), which tip a few candidates (measured: 4 of 20,000 points).
    EXPECT_NEAR (ratio, sampler.getBaseScaleCoverage ().point_ratio, 1e-3);
  }
  ASSERT_EQ (outputs[0].size (), outputs[1].size ());
  for (std::size_t k = 0; k < outputs[0].size (); ++k)
    ASSERT_EQ (outputs[0][k].getVector3fMap (), outputs[1][k].getVector3fMap ()) << k;
}

TEST (HierarchyPaths, TheUniformScheduleIsTheGlobalHalvingOfBefore)
{
  const Cloud::Ptr& r = sheet ();
  // The sampler: one sampling at 4 x R's mean spacing, as refine::selectBaseSet derives it alone.
  PPSSBaseSampler<pcl::PointXYZ> sampler;
  sampler.setInputCloud (r);
  sampler.setLevelSchedule (LevelSchedule::Uniform);
  pcl::Indices kept;
  sampler.filter (kept);
  pcl_ppss::refine::BaseSelectionOptions plain;
  std::vector<std::size_t> selection;
  pcl_ppss::refine::BaseSelectionStatistics statistics;
  std::string error;
  ASSERT_EQ (pcl_ppss::refine::selectBaseSet (r, plain, selection, statistics, error),
             pcl_ppss::refine::BaseSelectionStatus::Ok);
  std::sort (selection.begin (), selection.end ());
  ASSERT_EQ (kept.size (), selection.size ());
  for (std::size_t k = 0; k < kept.size (); ++k)
    EXPECT_EQ (static_cast<std::size_t> (kept[k]), selection[k]);
  EXPECT_DOUBLE_EQ (sampler.getUsedGaussianWidth (),
                    pcl_ppss::default_base_h_over_spacing * pcl_ppss::estimatePointSpacing (*r));
  EXPECT_EQ (sampler.getUsedBaseScale (), 1.0);

  // The refiner: three levels halving from h_0 = 2 x the base set's spacing and rho_0 = h_0 / 4, the
  // whole hierarchy that of the refinement core's defaults, bit for bit.
  auto base = pcl::make_shared<Cloud> ();
  for (const auto index : kept)
    base->push_back ((*r)[index]);
  PPSSRefiner<pcl::PointXYZ, pcl::PointXYZ> refiner;
  refiner.setInputCloud (base);
  refiner.setReferenceCloud (r);
  refiner.setLevelSchedule (LevelSchedule::Uniform);
  Cloud refined;
  refiner.process (refined);
  ASSERT_FALSE (refined.empty ()) << refiner.getErrorMessage ();
  const double h0 = pcl_ppss::mls::default_h_over_spacing * pcl_ppss::estimatePointSpacing (*base);
  const auto expected = pcl_ppss::refine::halvingSchedule (3, 0.25 * h0, h0);
  const auto& used = refiner.getUsedSchedule ();
  ASSERT_EQ (used.size (), expected.size ());
  for (std::size_t i = 0; i < used.size (); ++i)
  {
    EXPECT_DOUBLE_EQ (used[i].rho, expected[i].rho);
    EXPECT_DOUBLE_EQ (used[i].h, expected[i].h);
  }
  EXPECT_EQ (refiner.getUsedBaseScale (), 0.0);
  pcl_ppss::refine::RefinementSettings defaults;
  pcl_ppss::refine::RefinementRun run;
  pcl_ppss::refine::Hierarchy core;
  std::vector<Eigen::Vector3f> hints; // towards the sensor origin, as the refiner orients
  for (const auto& p : *base)
    hints.push_back (-p.getVector3fMap ());
  ASSERT_TRUE (pcl_ppss::refine::refineBaseSet (base, hints, r, defaults, run, core, error)) << error;
  const auto& classes = refiner.getHierarchy ();
  ASSERT_EQ (classes.points.size (), core.points.size ());
  EXPECT_EQ (classes.level_offsets, core.level_offsets);
  for (std::size_t k = 0; k < core.points.size (); ++k)
    ASSERT_EQ (classes.points[k].getVector3fMap (), core.points[k].getVector3fMap ()) << k;
  // On this uneven cloud the global schedule overshoots R's density where R is sparse.
  EXPECT_GT (static_cast<double> (classes.points.size ()), 1.15 * static_cast<double> (r->size ()));
}

TEST (HierarchyPaths, TheBaseScaleIsReadBackFromTheBaseSet)
{
  const Cloud::Ptr& r = sheet ();
  const double spacing = pcl_ppss::mls::estimateSurfaceSpacing (*r);
  double scale = 1.0;
  for (int step = 0; step <= pcl_ppss::codec::max_base_scale_steps; ++step, scale *= std::exp2 (-1.0 / 3.0))
  {
    pcl_ppss::refine::BaseSelectionOptions options;
    options.h = pcl_ppss::codec::localBaseWidth (spacing, scale);
    std::vector<std::size_t> selection;
    pcl_ppss::refine::BaseSelectionStatistics statistics;
    std::string error;
    ASSERT_EQ (pcl_ppss::refine::selectBaseSet (r, options, selection, statistics, error),
               pcl_ppss::refine::BaseSelectionStatus::Ok);
    Cloud base;
    for (const auto index : selection)
      base.push_back ((*r)[index]);
    EXPECT_EQ (pcl_ppss::codec::baseScaleOfBaseSet (base, spacing), scale) << "step " << step;
  }
  // A set packed tighter than the finest scale's width (R itself) is taken at scale 1.
  EXPECT_EQ (pcl_ppss::codec::baseScaleOfBaseSet (*r, spacing), 1.0);
}

TEST (HierarchyPaths, TheLocalScheduleRefusesWhatItCannotDerive)
{
  auto tiny = pcl::make_shared<Cloud> ();
  for (int i = 0; i < 10; ++i)
    tiny->push_back (pcl::PointXYZ (0.1f * static_cast<float> (i), 0.05f * static_cast<float> (i % 3), 0.0f));
  PPSSBaseSampler<pcl::PointXYZ> sampler;
  sampler.setInputCloud (tiny);
  Cloud base;
  sampler.filter (base);
  EXPECT_TRUE (base.empty ());
  EXPECT_NE (sampler.getErrorMessage ().find ("16 finite points"), std::string::npos) << sampler.getErrorMessage ();
  PPSSRefiner<pcl::PointXYZ, pcl::PointXYZ> refiner;
  refiner.setInputCloud (tiny);
  refiner.setReferenceCloud (tiny);
  Cloud refined;
  refiner.process (refined);
  EXPECT_TRUE (refined.empty ());
  EXPECT_NE (refiner.getErrorMessage ().find ("16 finite points"), std::string::npos) << refiner.getErrorMessage ();
  refiner.setNumberOfLevels (-2);
  refiner.setReferenceCloud (sheet ());
  refiner.setInputCloud (sheet ());
  refiner.process (refined);
  EXPECT_TRUE (refined.empty ());
  EXPECT_NE (refiner.getErrorMessage ().find ("-1 (derived)"), std::string::npos) << refiner.getErrorMessage ();
}
