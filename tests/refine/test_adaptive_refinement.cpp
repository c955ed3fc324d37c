// SPDX-License-Identifier: BSD-3-Clause
// Adaptive refinement on a plane: a view-dependent target gives dense points near the eye and none
// added far from it, with no seam (neighbouring regions within a factor 2 of spacing); an ungraded box
// does make a seam that the same measure sees; empty and everywhere-zero targets give uniform levels,
// an infinite one adds nothing; the built-in targets' values.
#include <pcl_ppss/eval/spacing_field.h>
#include <pcl_ppss/ppss_refiner.h>
#include <pcl_ppss/refine/adaptive_refinement.h>
#include <pcl_ppss/refine/hierarchy_builder.h>
#include <pcl_ppss/refine/target_spacing.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

using namespace pcl_ppss;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

/** One uniform level over a jittered grid of spacing 0.04 on [-1, 1]^2 (z = 0): P_1 spacing 0.02. */
const refine::Hierarchy&
planeHierarchy ()
{
  static const refine::Hierarchy hierarchy = [] {
    std::mt19937_64 rng (7);
    std::uniform_real_distribution<double> jitter (-0.008, 0.008);
    auto base = pcl::make_shared<Cloud> ();
    for (int j = 0; j <= 50; ++j)
      for (int i = 0; i <= 50; ++i)
        base->push_back (pcl::PointXYZ (static_cast<float> (-1.0 + 0.04 * i + jitter (rng)),
                                        static_cast<float> (-1.0 + 0.04 * j + jitter (rng)), 0.0f));
    PPSSRefiner<pcl::PointXYZ, pcl::PointXYZ> refiner;
    refiner.setInputCloud (base);
    refiner.setNumberOfLevels (1);
    refiner.setGaussianWidth (0.08);
    refiner.setSamplingInterval (0.02);
    Cloud out;
    refiner.process (out);
    EXPECT_GT (out.size (), 2 * base->size ()) << refiner.getErrorMessage ();
    return refiner.getHierarchy ();
  }();
  return hierarchy;
}

refine::Hierarchy
refinePlane (const refine::TargetSpacing& target, int levels = 2, unsigned int threads = 0, std::size_t max_points = 0)
{
  refine::AdaptiveOptions options;
  options.levels = levels;
  options.target_spacing = target;
  options.max_points = max_points;
  options.final_width = 0.02;
  options.threads = threads;
  refine::Hierarchy out;
  std::string error;
  EXPECT_TRUE (refine::refineAdaptively (planeHierarchy (), options, out, error)) << error;
  return out;
}

bool
samePoints (const refine::Hierarchy& a, const refine::Hierarchy& b)
{
  return a.points.size () == b.points.size () &&
         std::memcmp (a.points.data (), b.points.data (), a.points.size () * sizeof (pcl::PointXYZ)) == 0;
}

} // namespace

TEST (AdaptiveRefinement, ViewDependentTargetIsDenseNearTheEyeWithoutSeams)
{
  const Eigen::Vector3d eye (-1.0, -1.0, 0.3);
  // 0.012 rad: 0.004 at the near corner (two more levels, spacing 0.005), 0.034 at the far one (none).
  const refine::Hierarchy out = refinePlane (refine::viewDistanceSpacing (eye, 0.012));
  const refine::Hierarchy& in = planeHierarchy ();
  ASSERT_EQ (out.levelCount (), in.levelCount () + 2);
  EXPECT_GT (out.points.size (), in.points.size ());
  // Points, levels and parents of the input are kept.
  EXPECT_EQ (std::memcmp (out.points.data (), in.points.data (), in.points.size () * sizeof (pcl::PointXYZ)), 0);
  const eval::SpacingField field = eval::measureSpacingField (out.points, 0.1);
  const double ratio = eval::nearFarDensityRatio (field, eye);
  std::cout << "near/far density " << ratio << ", largest neighbour spacing ratio " << field.max_neighbour_ratio
            << " at " << field.worst_place.transpose () << ", points " << in.points.size () << " -> "
            << out.points.size () << std::endl;
  EXPECT_GE (ratio, 3.0);
  EXPECT_LE (field.max_neighbour_ratio, 2.0);
  // Nothing was added far from the eye: every new point is where the target asked for it.
  for (std::size_t i = in.points.size (); i < out.points.size (); ++i)
  {
    const Eigen::Vector3d x (out.points[i].x, out.points[i].y, out.points[i].z);
    ASSERT_LT (0.012 * (x - eye).norm (), 2.0 * 0.01) << i;
  }
  // Same points for any thread count.
  EXPECT_TRUE (samePoints (out, refinePlane (refine::viewDistanceSpacing (eye, 0.012), 2, 1)));
}

