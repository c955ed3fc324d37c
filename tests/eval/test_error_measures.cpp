// SPDX-License-Identifier: BSD-3-Clause
// The error measures of docs/DESIGN.md 6: summaries, mesh accuracy and coverage, the Metro-style
// MLS distance of the paper's Sec. 6, and their independence of the thread count.
#include "test_data.h"

#include <pcl_ppss/eval/error_measures.h>

#include <pcl/io/ply_io.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using pcl_ppss::eval::DistanceStats;
using pcl_ppss::eval::TriangleMesh;
using pcl_ppss::eval::TriangleMeshDistance;

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

/** \brief The unit square in z = 0, as cells x cells squares of two triangles each. */
TriangleMesh
unitSquareMesh (int cells)
{
  TriangleMesh mesh;
  for (int j = 0; j <= cells; ++j)
    for (int i = 0; i <= cells; ++i)
      mesh.vertices.emplace_back (static_cast<double> (i) / cells, static_cast<double> (j) / cells, 0.0);
  const int row = cells + 1;
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i)
    {
      const int v = j * row + i;
      mesh.triangles.emplace_back (v, v + 1, v + row + 1);
      mesh.triangles.emplace_back (v, v + row + 1, v + row);
    }
  return mesh;
}

/** \brief A regular n x n grid over [-1, 1]^2 lifted onto z = f(x, y). */
template <typename F>
Cloud::Ptr
gridCloud (int n, F f)
{
  auto cloud = pcl::make_shared<Cloud> ();
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
    {
      const double x = -1.0 + 2.0 * i / (n - 1);
      const double y = -1.0 + 2.0 * j / (n - 1);
      cloud->push_back (pcl::PointXYZ (static_cast<float> (x), static_cast<float> (y), static_cast<float> (f (x, y))));
    }
  return cloud;
}

double
paraboloid (double x, double y)
{
  return 0.3 * (x * x + y * y);
}

/** \brief An initialized MLS surface of \a cloud with Gaussian width \a h. */
void
initSurface (const Cloud::ConstPtr& cloud, double h, pcl_ppss::MLSSurface<pcl::PointXYZ>& surface)
{
  pcl_ppss::mls::MLSParameters params;
  params.h = h;
  surface.setParameters (params);
  surface.setInputCloud (cloud);
  ASSERT_TRUE (surface.initCompute ());
}

void
expectIdentical (const DistanceStats& a, const DistanceStats& b)
{
  EXPECT_EQ (a.mean, b.mean);
  EXPECT_EQ (a.rms, b.rms);
  EXPECT_EQ (a.max, b.max);
  EXPECT_EQ (a.count, b.count);
  EXPECT_EQ (a.failed, b.failed);
}

} // namespace

TEST (EvalErrorMeasures, SummarizeCountsAndSkipsNonFinite)
{
  const double nan = std::numeric_limits<double>::quiet_NaN ();
  const DistanceStats stats = pcl_ppss::eval::summarize ({3.0, nan, 4.0, std::numeric_limits<double>::infinity ()}, 2);
  EXPECT_EQ (stats.count, 2u);
  EXPECT_EQ (stats.failed, 4u);
  EXPECT_DOUBLE_EQ (stats.mean, 3.5);
  EXPECT_DOUBLE_EQ (stats.rms, std::sqrt (12.5));
  EXPECT_EQ (stats.max, 4.0);
  const DistanceStats empty = pcl_ppss::eval::summarize ({});
  EXPECT_EQ (empty.count, 0u);
  EXPECT_EQ (empty.mean, 0.0);
}

TEST (EvalErrorMeasures, PositionsOfSkipsNonFinitePoints)
{
  Cloud cloud;
  cloud.push_back (pcl::PointXYZ (1, 2, 3));
  cloud.push_back (pcl::PointXYZ (std::numeric_limits<float>::quiet_NaN (), 0, 0));
  cloud.push_back (pcl::PointXYZ (4, 5, std::numeric_limits<float>::infinity ()));
  cloud.push_back (pcl::PointXYZ (-1, 0.5f, 0));
  const auto positions = pcl_ppss::eval::positionsOf (cloud);
  ASSERT_EQ (positions.size (), 2u);
  EXPECT_EQ (positions[0], Eigen::Vector3d (1, 2, 3));
  EXPECT_EQ (positions[1], Eigen::Vector3d (-1, 0.5, 0));
}

