// SPDX-License-Identifier: BSD-3-Clause
// The PCL shells over the projection operator: MLSSurface and MLSSmoothing, on synthetic and real clouds.
#include "mls/analytic_surfaces.h"
#include "test_data.h"

#include <pcl_ppss/eval/error_measures.h>
#include <pcl_ppss/mls_smoothing.h>
#include <pcl_ppss/point_spacing.h>

#include <pcl/io/ply_io.h>

#include <gtest/gtest.h>

#include <cstring>
#include <limits>

using namespace pcl_ppss;

namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr
toCloud (const mls::Neighbourhood& samples)
{
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  for (const auto& p : samples.positions)
    cloud->push_back (
      pcl::PointXYZ (static_cast<float> (p.x ()), static_cast<float> (p.y ()), static_cast<float> (p.z ())));
  return cloud;
}

template <typename PointOutT>
pcl::PointCloud<PointOutT>
smooth (const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, double h, unsigned int threads)
{
  MLSSmoothing<pcl::PointXYZ, PointOutT> smoothing;
  smoothing.setInputCloud (cloud);
  smoothing.setGaussianWidth (h);
  smoothing.setNumberOfThreads (threads);
  pcl::PointCloud<PointOutT> out;
  smoothing.process (out);
  return out;
}

} // namespace

TEST (PointSpacing, RegularGridSpacingIsRecovered)
{
  for (double s : {0.01, 1.0, 250.0})
  {
    const auto cloud = toCloud (test::samplePlane (s, 40 * s, 0.0, 3));
    EXPECT_NEAR (estimatePointSpacing (*cloud), s, 0.15 * s) << "spacing " << s;
  }
  pcl::PointCloud<pcl::PointXYZ> tiny;
  tiny.resize (5);
  EXPECT_EQ (estimatePointSpacing (tiny), 0.0);
}

TEST (MLSSurface, ProjectionOfAProjectedPointStaysPut)
{
  const double h = 0.1;
  const auto cloud = toCloud (test::sampleSphereCap (1.0, 0.05, 0.8, 0.1 * h, 71)); // noisy on purpose
  MLSSurface<pcl::PointXYZ> surface;
  mls::MLSParameters params;
  params.h = h;
  params.max_settle_steps = 1; // the default single step lands ~1e-3 of its move off the fixed point
  surface.setParameters (params);
  surface.setInputCloud (cloud);
  ASSERT_TRUE (surface.initCompute ());
  std::mt19937_64 rng (12);
  for (int i = 0; i < 200; ++i)
  {
    const Eigen::Vector3d d =
      Eigen::Vector3d (0.2 * test::symmetricUnit (rng), 0.2 * test::symmetricUnit (rng), 1.0).normalized ();
    const Eigen::Vector3d r = (1.0 + 0.5 * h * test::symmetricUnit (rng)) * d;
    const auto once = surface.project (r);
    ASSERT_TRUE (once.valid ());
    const auto twice = surface.project (once.point);
    EXPECT_LT ((twice.point - once.point).norm (), 1e-6 * h) << "query " << i;
    EXPECT_NEAR (once.point.norm (), 1.0, 0.1 * h);
  }
}

TEST (MLSSurface, RefusesBadSetups)
{
  MLSSurface<pcl::PointXYZ> surface;
  mls::MLSParameters params;
  params.h = 0.1;
  surface.setParameters (params);
  EXPECT_FALSE (surface.initCompute ()); // no cloud
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  cloud->push_back (pcl::PointXYZ (0, 0, 0));
  cloud->push_back (pcl::PointXYZ (std::numeric_limits<float>::quiet_NaN (), 0, 0));
  surface.setInputCloud (cloud);
  EXPECT_FALSE (surface.initCompute ()); // fewer than 3 finite points
  params.h = -1.0;
  surface.setParameters (params);
  surface.setInputCloud (toCloud (test::samplePlane (0.05, 0.5, 0.0, 1)));
  EXPECT_FALSE (surface.initCompute ());
  std::vector<Eigen::Vector3d> queries (3, Eigen::Vector3d::Zero ());
  EXPECT_FALSE (surface.projectAll (queries, [] (std::size_t, const mls::MLSResult&) {}));
}