TEST (AdaptiveRefinement, AnUngradedBoxMakesASeamTheMeasureSees)
{
  const Eigen::Vector3d lo (-0.3, -0.3, -1.0), hi (0.3, 0.3, 1.0);
  const refine::Hierarchy hard = refinePlane (refine::boxSpacing (lo, hi, 0.004, 0.0));
  const refine::Hierarchy graded = refinePlane (refine::boxSpacing (lo, hi, 0.004, 0.0125));
  const double hard_ratio = eval::measureSpacingField (hard.points, 0.1).max_neighbour_ratio;
  const double graded_ratio = eval::measureSpacingField (graded.points, 0.1).max_neighbour_ratio;
  std::cout << "box seam: ungraded " << hard_ratio << ", graded " << graded_ratio << std::endl;
  EXPECT_GT (hard_ratio, 2.5);
  EXPECT_LE (graded_ratio, 2.0);
  // Without grading nothing is added outside the box.
  for (std::size_t i = planeHierarchy ().points.size (); i < hard.points.size (); ++i)
  {
    ASSERT_LE (std::abs (hard.points[i].x), 0.3f);
    ASSERT_LE (std::abs (hard.points[i].y), 0.3f);
  }
}

TEST (AdaptiveRefinement, EmptyOrZeroTargetsAreUniformAndAnInfiniteOneAddsNothing)
{
  const refine::Hierarchy uniform = refinePlane ({});
  const refine::Hierarchy zero = refinePlane ([] (const refine::SpacingQuery&) { return 0.0; });
  EXPECT_TRUE (samePoints (uniform, zero));
  EXPECT_GT (uniform.points.size (), 10 * planeHierarchy ().points.size ());
  const refine::Hierarchy none =
    refinePlane ([] (const refine::SpacingQuery&) { return std::numeric_limits<double>::infinity (); });
  EXPECT_EQ (none.points.size (), planeHierarchy ().points.size ());
  ASSERT_EQ (none.statistics.size (), planeHierarchy ().statistics.size () + 2);
  EXPECT_GT (none.statistics.back ().rejected_density, 0u);
  EXPECT_EQ (none.statistics.back ().inserted, 0u);
}

TEST (AdaptiveRefinement, APointBudgetKeepsThePointsTheTargetWantsMost)
{
  const Eigen::Vector3d eye (-1.0, -1.0, 0.3);
  const auto target = refine::viewDistanceSpacing (eye, 0.012);
  const refine::Hierarchy free = refinePlane (target);
  const std::size_t given = planeHierarchy ().points.size ();
  // A budget the refinement stays under changes nothing.
  EXPECT_TRUE (samePoints (free, refinePlane (target, 2, 0, 10 * free.points.size ())));
  // A third of what the first adaptive level would add: never more. Levels fill coarse to fine, so
  // the first adaptive level takes the budget, and of its candidates it keeps those nearest the eye.
  const int first = planeHierarchy ().levelCount (); // the first adaptive level
  const std::size_t budget = given + (free.level_offsets[first + 1] - free.level_offsets[first]) / 3;
  const refine::Hierarchy cut = refinePlane (target, 2, 0, budget);
  EXPECT_LE (cut.points.size (), budget);
  EXPECT_GE (cut.points.size (), budget - budget / 100);
  const auto mean_distance = [&] (const refine::Hierarchy& h, int level) {
    double sum = 0.0;
    const std::size_t begin = h.level_offsets[static_cast<std::size_t> (level)];
    const std::size_t end = h.level_offsets[static_cast<std::size_t> (level) + 1];
    for (std::size_t i = begin; i < end; ++i)
      sum += (Eigen::Vector3d (h.points[i].x, h.points[i].y, h.points[i].z) - eye).norm ();
    return sum / static_cast<double> (std::max<std::size_t> (1, end - begin));
  };
  std::cout << "first adaptive level: " << (free.level_offsets[first + 1] - free.level_offsets[first])
            << " points at mean " << mean_distance (free, first) << " from the eye without a budget, "
            << (cut.level_offsets[first + 1] - cut.level_offsets[first]) << " at " << mean_distance (cut, first)
            << " with a third of it" << std::endl;
  EXPECT_LT (mean_distance (cut, first), 0.75 * mean_distance (free, first));
  EXPECT_EQ (cut.level_offsets[first + 2], cut.level_offsets[first + 1]); // nothing left for the next one
  std::size_t dropped = 0;
  for (const auto& step : cut.statistics)
    dropped += step.rejected_budget;
  EXPECT_GT (dropped, 0u);
  // The cut is dithered like a finer target: still no seam.
  EXPECT_LE (eval::measureSpacingField (cut.points, 0.1).max_neighbour_ratio, 2.0);
  // Without a target a budget thins uniformly.
  const refine::Hierarchy thin = refinePlane ({}, 1, 0, 2 * given);
  EXPECT_LE (thin.points.size (), 2 * given);
  EXPECT_LT (eval::nearFarDensityRatio (eval::measureSpacingField (thin.points, 0.1), eye), 1.5);
  // Not with a displacement hook (a decoder could not tell which points were dropped).
  refine::BuildOptions options;
  options.schedule = {{0.01, 0.04}};
  options.max_points = 1;
  options.displacement_hook = [] (const refine::InsertionContext&, double delta) { return delta; };
  refine::Hierarchy out;
  std::string error;
  auto cloud = pcl::make_shared<Cloud> (planeHierarchy ().points);
  EXPECT_FALSE (refine::buildHierarchy (cloud, planeHierarchy ().normals, nullptr, options, out, error));
  EXPECT_NE (error.find ("budget"), std::string::npos) << error;
}