TEST (EvalErrorMeasures, AccuracyOfMeshVerticesIsZero)
{
  PCL_PPSS_REQUIRE_DATA ();
  pcl::PolygonMesh polygon_mesh;
  ASSERT_GE (pcl::io::loadPLYFile (pcl_ppss::test::dataPath ("bunny.ply"), polygon_mesh), 0);
  TriangleMesh mesh;
  ASSERT_TRUE (pcl_ppss::eval::fromPolygonMesh (polygon_mesh, mesh));
  // The vertices that triangles use (bunny.ply also holds unreferenced scanner strays).
  std::vector<bool> used (mesh.vertices.size (), false);
  for (const auto& t : mesh.triangles)
    used[t[0]] = used[t[1]] = used[t[2]] = true;
  std::vector<Eigen::Vector3d> points;
  for (std::size_t i = 0; i < mesh.vertices.size (); ++i)
    if (used[i])
      points.push_back (mesh.vertices[i]);
  const TriangleMeshDistance distance (mesh);
  const DistanceStats stats = pcl_ppss::eval::meshAccuracy (points, distance);
  EXPECT_EQ (stats.count, points.size ());
  EXPECT_EQ (stats.failed, 0u);
  EXPECT_LT (stats.max, 1e-12 * pcl_ppss::eval::boundingBoxDiagonal (mesh));
}

TEST (EvalErrorMeasures, AccuracyOfOffsetPointsIsTheOffset)
{
  const TriangleMesh mesh = unitSquareMesh (8);
  const TriangleMeshDistance distance (mesh);
  constexpr double d = 0.0137;
  std::mt19937_64 rng (1);
  std::uniform_int_distribution<int> coordinate (100, 900); // integer draws: portable
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 2000; ++i)
    points.emplace_back (coordinate (rng) * 1e-3, coordinate (rng) * 1e-3, i % 2 == 0 ? d : -d);
  points.emplace_back (std::nan (""), 0.5, 0.5); // counted as failed, not summarized
  const DistanceStats stats = pcl_ppss::eval::meshAccuracy (points, distance, 2);
  EXPECT_EQ (stats.count, 2000u);
  EXPECT_EQ (stats.failed, 1u);
  EXPECT_NEAR (stats.mean, d, 1e-12);
  EXPECT_NEAR (stats.rms, d, 1e-12);
  EXPECT_NEAR (stats.max, d, 1e-12);
}

TEST (EvalErrorMeasures, CoverageShowsAHole)
{
  const TriangleMesh mesh = unitSquareMesh (4);
  std::vector<Eigen::Vector3d> full, holed;
  constexpr int n = 101; // spacing 0.01
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
    {
      const Eigen::Vector3d p (i / 100.0, j / 100.0, 0.0);
      full.push_back (p);
      if ((p - Eigen::Vector3d (0.5, 0.5, 0.0)).norm () > 0.2)
        holed.push_back (p);
    }
  const DistanceStats without_hole = pcl_ppss::eval::meshCoverage (full, mesh, 20000, 9);
  const DistanceStats with_hole = pcl_ppss::eval::meshCoverage (holed, mesh, 20000, 9);
  EXPECT_EQ (without_hole.count, 20000u);
  EXPECT_EQ (with_hole.count, 20000u);
  // Without the hole every sample is within half a grid diagonal of a point.
  EXPECT_LE (without_hole.max, 0.5 * std::sqrt (2.0) * 0.01 + 1e-9);
  // With it, the samples near the centre are about 0.2 away.
  EXPECT_GT (with_hole.max, 0.18);
  EXPECT_GT (with_hole.mean, 2.0 * without_hole.mean);
  // No points: every sample fails.
  const DistanceStats none = pcl_ppss::eval::meshCoverage ({}, mesh, 100, 9);
  EXPECT_EQ (none.count, 0u);
  EXPECT_EQ (none.failed, 100u);
}

TEST (EvalErrorMeasures, MetroOfACloudAgainstItselfIsZero)
{
  const Cloud::Ptr cloud = gridCloud (61, paraboloid);
  const auto copy = pcl::make_shared<Cloud> (*cloud);
  const double h = 2.5 * (2.0 / 60);
  pcl_ppss::MLSSurface<pcl::PointXYZ> test, ref;
  initSurface (cloud, h, test);
  initSurface (copy, h, ref);
  const DistanceStats stats = pcl_ppss::eval::metroError (test, ref, 3000, 0.5 * h, 17);
  EXPECT_EQ (stats.count + stats.failed, 3000u);
  EXPECT_EQ (stats.failed, 0u);
  EXPECT_LT (stats.max, 1e-12);
}

