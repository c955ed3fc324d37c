// SPDX-License-Identifier: BSD-3-Clause
// PPSSRefiner: level growth and spacing on a sphere, boundaries and holes on a disc, the upsampler
// staying on S_{P_0}, errors decreasing level by level on real scans, determinism, the hook, bad input.
#include "test_data.h"

#include <pcl_ppss/eval/error_measures.h>
#include <pcl_ppss/mls_surface.h>
#include <pcl_ppss/point_spacing.h>
#include <pcl_ppss/ppss_base_sampler.h>
#include <pcl_ppss/ppss_refiner.h>

#include <pcl/search/kdtree.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

using namespace pcl_ppss;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

/** n nearly uniform points on the sphere of radius r (Fibonacci lattice). */
Cloud::Ptr
fibonacciSphere (std::size_t n, double r)
{
  auto cloud = pcl::make_shared<Cloud> ();
  const double golden = M_PI * (3.0 - std::sqrt (5.0));
  for (std::size_t i = 0; i < n; ++i)
  {
    const double z = 1.0 - 2.0 * (static_cast<double> (i) + 0.5) / static_cast<double> (n);
    const double radius = std::sqrt (1.0 - z * z);
    const double phi = golden * static_cast<double> (i);
    cloud->push_back (pcl::PointXYZ (static_cast<float> (r * radius * std::cos (phi)),
                                     static_cast<float> (r * radius * std::sin (phi)), static_cast<float> (r * z)));
  }
  return cloud;
}

/** A jittered grid of spacing s on the disc of radius 1 without the square |x|, |y| < hole. */
Cloud::Ptr
discWithSquareHole (double s, double hole, std::uint64_t seed)
{
  std::mt19937_64 rng (seed);
  std::uniform_real_distribution<double> jitter (-0.2 * s, 0.2 * s);
  auto cloud = pcl::make_shared<Cloud> ();
  for (double y = -1.0; y <= 1.0; y += s)
    for (double x = -1.0; x <= 1.0; x += s)
    {
      const double px = x + jitter (rng), py = y + jitter (rng);
      if (px * px + py * py > 1.0 || (std::abs (px) < hole && std::abs (py) < hole))
        continue;
      cloud->push_back (pcl::PointXYZ (static_cast<float> (px), static_cast<float> (py), 0.0f));
    }
  return cloud;
}

Cloud::Ptr
prefix (const refine::Hierarchy& hierarchy, int level)
{
  auto cloud = pcl::make_shared<Cloud> ();
  cloud->assign (hierarchy.points.begin (),
                 hierarchy.points.begin () + static_cast<std::ptrdiff_t> (hierarchy.prefixSize (level)),
                 static_cast<pcl::index_t> (hierarchy.prefixSize (level)));
  return cloud;
}

double
minimumDistanceTo (const Cloud& cloud, std::size_t begin, std::size_t end, std::size_t others_end)
{
  // Smallest distance from a point in [begin, end) to any other point of [0, others_end).
  auto all = pcl::make_shared<Cloud> ();
  all->assign (cloud.begin (), cloud.begin () + static_cast<std::ptrdiff_t> (others_end),
               static_cast<pcl::index_t> (others_end));
  pcl::search::KdTree<pcl::PointXYZ> tree;
  tree.setInputCloud (all);
  pcl::Indices k (2);
  std::vector<float> d2 (2);
  double best = std::numeric_limits<double>::infinity ();
  for (std::size_t i = begin; i < end; ++i)
    if (tree.nearestKSearch (cloud[i], 2, k, d2) == 2)
      best = std::min (best, std::sqrt (static_cast<double> (d2[1])));
  return best;
}

/** The base set of \a reference by PPSSBaseSampler (radius 0: the uniform schedule's default, 4 x the
 * mean spacing, with which these tests' bounds were measured). */
Cloud::Ptr
sampleBase (const Cloud::Ptr& reference, double radius = 0.0, unsigned int threads = 0)
{
  PPSSBaseSampler<pcl::PointXYZ> sampler;
  sampler.setInputCloud (reference);
  sampler.setLevelSchedule (codec::LevelSchedule::Uniform);
  sampler.setGaussianWidth (radius);
  sampler.setNumberOfThreads (threads);
  auto base = pcl::make_shared<Cloud> ();
  sampler.filter (*base);
  return base;
}