TEST (MLSSmoothing, OutputIsBitIdenticalForOneAndTwoThreads)
{
  PCL_PPSS_REQUIRE_DATA ();
  const auto bunny = test::loadCloud ("bunny.pcd");
  const double h = 2.0 * estimatePointSpacing (*bunny);
  const auto one = smooth<pcl::PointNormal> (bunny, h, 1);
  const auto two = smooth<pcl::PointNormal> (bunny, h, 2);
  ASSERT_EQ (one.size (), two.size ());
  ASSERT_GT (one.size (), bunny->size () * 99 / 100);
  EXPECT_EQ (std::memcmp (one.data (), two.data (), one.size () * sizeof (pcl::PointNormal)), 0);
}

TEST (MLSSmoothing, SmoothedBunnyLiesOnTheMesh)
{
  PCL_PPSS_REQUIRE_DATA ();
  const auto bunny = test::loadCloud ("bunny.pcd");
  pcl::PolygonMesh polygon_mesh;
  ASSERT_EQ (pcl::io::loadPLYFile (test::dataPath ("bunny.ply"), polygon_mesh), 0);
  eval::TriangleMesh mesh;
  ASSERT_TRUE (eval::fromPolygonMesh (polygon_mesh, mesh));
  const eval::TriangleMeshDistance distance (mesh);
  const double diagonal = eval::boundingBoxDiagonal (mesh);

  const double h = 2.0 * estimatePointSpacing (*bunny);
  MLSSmoothing<pcl::PointXYZ, pcl::PointNormal> smoothing;
  smoothing.setInputCloud (bunny);
  smoothing.setGaussianWidth (h);
  pcl::PointCloud<pcl::PointNormal> out;
  smoothing.process (out);
  // Every plane search ends at a minimum, also where the Hessian of Eq. (1) is indefinite (thin,
  // strongly curved parts: a plain gradient fallback left 22 points at the round cap here).
  EXPECT_EQ (smoothing.getStatusCounts ()[static_cast<std::size_t> (mls::ProjectionStatus::NotConverged)], 0u);
  EXPECT_EQ (out.size (), bunny->size ());
  std::vector<Eigen::Vector3d> points;
  for (const auto& p : out)
    points.emplace_back (p.x, p.y, p.z);
  const auto stats = eval::meshAccuracy (points, distance);
  // Measured 1.77e-4 (mean) and 2.5e-4 (RMS) of the diagonal when this test was written, against
  // 2.88e-4 and 7.7e-4 for PCL's own fit at the same kernel (bench/mls_bench). The mesh is the scan
  // itself, so this is how far smoothing moves the points off it.
  EXPECT_LT (stats.mean / diagonal, 2.0e-4);
  EXPECT_LT (stats.rms / diagonal, 3.0e-4);
}

TEST (MLSSmoothing, NonFinitePointsAreSkippedAndCounted)
{
  auto cloud = toCloud (test::samplePlane (0.05, 0.5, 0.0, 4));
  const std::size_t finite = cloud->size ();
  const float nan = std::numeric_limits<float>::quiet_NaN ();
  cloud->insert (cloud->begin () + 5, pcl::PointXYZ (nan, 0, 0));
  cloud->push_back (pcl::PointXYZ (0, std::numeric_limits<float>::infinity (), 0));
  cloud->is_dense = false;
  MLSSmoothing<pcl::PointXYZ, pcl::PointNormal> smoothing;
  smoothing.setInputCloud (cloud);
  smoothing.setGaussianWidth (0.1);
  pcl::PointCloud<pcl::PointNormal> out;
  smoothing.process (out);
  EXPECT_EQ (smoothing.getSkippedNonFiniteCount (), 2u);
  EXPECT_EQ (out.size (), finite);
  EXPECT_TRUE (out.is_dense);
  const auto& map = smoothing.getCorrespondingIndices ();
  ASSERT_EQ (map.size (), out.size ());
  EXPECT_EQ (map[5], 6); // the NaN at index 5 left no output point
  for (const auto& p : out)
    EXPECT_NEAR (p.z, 0.0f, 1e-6f);
}

