// SPDX-License-Identifier: BSD-3-Clause
// Closest points on triangles, exact mesh distances, area-uniform sampling (docs/DESIGN.md 6).
#include "test_data.h"

#include <pcl_ppss/eval/triangle_mesh.h>

#include <pcl/conversions.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using pcl_ppss::eval::closestPointOnTriangle;
using pcl_ppss::eval::TriangleMesh;
using pcl_ppss::eval::TriangleMeshDistance;

namespace {

double
uniform (std::mt19937_64& rng, double lo, double hi)
{
  return lo + (hi - lo) * (static_cast<double> (rng () >> 11) * 0x1.0p-53);
}

Eigen::Vector3d
randomVector (std::mt19937_64& rng, double lo, double hi)
{
  return {uniform (rng, lo, hi), uniform (rng, lo, hi), uniform (rng, lo, hi)};
}

/** \brief Min distance from p to a dense barycentric grid of (a, b, c) with \a n steps per edge. */
double
bruteForceTriangleDistance (const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                            const Eigen::Vector3d& c, int n)
{
  double best = std::numeric_limits<double>::infinity ();
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j)
    {
      const double v = static_cast<double> (i) / n;
      const double w = static_cast<double> (j) / n;
      best = std::min (best, (p - ((1.0 - v - w) * a + v * b + w * c)).norm ());
    }
  return best;
}

/** \brief A random rigid motion, so that the region tests do not rest on axis-aligned arithmetic. */
Eigen::Isometry3d
randomMotion (std::mt19937_64& rng)
{
  const Eigen::Quaterniond q (uniform (rng, -1, 1), uniform (rng, -1, 1), uniform (rng, -1, 1), uniform (rng, -1, 1));
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity ();
  motion.linear () = q.normalized ().toRotationMatrix ();
  motion.translation () = randomVector (rng, -10, 10);
  return motion;
}

pcl::PolygonMesh
polygonMeshOf (const pcl::PointCloud<pcl::PointXYZ>& vertices, const std::vector<pcl::Indices>& polygons)
{
  pcl::PolygonMesh mesh;
  pcl::toPCLPointCloud2 (vertices, mesh.cloud);
  for (const auto& polygon : polygons)
  {
    pcl::Vertices v;
    v.vertices = polygon;
    mesh.polygons.push_back (v);
  }
  return mesh;
}

TriangleMesh
loadBunny ()
{
  pcl::PolygonMesh polygon_mesh;
  TriangleMesh mesh;
  if (pcl::io::loadPLYFile (pcl_ppss::test::dataPath ("bunny.ply"), polygon_mesh) < 0)
    ADD_FAILURE () << "cannot read bunny.ply";
  else if (!pcl_ppss::eval::fromPolygonMesh (polygon_mesh, mesh))
    ADD_FAILURE () << "bunny.ply did not convert";
  return mesh;
}

} // namespace

TEST (EvalTriangleMesh, ClosestPointInEachRegion)
{
  // Triangle (0,0,0), (1,0,0), (0,1,0): queries with known answers in the face region, the three
  // vertex regions and the three edge regions, above, below and in the plane, under random motions.
  const Eigen::Vector3d a (0, 0, 0), b (1, 0, 0), c (0, 1, 0);
  struct Case
  {
    Eigen::Vector3d p, expected;
  };
  const std::vector<Case> cases = {
    {{0.2, 0.3, 5.0}, {0.2, 0.3, 0.0}},     // face, above
    {{0.1, 0.1, -2.0}, {0.1, 0.1, 0.0}},    // face, below
    {{0.25, 0.25, 0.0}, {0.25, 0.25, 0.0}}, // on the face
    {{-1.0, -1.0, 2.0}, a},                 // vertex a
    {{2.0, -0.5, 1.0}, b},                  // vertex b
    {{-0.5, 2.0, -1.0}, c},                 // vertex c
    {{0.5, -1.0, 3.0}, {0.5, 0.0, 0.0}},    // edge ab
    {{-2.0, 0.4, 1.0}, {0.0, 0.4, 0.0}},    // edge ca
    {{1.0, 1.0, 7.0}, {0.5, 0.5, 0.0}},     // edge bc
    {{0.9, 0.9, 0.0}, {0.5, 0.5, 0.0}},     // edge bc, in the plane
    {{1.0, 0.0, 0.0}, b},                   // at a vertex
  };
  std::mt19937_64 rng (7);
  for (int motion_index = 0; motion_index < 5; ++motion_index)
  {
    const Eigen::Isometry3d m = motion_index == 0 ? Eigen::Isometry3d::Identity () : randomMotion (rng);
    for (const auto& test_case : cases)
    {
      const Eigen::Vector3d got = closestPointOnTriangle (m * test_case.p, m * a, m * b, m * c);
      EXPECT_LT ((got - m * test_case.expected).norm (), 1e-12)
        << "p = " << test_case.p.transpose () << ", motion " << motion_index;
      // The answer does not depend on the order of the vertices.
      const Eigen::Vector3d rotated = closestPointOnTriangle (m * test_case.p, m * c, m * a, m * b);
      EXPECT_LT ((rotated - got).norm (), 1e-12);
    }
  }
}