/** Base set of R by the sampler, then the refiner with R as reference (the bench's configuration). */
refine::Hierarchy
refineModel (const Cloud::Ptr& reference, int levels, unsigned int threads,
             pcl::PointCloud<pcl::PointNormal>* out = nullptr)
{
  const double spacing = estimatePointSpacing (*reference);
  const auto base = sampleBase (reference, 3.25 * spacing, threads);
  PPSSRefiner<pcl::PointXYZ, pcl::PointNormal> refiner;
  refiner.setInputCloud (base);
  refiner.setReferenceCloud (reference);
  refiner.setNumberOfLevels (levels);
  refiner.setSamplingInterval (4.0 * 0.8 * spacing);
  refiner.setNumberOfThreads (threads);
  pcl::PointCloud<pcl::PointNormal> output;
  refiner.process (output);
  EXPECT_FALSE (output.empty ()) << refiner.getErrorMessage ();
  if (out)
    *out = output;
  return refiner.getHierarchy ();
}

} // namespace

TEST (PPSSRefiner, SphereLevelsQuadrupleWithRhoHalvedAndRespectRho)
{
  auto base = fibonacciSphere (500, 1.0);
  PPSSRefiner<pcl::PointXYZ, pcl::PointNormal> refiner;
  refiner.setInputCloud (base);
  refiner.setNumberOfLevels (3);
  pcl::PointCloud<pcl::PointNormal> output;
  refiner.process (output);
  ASSERT_FALSE (output.empty ()) << refiner.getErrorMessage ();
  const auto& hierarchy = refiner.getHierarchy ();
  const auto& schedule = refiner.getUsedSchedule ();
  ASSERT_EQ (hierarchy.levelCount (), 4);
  ASSERT_EQ (schedule.size (), 3u);
  for (int k = 1; k <= 3; ++k)
  {
    EXPECT_DOUBLE_EQ (schedule[k - 1].rho, schedule[0].rho / std::pow (2.0, k - 1));
    const double growth =
      static_cast<double> (hierarchy.prefixSize (k)) / static_cast<double> (hierarchy.prefixSize (k - 1));
    std::printf ("level %d: %zu points, growth %.2f\n", k, hierarchy.prefixSize (k), growth);
    // With rho halved the count about quadruples (Sec. 4.1); the first step's growth depends on how
    // densely P_0 is packed relative to rho_0 (a near-hexagonal lattice here leaves less room).
    EXPECT_GT (growth, k == 1 ? 2.0 : 3.5) << "level " << k;
    EXPECT_LT (growth, 5.0) << "level " << k;
    // Inserted points were accepted at least rho apart (before their projection moved them a little).
    const double rho = schedule[k - 1].rho;
    const double closest = minimumDistanceTo (hierarchy.points, hierarchy.level_offsets[k],
                                              hierarchy.level_offsets[k + 1], hierarchy.prefixSize (k));
    std::printf ("  closest %.4f rho\n", closest / rho);
    EXPECT_GT (closest, 0.95 * rho) << "level " << k;
  }
  // Every point on the unit sphere, normals radial. (h_0 / R = 0.33 here: a quadratic's bias is the
  // larger part of the error; candidates before their projection are off by up to h^4 / 8R^3 = 1.5e-3.)
  double sum = 0.0, worst = 0.0;
  for (const auto& p : output)
  {
    const Eigen::Vector3d x (p.x, p.y, p.z);
    sum += std::abs (x.norm () - 1.0);
    worst = std::max (worst, std::abs (x.norm () - 1.0));
    ASSERT_GT (std::abs (Eigen::Vector3d (p.normal_x, p.normal_y, p.normal_z).dot (x.normalized ())), 0.999);
  }
  // The operator's own bias at this width: the base points (exactly on the sphere) projected onto S_{P_0}.
  MLSSurface<pcl::PointXYZ> surface;
  mls::MLSParameters params;
  params.h = schedule[0].h;
  surface.setParameters (params);
  surface.setInputCloud (base);
  ASSERT_TRUE (surface.initCompute ());
  double bias = 0.0;
  for (const auto& p : *base)
    bias += std::abs (surface.project (Eigen::Vector3d (p.x, p.y, p.z)).point.norm () - 1.0);
  bias /= static_cast<double> (base->size ());
  std::printf ("radial error: mean %.2e, max %.2e; S_P0's own bias at its points %.2e\n", sum / output.size (), worst,
               bias);
  EXPECT_LT (sum / output.size (), 1.2 * bias) << "inserted points are no farther off than S_P0 itself";
  EXPECT_LT (worst, 2.0 * bias + 1e-3);
}