TEST (MLSSmoothing, IndicesFieldsAndNormalsFollowPCLConventions)
{
  const auto samples = test::sampleSphereCap (1.0, 0.05, 0.6, 0.0, 5);
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGB>> ();
  for (std::size_t i = 0; i < samples.size (); ++i)
  {
    pcl::PointXYZRGB p (static_cast<std::uint8_t> (i % 251), 7, 9);
    p.getVector3fMap () = samples.positions[i].cast<float> ();
    cloud->push_back (p);
  }
  cloud->sensor_origin_ = Eigen::Vector4f (0, 0, 5, 0); // outside the sphere, above the cap
  auto indices = pcl::make_shared<pcl::Indices> ();
  for (std::size_t i = 0; i < cloud->size (); i += 3)
    indices->push_back (static_cast<pcl::index_t> (i));
  MLSSmoothing<pcl::PointXYZRGB, pcl::PointXYZRGBNormal> smoothing;
  smoothing.setInputCloud (cloud);
  smoothing.setIndices (indices);
  smoothing.setGaussianWidth (0.1);
  smoothing.setCurvatureField (CurvatureField::MeanCurvature);
  pcl::PointCloud<pcl::PointXYZRGBNormal> out;
  smoothing.process (out);
  ASSERT_EQ (out.size (), indices->size ());
  const auto& map = smoothing.getCorrespondingIndices ();
  for (std::size_t i = 0; i < out.size (); ++i)
  {
    EXPECT_EQ (map[i], (*indices)[i]);
    EXPECT_EQ (out[i].r, (*cloud)[map[i]].r); // fields of the input are kept
    EXPECT_EQ (out[i].g, 7);
    const Eigen::Vector3f n = out[i].getNormalVector3fMap ();
    const Eigen::Vector3f p = out[i].getVector3fMap ();
    EXPECT_GT (n.dot (p.normalized ()), 0.999f); // towards the sensor: outward here
    // Only points whose 3h ball is inside the sampled cap see the whole sphere around them.
    if (std::hypot (p.x (), p.y ()) < 0.25f)
    {
      EXPECT_NEAR (out[i].curvature, 1.0f, 0.02f);
    }
  }
}

TEST (MLSSmoothing, BadInputGivesAnEmptyOutputAndNoCrash)
{
  MLSSmoothing<pcl::PointXYZ, pcl::PointNormal> smoothing;
  pcl::PointCloud<pcl::PointNormal> out;
  smoothing.process (out); // no input at all
  EXPECT_TRUE (out.empty ());
  smoothing.setInputCloud (pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ());
  smoothing.process (out); // empty input
  EXPECT_TRUE (out.empty ());

  auto line = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  for (int i = 0; i < 100; ++i)
    line->push_back (pcl::PointXYZ (0.01f * static_cast<float> (i), 0.0f, 0.0f));
  smoothing.setInputCloud (line);
  smoothing.setGaussianWidth (0.05);
  smoothing.process (out); // collinear: no surface
  EXPECT_TRUE (out.empty ());
  EXPECT_EQ (smoothing.getStatusCounts ()[static_cast<std::size_t> (mls::ProjectionStatus::Degenerate)], 100u);

  smoothing.setGaussianWidth (0.0); // derive h from the data: the line has a spacing, still no surface
  smoothing.process (out);
  EXPECT_TRUE (out.empty ());
  EXPECT_GT (smoothing.getUsedGaussianWidth (), 0.0);

  smoothing.setGaussianWidth (0.05);
  smoothing.setPolynomialOrder (9); // out of range
  smoothing.setInputCloud (toCloud (test::samplePlane (0.05, 0.5, 0.0, 4)));
  smoothing.process (out);
  EXPECT_TRUE (out.empty ());
}

TEST (MLSSmoothing, InputNormalsDecideTheOrientation)
{
  // The sensor origin is above the plane, the input's normals point down: the input's normals win,
  // point by point, and a point without a finite normal falls back to the sensor origin.
  const auto samples = test::samplePlane (0.05, 0.5, 0.0, 8);
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointNormal>> ();
  for (const auto& x : samples.positions)
  {
    pcl::PointNormal p;
    p.getVector3fMap () = x.cast<float> ();
    p.getNormalVector3fMap () = Eigen::Vector3f (0.1f, 0.0f, -1.0f);
    cloud->push_back (p);
  }
  (*cloud)[0].normal_x = std::numeric_limits<float>::quiet_NaN ();
  cloud->sensor_origin_ = Eigen::Vector4f (0, 0, 10, 0);
  MLSSmoothing<pcl::PointNormal, pcl::PointNormal> smoothing;
  smoothing.setInputCloud (cloud);
  smoothing.setGaussianWidth (0.1);
  pcl::PointCloud<pcl::PointNormal> out;
  smoothing.process (out);
  ASSERT_EQ (out.size (), cloud->size ());
  EXPECT_GT (out[0].normal_z, 0.999f);
  for (std::size_t i = 1; i < out.size (); ++i)
    EXPECT_LT (out[i].normal_z, -0.999f) << i;
}