TEST (EvalErrorMeasures, MetroOfAPlaneAgainstAnOffsetCopyIsTheOffset)
{
  const float d = 0.004f; // the clouds are float: compare with the float offset
  const Cloud::Ptr plane = gridCloud (41, [] (double, double) { return 0.0; });
  const Cloud::Ptr lifted = gridCloud (41, [&] (double, double) { return static_cast<double> (d); });
  const double h = 2.5 * (2.0 / 40);
  pcl_ppss::MLSSurface<pcl::PointXYZ> test, ref;
  initSurface (plane, h, test);
  initSurface (lifted, h, ref);
  const DistanceStats stats = pcl_ppss::eval::metroError (test, ref, 2000, 0.5 * h, 3);
  EXPECT_EQ (stats.failed, 0u);
  EXPECT_EQ (stats.count, 2000u);
  EXPECT_NEAR (stats.mean, static_cast<double> (d), 1e-9);
  EXPECT_NEAR (stats.max, static_cast<double> (d), 1e-9);
}

TEST (EvalErrorMeasures, MetroOfACoarserSampleIsSmallButNotZero)
{
  const Cloud::Ptr fine = gridCloud (61, paraboloid);
  const Cloud::Ptr coarse = gridCloud (21, paraboloid);
  pcl_ppss::MLSSurface<pcl::PointXYZ> test, ref;
  initSurface (coarse, 2.5 * (2.0 / 20), test);
  initSurface (fine, 2.5 * (2.0 / 60), ref);
  const DistanceStats stats = pcl_ppss::eval::metroError (test, ref, 2000, 0.5 * 2.5 * (2.0 / 60), 5);
  EXPECT_EQ (stats.failed, 0u);
  EXPECT_GT (stats.mean, 0.0);
  EXPECT_LT (stats.mean, 0.01); // the diagonal is about 2.9
}

TEST (EvalErrorMeasures, ResultsDoNotDependOnTheThreadCount)
{
  const Cloud::Ptr fine = gridCloud (41, paraboloid);
  const Cloud::Ptr coarse = gridCloud (21, paraboloid);
  pcl_ppss::MLSSurface<pcl::PointXYZ> test, ref;
  initSurface (coarse, 2.0 * (2.0 / 20), test);
  initSurface (fine, 2.0 * (2.0 / 40), ref);
  // More samples than one chunk of metroError (4096), so that chunking and threads both play a part.
  const DistanceStats one = pcl_ppss::eval::metroError (test, ref, 5000, 0.04, 8, 1);
  const DistanceStats two = pcl_ppss::eval::metroError (test, ref, 5000, 0.04, 8, 2);
  expectIdentical (one, two);
  EXPECT_GT (one.count, 0u);

  const TriangleMesh mesh = unitSquareMesh (16);
  const TriangleMeshDistance distance (mesh);
  const std::vector<Eigen::Vector3d> points = pcl_ppss::eval::positionsOf (*coarse);
  expectIdentical (pcl_ppss::eval::meshAccuracy (points, distance, 1),
                   pcl_ppss::eval::meshAccuracy (points, distance, 2));
  expectIdentical (pcl_ppss::eval::meshCoverage (points, mesh, 30000, 4, 1),
                   pcl_ppss::eval::meshCoverage (points, mesh, 30000, 4, 2));
}

TEST (EvalErrorMeasures, MetroFailsCleanlyAndCanBeCancelled)
{
  const Cloud::Ptr cloud = gridCloud (41, paraboloid);
  pcl_ppss::MLSSurface<pcl::PointXYZ> ready, not_ready;
  initSurface (cloud, 0.1, ready);
  not_ready.setInputCloud (cloud);
  const DistanceStats failed = pcl_ppss::eval::metroError (not_ready, ready, 50, 0.01, 1);
  EXPECT_EQ (failed.count, 0u);
  EXPECT_EQ (failed.failed, 50u);

  int calls = 0;
  const auto cancel_at_once = [&] (std::size_t, std::size_t) {
    ++calls;
    return false;
  };
  const DistanceStats cancelled = pcl_ppss::eval::metroError (ready, ready, 10000, 0.01, 1, 0, cancel_at_once);
  EXPECT_EQ (calls, 1);
  EXPECT_EQ (cancelled.count + cancelled.failed, 10000u);
  EXPECT_GT (cancelled.count, 0u);
  EXPECT_GT (cancelled.failed, 0u);

  // Samples far from the reference (h too small to reach it) fail instead of giving a distance.
  const Cloud::Ptr far = gridCloud (41, [] (double, double) { return 5.0; });
  pcl_ppss::MLSSurface<pcl::PointXYZ> far_surface;
  initSurface (far, 0.1, far_surface);
  const DistanceStats unreachable = pcl_ppss::eval::metroError (ready, far_surface, 100, 0.01, 1);
  EXPECT_EQ (unreachable.count, 0u);
  EXPECT_EQ (unreachable.failed, 100u);
}