TEST (EvalTriangleMesh, ClosestPointMatchesBruteForce)
{
  std::mt19937_64 rng (42);
  constexpr int grid = 300;
  for (int t = 0; t < 40; ++t)
  {
    const Eigen::Vector3d a = randomVector (rng, -1, 1);
    const Eigen::Vector3d b = randomVector (rng, -1, 1);
    // Every fourth triangle is a sliver: c close to the segment ab.
    const Eigen::Vector3d c =
      t % 4 == 3 ? Eigen::Vector3d (0.3 * a + 0.7 * b + randomVector (rng, -1e-3, 1e-3)) : randomVector (rng, -1, 1);
    const double longest = std::max ({(b - a).norm (), (c - a).norm (), (c - b).norm ()});
    const double resolution = longest / grid; // no triangle point is farther than this from the grid
    for (int k = 0; k < 12; ++k)
    {
      const Eigen::Vector3d p = randomVector (rng, -2, 2);
      const Eigen::Vector3d x = closestPointOnTriangle (p, a, b, c);
      const double exact = (p - x).norm ();
      const double brute = bruteForceTriangleDistance (p, a, b, c, grid);
      EXPECT_LE (exact, brute + 1e-12) << "triangle " << t << " query " << k;
      EXPECT_LE (brute, exact + resolution) << "triangle " << t << " query " << k;
      // x lies on the triangle: in its plane and inside it.
      const Eigen::Vector3d n = (b - a).cross (c - a);
      if (n.norm () > 1e-6)
      {
        EXPECT_LT (std::abs ((x - a).dot (n.normalized ())), 1e-12);
        const double area = n.norm ();
        const double u = (b - x).cross (c - x).dot (n) / (area * area);
        const double v = (c - x).cross (a - x).dot (n) / (area * area);
        EXPECT_GE (u, -1e-9);
        EXPECT_GE (v, -1e-9);
        EXPECT_GE (1.0 - u - v, -1e-9);
      }
    }
  }
}

TEST (EvalTriangleMesh, ClosestPointOnDegenerateTriangles)
{
  const Eigen::Vector3d a (1, 2, 3);
  const Eigen::Vector3d p (0.5, -1, 4);
  // Three coincident vertices: the triangle is a point.
  EXPECT_LT ((closestPointOnTriangle (p, a, a, a) - a).norm (), 1e-15);
  // Two coincident vertices: the segment a-c.
  const Eigen::Vector3d c (3, 2, 3);
  EXPECT_LT ((closestPointOnTriangle (Eigen::Vector3d (2, 5, 3), a, a, c) - Eigen::Vector3d (2, 2, 3)).norm (), 1e-12);
  EXPECT_LT ((closestPointOnTriangle (Eigen::Vector3d (9, 5, 3), a, c, a) - c).norm (), 1e-12);
  // Collinear, the middle vertex anywhere in the list: the segment spanning all three.
  const Eigen::Vector3d m (2, 2, 3);
  for (const Eigen::Vector3d& q : {Eigen::Vector3d (2.5, 7, -1), Eigen::Vector3d (-4, 0, 3), Eigen::Vector3d (8, 1, 1)})
  {
    const Eigen::Vector3d expected (std::min (3.0, std::max (1.0, q.x ())), 2, 3);
    EXPECT_LT ((closestPointOnTriangle (q, a, m, c) - expected).norm (), 1e-12);
    EXPECT_LT ((closestPointOnTriangle (q, m, c, a) - expected).norm (), 1e-12);
    EXPECT_LT ((closestPointOnTriangle (q, c, a, m) - expected).norm (), 1e-12);
  }
  // Almost collinear (height 1e-14 over a base of 2): the answer is the segment's, to rounding.
  const Eigen::Vector3d almost (2, 2 + 1e-14, 3);
  const Eigen::Vector3d q (2.5, 7, -1);
  const Eigen::Vector3d x = closestPointOnTriangle (q, a, almost, c);
  ASSERT_TRUE (x.allFinite ());
  EXPECT_LT ((x - Eigen::Vector3d (2.5, 2, 3)).norm (), 1e-12);
}