TEST (AdaptiveRefinement, BuiltInTargetsAndBadOptions)
{
  refine::SpacingQuery q;
  q.position = {3.0, 4.0, 0.0};
  EXPECT_DOUBLE_EQ (refine::viewDistanceSpacing (Eigen::Vector3d::Zero (), 0.01) (q), 0.05);
  EXPECT_DOUBLE_EQ (refine::viewDistanceSpacing (Eigen::Vector3d::Zero (), 0.01, 0.2) (q), 0.2);
  q.mean_curvature = -2.0;
  EXPECT_DOUBLE_EQ (refine::curvatureSpacing (0.3, 0.5) (q), 0.15);
  const auto box = refine::boxSpacing ({0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}, 0.1, 0.5);
  q.position = {0.5, 0.5, 0.5};
  EXPECT_DOUBLE_EQ (box (q), 0.1);
  q.position = {3.0, 0.5, 0.5};
  EXPECT_DOUBLE_EQ (box (q), 0.1 + 0.5 * 2.0);
  EXPECT_TRUE (std::isinf (refine::boxSpacing ({0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}, 0.1, 0.0) (q)));
  // Below rho always, above 2 rho never, in between for a share 1 - log2(target / rho) of the dithers.
  EXPECT_TRUE (refine::refinesAt (0.099, 0.1, 0.0));
  EXPECT_FALSE (refine::refinesAt (0.2, 0.1, 0.999999));
  EXPECT_TRUE (refine::refinesAt (0.14, 0.1, 0.5));
  EXPECT_FALSE (refine::refinesAt (0.15, 0.1, 0.5));
  std::size_t taken = 0, n = 20000;
  for (std::size_t i = 0; i < n; ++i)
  {
    const Eigen::Vector3d x (0.37 * static_cast<double> (i % 200), 0.41 * static_cast<double> (i / 200), 0.0);
    const double u = refine::candidateDither (x, 0.1);
    ASSERT_GE (u, 0.0);
    ASSERT_LT (u, 1.0);
    ASSERT_EQ (u, refine::candidateDither (x, 0.1));
    taken += refine::refinesAt (0.1 * std::exp2 (0.25), 0.1, u) ? 1 : 0;
  }
  EXPECT_NEAR (static_cast<double> (taken) / static_cast<double> (n), 0.75, 0.02);

  refine::AdaptiveOptions options;
  refine::Hierarchy out;
  std::string error;
  options.levels = -1;
  EXPECT_FALSE (refine::refineAdaptively (planeHierarchy (), options, out, error));
  options.levels = 1;
  EXPECT_FALSE (refine::refineAdaptively (refine::Hierarchy (), options, out, error));
  options.schedule = {{0.01, 0.04}, {0.005, 0.02}};
  EXPECT_FALSE (refine::refineAdaptively (planeHierarchy (), options, out, error));
  EXPECT_NE (error.find ("steps"), std::string::npos) << error;
}