TEST (PPSSRefiner, DiscWithSquareHoleNeitherFillsTheHoleNorGrowsPastTheRim)
{
  const double hole = 0.3;
  auto base = discWithSquareHole (0.05, hole, 5);
  PPSSRefiner<pcl::PointXYZ, pcl::PointXYZ> refiner;
  refiner.setInputCloud (base);
  refiner.setNumberOfLevels (2);
  pcl::PointCloud<pcl::PointXYZ> output;
  refiner.process (output);
  ASSERT_FALSE (output.empty ()) << refiner.getErrorMessage ();
  const auto& hierarchy = refiner.getHierarchy ();
  const double rho0 = refiner.getUsedSchedule ()[0].rho;
  const double h0 = refiner.getUsedSchedule ()[0].h;
  EXPECT_GT (output.size (), 3 * base->size ());
  double outer = 0.0, deepest = 0.0, deepest_edge = 0.0;
  for (std::size_t i = hierarchy.prefixSize (0); i < output.size (); ++i)
  {
    const auto& p = output[i];
    outer = std::max (outer, std::hypot (p.x, p.y) - 1.0);
    const double depth = hole - std::max (std::abs (p.x), std::abs (p.y)); // > 0 inside the hole
    deepest = std::max (deepest, depth);
    if (std::min (std::abs (p.x), std::abs (p.y)) < hole - h0) // away from the hole's corners
      deepest_edge = std::max (deepest_edge, depth);
  }
  std::printf ("outer %.4f, deepest %.4f, deepest at an edge %.4f (rho0 %.4f h0 %.4f)\n", outer, deepest, deepest_edge,
               rho0, h0);
  EXPECT_LT (outer, rho0) << "grew past the outer rim";
  EXPECT_LT (deepest_edge, rho0) << "entered the hole across an edge";
  EXPECT_LT (deepest, h0) << "the corners of the hole may round off by less than h0, never fill";
}

TEST (PPSSRefiner, UpsamplerKeepsPointsOnTheBaseSetsMLSSurface)
{
  PCL_PPSS_REQUIRE_DATA ();
  auto reference = test::loadCloud ("bunny.pcd");
  const auto base = sampleBase (reference);
  PPSSRefiner<pcl::PointXYZ, pcl::PointXYZ> refiner;
  refiner.setInputCloud (base);
  refiner.setNumberOfLevels (2);
  pcl::PointCloud<pcl::PointXYZ> output;
  refiner.process (output);
  ASSERT_FALSE (output.empty ()) << refiner.getErrorMessage ();
  const auto& hierarchy = refiner.getHierarchy ();
  for (const double d : hierarchy.displacements)
    ASSERT_EQ (d, 0.0);
  // Project the inserted points onto S_{P_0} once more: they hardly move.
  MLSSurface<pcl::PointXYZ> surface;
  mls::MLSParameters params;
  params.h = refiner.getUsedSchedule ()[0].h;
  params.max_settle_steps = 1;
  surface.setParameters (params);
  surface.setInputCloud (base);
  ASSERT_TRUE (surface.initCompute ());
  // Level 1 was placed on S_{P_0} by one projection step (a fixed point to ~1e-3 of the step); level 2
  // on S_{P_1}, which interpolates the same surface with half the width: close, not identical.
  const double median_bound[2] = {1e-3, 2e-2};
  const double p95_bound[2] = {5e-2, 1e-1};
  for (int k = 1; k <= 2; ++k)
  {
    std::vector<double> moves;
    for (std::size_t i = hierarchy.level_offsets[k]; i < hierarchy.level_offsets[k + 1]; ++i)
    {
      const Eigen::Vector3d x (output[i].x, output[i].y, output[i].z);
      const auto r = surface.project (x);
      if (r.valid ())
        moves.push_back ((r.point - x).norm () / params.h);
    }
    ASSERT_GT (moves.size (), (hierarchy.level_offsets[k + 1] - hierarchy.level_offsets[k]) * 9 / 10);
    std::sort (moves.begin (), moves.end ());
    const double median = moves[moves.size () / 2], p95 = moves[moves.size () * 95 / 100];
    std::printf ("level %d, move onto S_P0 / h0: median %.2e, 95%% %.2e, max %.2e\n", k, median, p95, moves.back ());
    EXPECT_LT (median, median_bound[k - 1]);
    EXPECT_LT (p95, p95_bound[k - 1]);
  }
}