TEST (EvalTriangleMesh, FromPolygonMeshTriangulatesAndDropsBadPolygons)
{
  pcl::PointCloud<pcl::PointXYZ> vertices;
  const float nan = std::numeric_limits<float>::quiet_NaN ();
  for (const auto& v : std::vector<pcl::PointXYZ>{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {nan, 0, 0}, {2, 0, 0}})
    vertices.push_back (v);
  const pcl::PolygonMesh polygon_mesh = polygonMeshOf (vertices, {
                                                                   {0, 1, 2, 3},    // quad: 2 triangles
                                                                   {0, 1},          // too few vertices
                                                                   {0, 1, 9},       // out of range
                                                                   {0, -1, 2},      // negative
                                                                   {0, 4, 1},       // non-finite vertex
                                                                   {1, 5, 2},       // triangle
                                                                   {0, 1, 5, 2, 3}, // pentagon: 3
                                                                 });
  TriangleMesh mesh;
  ASSERT_TRUE (pcl_ppss::eval::fromPolygonMesh (polygon_mesh, mesh));
  EXPECT_EQ (mesh.vertices.size (), 6u);
  ASSERT_EQ (mesh.triangles.size (), 6u);
  EXPECT_EQ (mesh.triangles[0], Eigen::Vector3i (0, 1, 2));
  EXPECT_EQ (mesh.triangles[1], Eigen::Vector3i (0, 2, 3));
  EXPECT_EQ (mesh.triangles[2], Eigen::Vector3i (1, 5, 2));
  EXPECT_EQ (mesh.triangles[5], Eigen::Vector3i (0, 2, 3));
  // The diagonal skips the non-finite vertex: box (0,0,0)-(2,1,0).
  EXPECT_NEAR (pcl_ppss::eval::boundingBoxDiagonal (mesh), std::sqrt (5.0), 1e-12);

  // No valid polygon, or no coordinates: false, and an empty mesh.
  EXPECT_FALSE (pcl_ppss::eval::fromPolygonMesh (polygonMeshOf (vertices, {{0, 1}, {0, 4, 1}}), mesh));
  EXPECT_TRUE (mesh.triangles.empty ());
  pcl::PointCloud<pcl::Intensity> no_xyz;
  no_xyz.resize (3);
  pcl::PolygonMesh without_xyz;
  pcl::toPCLPointCloud2 (no_xyz, without_xyz.cloud);
  without_xyz.polygons.resize (1);
  without_xyz.polygons[0].vertices = {0, 1, 2};
  EXPECT_FALSE (pcl_ppss::eval::fromPolygonMesh (without_xyz, mesh));
}

TEST (EvalTriangleMesh, MeshDistanceEqualsBruteForceOnBunny)
{
  PCL_PPSS_REQUIRE_DATA ();
  const TriangleMesh mesh = loadBunny ();
  ASSERT_GT (mesh.triangles.size (), 60000u);
  const double diagonal = pcl_ppss::eval::boundingBoxDiagonal (mesh);
  ASSERT_GT (diagonal, 0.0);
  const TriangleMeshDistance distance (mesh);

  std::mt19937_64 rng (2003);
  Eigen::Vector3d lo = mesh.vertices[0], hi = mesh.vertices[0];
  for (const auto& v : mesh.vertices)
  {
    lo = lo.cwiseMin (v);
    hi = hi.cwiseMax (v);
  }
  std::vector<Eigen::Vector3d> queries;
  for (int i = 0; i < 120; ++i) // near: a vertex plus up to 1% of the diagonal
    queries.push_back (mesh.vertices[rng () % mesh.vertices.size ()] + randomVector (rng, -0.01, 0.01) * diagonal);
  for (int i = 0; i < 40; ++i) // anywhere in the bounding box, inside or outside the bunny
    queries.push_back (lo + (hi - lo).cwiseProduct (randomVector (rng, 0, 1)));
  for (int i = 0; i < 20; ++i) // far: 1 to 20 diagonals away
    queries.push_back (0.5 * (lo + hi) + randomVector (rng, -1, 1).normalized () * uniform (rng, 1, 20) * diagonal);

  for (const auto& p : queries)
  {
    double brute = std::numeric_limits<double>::infinity ();
    for (const auto& t : mesh.triangles)
    {
      const Eigen::Vector3d x =
        closestPointOnTriangle (p, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
      brute = std::min (brute, (p - x).norm ());
    }
    Eigen::Vector3d closest;
    const double d = distance.distance (p, &closest);
    EXPECT_NEAR (d, brute, 1e-12 * diagonal) << "query " << p.transpose ();
    EXPECT_NEAR ((p - closest).norm (), d, 1e-12 * diagonal);
  }
  // Non-finite queries give NaN, not a crash.
  EXPECT_TRUE (std::isnan (distance.distance (Eigen::Vector3d (std::nan (""), 0, 0))));
}

TEST (EvalTriangleMesh, MeshDistanceOfVerticesIsZero)
{
  PCL_PPSS_REQUIRE_DATA ();
  const TriangleMesh mesh = loadBunny ();
  ASSERT_FALSE (mesh.triangles.empty ());
  const TriangleMeshDistance distance (mesh);
  const double tolerance = 1e-12 * pcl_ppss::eval::boundingBoxDiagonal (mesh);
  for (std::size_t t = 0; t < mesh.triangles.size (); t += 97)
    for (int k = 0; k < 3; ++k)
    {
      const Eigen::Vector3d& v = mesh.vertices[mesh.triangles[t][k]];
      Eigen::Vector3d closest;
      EXPECT_LE (distance.distance (v, &closest), tolerance);
      EXPECT_LE ((closest - v).norm (), tolerance);
    }
  // Points on the faces, too.
  for (const auto& p : pcl_ppss::eval::sampleSurface (mesh, 500, 3))
    EXPECT_LE (distance.distance (p), tolerance);
}

TEST (EvalTriangleMesh, SampleSurfaceIsUniformByArea)
{
  // Two disjoint right triangles in z = 0 of area 1 (x in [0, sqrt2]) and 3 (x in [10, 10 + sqrt6]),
  // plus a zero-area triangle that must never be picked.
  TriangleMesh mesh;
  const double s1 = std::sqrt (2.0), s3 = std::sqrt (6.0);
  mesh.vertices = {{0, 0, 0}, {s1, 0, 0}, {0, s1, 0}, {10, 0, 0}, {10 + s3, 0, 0}, {10, s3, 0}, {5, 5, 5}};
  mesh.triangles = {{0, 1, 2}, {6, 6, 6}, {3, 4, 5}};
  constexpr std::size_t count = 40000;
  const auto samples = pcl_ppss::eval::sampleSurface (mesh, count, 11);
  ASSERT_EQ (samples.size (), count);
  std::size_t on_big = 0, on_small = 0, small_near_corner = 0;
  Eigen::Vector3d small_sum = Eigen::Vector3d::Zero ();
  for (const auto& p : samples)
  {
    ASSERT_EQ (p.z (), 0.0);
    if (p.x () >= 10.0)
    {
      EXPECT_LE ((p.x () - 10.0) + p.y (), s3 * (1 + 1e-12));
      ++on_big;
    }
    else
    {
      EXPECT_LE (p.x () + p.y (), s1 * (1 + 1e-12));
      EXPECT_GE (std::min (p.x (), p.y ()), 0.0);
      small_sum += p;
      ++on_small;
      // Uniformity inside: the corner triangle x + y < s1 / 2 holds 1/4 of the area.
      small_near_corner += p.x () + p.y () < 0.5 * s1;
    }
  }
  EXPECT_EQ (on_big + on_small, count);
  // 1 : 3 by area; the binomial standard deviation of the fraction is 0.0022.
  EXPECT_NEAR (static_cast<double> (on_big) / count, 0.75, 0.01);
  EXPECT_NEAR (static_cast<double> (small_near_corner) / on_small, 0.25, 0.02);
  const Eigen::Vector3d centroid = small_sum / static_cast<double> (on_small);
  EXPECT_NEAR (centroid.x (), s1 / 3.0, 0.01);
  EXPECT_NEAR (centroid.y (), s1 / 3.0, 0.01);
}

TEST (EvalTriangleMesh, SampleSurfaceIsReproducible)
{
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  mesh.triangles = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
  const auto first = pcl_ppss::eval::sampleSurface (mesh, 1000, 5);
  const auto again = pcl_ppss::eval::sampleSurface (mesh, 1000, 5);
  const auto other = pcl_ppss::eval::sampleSurface (mesh, 1000, 6);
  ASSERT_EQ (first.size (), 1000u);
  EXPECT_EQ (first, again);
  EXPECT_NE (first, other);
  // Nothing to sample: an empty mesh or a zero count.
  EXPECT_TRUE (pcl_ppss::eval::sampleSurface (TriangleMesh{}, 10, 5).empty ());
  EXPECT_TRUE (pcl_ppss::eval::sampleSurface (mesh, 0, 5).empty ());
}

TEST (EvalTriangleMesh, BoundingBoxDiagonal)
{
  TriangleMesh mesh;
  EXPECT_EQ (pcl_ppss::eval::boundingBoxDiagonal (mesh), 0.0);
  mesh.vertices = {{-1, 0, 2}, {2, 4, 2}, {0, 0, 14}};
  EXPECT_NEAR (pcl_ppss::eval::boundingBoxDiagonal (mesh), 13.0, 1e-12);
}