TEST (PPSSRefiner, MetroErrorDecreasesLevelByLevelOnBunnyAndFandisk)
{
  PCL_PPSS_REQUIRE_DATA ();
  for (const std::string name : {"bunny.pcd", "fandisk.pcd"})
  {
    auto reference = test::loadCloud (name);
    const auto hierarchy = refineModel (reference, 3, 0);
    const double h_ref = default_h_over_spacing * estimatePointSpacing (*reference);
    double previous = std::numeric_limits<double>::infinity ();
    for (int k = 0; k < hierarchy.levelCount (); ++k)
    {
      const auto level = prefix (hierarchy, k);
      const double h_test = default_h_over_spacing * estimatePointSpacing (*level);
      const auto metro = eval::metroErrorOfClouds (level, reference, h_test, h_ref, 4000, 1);
      std::printf ("%s level %d: %zu points, metro mean %.3e\n", name.c_str (), k, level->size (), metro.mean);
      EXPECT_LT (metro.mean, previous) << name << " level " << k;
      EXPECT_LT (metro.failed, 40u);
      previous = metro.mean;
    }
  }
}

TEST (PPSSRefiner, OutputIsBitIdenticalForOneAndTwoThreads)
{
  PCL_PPSS_REQUIRE_DATA ();
  auto reference = test::loadCloud ("bunny.pcd");
  pcl::PointCloud<pcl::PointNormal> one, two;
  const auto h1 = refineModel (reference, 2, 1, &one);
  const auto h2 = refineModel (reference, 2, 2, &two);
  ASSERT_EQ (one.size (), two.size ());
  EXPECT_EQ (std::memcmp (one.data (), two.data (), one.size () * sizeof (pcl::PointNormal)), 0);
  EXPECT_EQ (h1.displacements, h2.displacements);
  EXPECT_EQ (h1.level_offsets, h2.level_offsets);
}

TEST (PPSSRefiner, HookSeesEveryCandidateInOrderAndDecidesThePlacement)
{
  PCL_PPSS_REQUIRE_DATA ();
  auto reference = test::loadCloud ("bunny.pcd");
  const auto base = sampleBase (reference);

  const auto run = [&] (const Cloud::Ptr& ref, const refine::DisplacementHook& hook) {
    PPSSRefiner<pcl::PointXYZ, pcl::PointXYZ> refiner;
    refiner.setInputCloud (base);
    refiner.setReferenceCloud (ref);
    refiner.setNumberOfLevels (2);
    // The uniform schedule: the reference-free upsampling is uniform, while the local schedule's levels
    // follow R's spacing map whatever the hook returns.
    refiner.setLevelSchedule (codec::LevelSchedule::Uniform);
    refiner.setDisplacementHook (hook);
    pcl::PointCloud<pcl::PointXYZ> out;
    refiner.process (out);
    EXPECT_FALSE (out.empty ()) << refiner.getErrorMessage ();
    return refiner.getHierarchy ();
  };
  // Returning 0 everywhere (also where R has no surface) is the reference-free upsampling.
  int expected_level = 0;
  std::size_t expected_index = 0;
  bool in_order = true;
  const auto zero = run (reference, [&] (const refine::InsertionContext& c, double) {
    if (c.level != expected_level)
    {
      expected_level = c.level;
      expected_index = 0;
    }
    in_order = in_order && c.index == expected_index++ && c.index < c.count;
    return 0.0;
  });
  EXPECT_TRUE (in_order);
  EXPECT_EQ (expected_level, 1);
  const auto upsampled = run (nullptr, {});
  ASSERT_EQ (zero.points.size (), upsampled.points.size ());
  EXPECT_EQ (std::memcmp (zero.points.data (), upsampled.points.data (), zero.points.size () * sizeof (pcl::PointXYZ)),
             0);

  // A quantizing hook: every placed displacement is a multiple of the step, NaN still leaves points out.
  const double step = 1e-4;
  const auto quantized = run (reference, [&] (const refine::InsertionContext&, double delta) {
    return std::isnan (delta) ? delta : step * std::round (delta / step);
  });
  std::size_t non_zero = 0;
  for (const double d : quantized.displacements)
  {
    EXPECT_NEAR (d / step, std::round (d / step), 1e-9);
    non_zero += d != 0.0 ? 1 : 0;
  }
  EXPECT_GT (non_zero, quantized.points.size () / 10);
}

TEST (PPSSRefiner, HookCallsNeverOverlapAndAnInfiniteOneStopsTheBuild)
{
  // The hook runs beside the parallel projections (parallelOrdered): never two calls at a time, in
  // acceptance order, the same placements for every thread count; +infinity stops the build there.
  PCL_PPSS_REQUIRE_DATA ();
  auto reference = test::loadCloud ("bunny.pcd");
  const auto base = sampleBase (reference);
  const auto run = [&] (unsigned int threads, const refine::DisplacementHook& hook, std::string& error) {
    PPSSRefiner<pcl::PointXYZ, pcl::PointXYZ> refiner;
    refiner.setInputCloud (base);
    refiner.setReferenceCloud (reference);
    refiner.setNumberOfLevels (2);
    refiner.setNumberOfThreads (threads);
    refiner.setDisplacementHook (hook);
    pcl::PointCloud<pcl::PointXYZ> out;
    refiner.process (out);
    error = refiner.getErrorMessage ();
    return refiner.getHierarchy ();
  };
  std::atomic<int> inside{0};
  std::atomic<bool> overlapped{false};
  std::size_t calls = 0;
  const auto exclusive = [&] (const refine::InsertionContext&, double delta) {
    if (inside.fetch_add (1) != 0)
      overlapped = true;
    ++calls;
    inside.fetch_sub (1);
    return delta;
  };
  std::string error;
  const auto one = run (1, exclusive, error);
  EXPECT_TRUE (error.empty ()) << error;
  const std::size_t calls_one = calls;
  calls = 0;
  const auto four = run (4, exclusive, error);
  EXPECT_TRUE (error.empty ()) << error;
  EXPECT_FALSE (overlapped.load ());
  EXPECT_EQ (calls, calls_one);
  ASSERT_EQ (one.points.size (), four.points.size ());
  EXPECT_EQ (std::memcmp (one.points.data (), four.points.data (), one.points.size () * sizeof (pcl::PointXYZ)), 0);

  // +infinity at the 100th call of level 2: no call after it, and the build says why.
  for (const unsigned int threads : {1u, 4u})
  {
    std::size_t after_stop = 0, level_calls = 0;
    bool stopped = false;
    const auto infinite = [&] (const refine::InsertionContext& c, double delta) {
      if (stopped)
        ++after_stop;
      if (c.level == 1 && ++level_calls == 100)
      {
        stopped = true;
        return std::numeric_limits<double>::infinity ();
      }
      return delta;
    };
    const auto cut = run (threads, infinite, error);
    EXPECT_TRUE (stopped);
    EXPECT_EQ (after_stop, 0u) << threads << " threads";
    EXPECT_NE (error.find ("the displacement hook returned an infinite value (level 1)"), std::string::npos) << error;
    EXPECT_TRUE (cut.points.empty ());
  }
}

TEST (PPSSRefiner, InsertedPointsCarryColourOnTheSurfaceAndInheritTheRest)
{
  // A colour ramp over the sphere, r = 127.5 (1 + z), b its mirror, g constant, alpha a mark of the
  // parent: r, g, b are interpolated on the surface (a ramp stays a ramp), alpha is inherited.
  auto base = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGBA>> ();
  const auto sphere = fibonacciSphere (600, 1.0); // kept alive: the loop below reads it
  for (std::size_t k = 0; k < sphere->size (); ++k)
  {
    const auto& p = (*sphere)[k];
    pcl::PointXYZRGBA q;
    q.x = p.x, q.y = p.y, q.z = p.z;
    q.r = static_cast<std::uint8_t> (std::lround (127.5 * (1.0 + p.z)));
    q.g = 17;
    q.b = static_cast<std::uint8_t> (255 - q.r);
    q.a = static_cast<std::uint8_t> (k % 251);
    base->push_back (q);
  }
  PPSSRefiner<pcl::PointXYZRGBA, pcl::PointXYZRGBA> refiner;
  refiner.setInputCloud (base);
  refiner.setNumberOfLevels (2);
  pcl::PointCloud<pcl::PointXYZRGBA> output;
  refiner.process (output);
  ASSERT_GT (output.size (), 2 * base->size ()) << refiner.getErrorMessage ();
  const auto& hierarchy = refiner.getHierarchy ();
  double worst = 0.0, worst_parent = 0.0;
  for (std::size_t i = 0; i < output.size (); ++i)
  {
    const auto& out = output[i];
    if (i < base->size ())
    {
      ASSERT_EQ (out.rgba, (*base)[i].rgba) << i; // the base set keeps its input fields
      continue;
    }
    std::size_t root = i;
    while (root >= base->size ())
      root = static_cast<std::size_t> (hierarchy.parents[root]);
    ASSERT_EQ (out.a, (*base)[root].a) << i; // alpha: the parent's, level by level
    ASSERT_EQ (out.g, 17) << i;
    ASSERT_EQ (int (out.r) + int (out.b), 255) << i;
    worst = std::max (worst, std::abs (out.r - 127.5 * (1.0 + out.z)));
    const auto& parent = output[static_cast<std::size_t> (hierarchy.parents[i])];
    worst_parent = std::max (worst_parent, std::abs (parent.r - 127.5 * (1.0 + out.z)));
  }
  // The ramp moves 127.5 per unit of z. The weighted mean over a cap of the unit sphere pulls z inwards
  // by about h^2 / 4 (h about 0.3 here): 6 levels at the poles. The parent's value is off by up to h
  // of z: over 30 levels.
  EXPECT_LT (worst, 9.0);
  EXPECT_GT (worst_parent, 3.0 * worst);
}

TEST (PPSSRefiner, InsertedPointsCarryIntensityOnTheSurface)
{
  auto base = pcl::make_shared<pcl::PointCloud<pcl::PointXYZI>> ();
  const auto sphere = fibonacciSphere (600, 1.0);
  for (const auto& p : *sphere)
  {
    pcl::PointXYZI q;
    q.x = p.x, q.y = p.y, q.z = p.z;
    q.intensity = static_cast<float> (1000.0 + 400.0 * p.x);
    base->push_back (q);
  }
  PPSSRefiner<pcl::PointXYZI, pcl::PointXYZINormal> refiner;
  refiner.setInputCloud (base);
  refiner.setNumberOfLevels (1);
  pcl::PointCloud<pcl::PointXYZINormal> output;
  refiner.process (output);
  ASSERT_GT (output.size (), base->size () + base->size () / 2) << refiner.getErrorMessage ();
  double worst = 0.0, worst_parent = 0.0;
  const auto& parents = refiner.getHierarchy ().parents;
  for (std::size_t i = base->size (); i < output.size (); ++i)
  {
    const double ramp = 1000.0 + 400.0 * output[i].x;
    worst = std::max (worst, std::abs (output[i].intensity - ramp));
    worst_parent = std::max (worst_parent, std::abs (output[static_cast<std::size_t> (parents[i])].intensity - ramp));
  }
  // 400 per unit of x: the cap's inward pull, as for the colour above, against a parent up to h away.
  EXPECT_LT (worst, 30.0);
  EXPECT_GT (worst_parent, 3.0 * worst);
}

TEST (PPSSRefiner, BadInputGivesAClearErrorAndNoOutput)
{
  PPSSRefiner<pcl::PointXYZ, pcl::PointNormal> refiner;
  pcl::PointCloud<pcl::PointNormal> output;
  output.resize (3);
  refiner.process (output); // no input at all
  EXPECT_TRUE (output.empty ());
  EXPECT_FALSE (refiner.getErrorMessage ().empty ());

  const auto expectFailure = [&] (const Cloud::Ptr& cloud, const std::string& why) {
    refiner.setInputCloud (cloud);
    output.resize (3);
    refiner.process (output);
    EXPECT_TRUE (output.empty ()) << why;
    EXPECT_FALSE (refiner.getErrorMessage ().empty ()) << why;
    std::printf ("%s: %s\n", why.c_str (), refiner.getErrorMessage ().c_str ());
  };
  expectFailure (pcl::make_shared<Cloud> (), "empty");
  auto two = pcl::make_shared<Cloud> ();
  two->push_back ({0, 0, 0});
  two->push_back ({1, 0, 0});
  expectFailure (two, "two points");
  auto nan_cloud = pcl::make_shared<Cloud> ();
  for (int i = 0; i < 20; ++i)
    nan_cloud->push_back (pcl::PointXYZ (std::nanf (""), 0.0f, 0.0f));
  expectFailure (nan_cloud, "all NaN");
  auto line = pcl::make_shared<Cloud> ();
  for (int i = 0; i < 100; ++i)
    line->push_back (pcl::PointXYZ (0.01f * static_cast<float> (i), 0.0f, 0.0f));
  expectFailure (line, "collinear");

  auto sphere = fibonacciSphere (200, 1.0);
  refiner.setNumberOfLevels (-2); // -1 derives the count
  expectFailure (sphere, "negative levels");
  refiner.setNumberOfLevels (1);
  refiner.setSchedule ({{0.5, 0.2}});
  expectFailure (sphere, "rho above h");
  refiner.setSchedule ({});
  auto nan_reference = pcl::make_shared<Cloud> ();
  nan_reference->push_back (pcl::PointXYZ (std::nanf (""), 0.0f, 0.0f));
  refiner.setReferenceCloud (nan_reference);
  expectFailure (sphere, "reference without finite points");

  // NaN points among good ones are skipped and counted; the rest is refined.
  refiner.setReferenceCloud (nullptr);
  auto mixed = fibonacciSphere (300, 1.0);
  mixed->push_back (pcl::PointXYZ (std::nanf (""), 1.0f, 1.0f));
  refiner.setInputCloud (mixed);
  refiner.process (output);
  EXPECT_GT (output.size (), mixed->size ());
  EXPECT_EQ (refiner.getSkippedNonFiniteCount (), 1u);
  for (const auto& p : output)
    ASSERT_TRUE (std::isfinite (p.x) && std::isfinite (p.normal_x) && std::isfinite (p.curvature));
}

TEST (PPSSRefiner, IndicesSelectTheBaseSetAndProgressCanCancel)
{
  auto sphere = fibonacciSphere (600, 1.0);
  auto indices = pcl::make_shared<pcl::Indices> ();
  for (std::size_t i = 0; i < sphere->size (); ++i)
    if ((*sphere)[i].z > 0.0f) // the upper hemisphere only
      indices->push_back (static_cast<pcl::index_t> (i));
  PPSSRefiner<pcl::PointXYZ, pcl::PointXYZ> refiner;
  refiner.setInputCloud (sphere);
  refiner.setIndices (indices);
  refiner.setNumberOfLevels (2);
  std::size_t calls = 0, last_done = 0, last_total = 0;
  refiner.setProgressCallback ([&] (std::size_t done, std::size_t total) {
    EXPECT_GE (done, last_done);
    last_done = done, last_total = total;
    ++calls;
    return true;
  });
  pcl::PointCloud<pcl::PointXYZ> output;
  refiner.process (output);
  ASSERT_FALSE (output.empty ()) << refiner.getErrorMessage ();
  EXPECT_EQ (refiner.getBaseIndices (), *indices);
  EXPECT_EQ (refiner.getHierarchy ().prefixSize (0), indices->size ());
  EXPECT_GT (calls, 2u);
  EXPECT_EQ (last_done, last_total) << "the last report is 100%";
  // The upper hemisphere's rim is a boundary: nothing grows far below it.
  for (const auto& p : output)
    ASSERT_GT (p.z, -refiner.getUsedSchedule ()[0].rho);

  refiner.setProgressCallback ([] (std::size_t, std::size_t) { return false; });
  refiner.process (output);
  EXPECT_TRUE (output.empty ());
  EXPECT_EQ (refiner.getErrorMessage (), "[pcl_ppss::PPSSRefiner::performProcessing] cancelled");
}
