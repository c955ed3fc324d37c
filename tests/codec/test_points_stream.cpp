// SPDX-License-Identifier: BSD-3-Clause
// Format 7, a bound on the input points (codec::ErrorBound::Points): every input point within e D of a
// decoded point in max norm, exact at the cloud's own grid, duplicates kept on request, a prefix without
// the points chunk decoding to the surface, corruption and misuse refused, surface-mode streams unchanged.
#include <pcl_ppss/codec/detail/stream_encoder.h>
#include <pcl_ppss/codec/detail/stream_format.h>
#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/mls/point_spacing.h>
#include <pcl_ppss/ppss_codec.h>

#include "test_data.h"

#include <pcl/kdtree/kdtree_flann.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <tuple>

using namespace pcl_ppss;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

/** A unit sphere, 3000 points, radial noise \a noise, rounded to multiples of \a grid when > 0. */
Cloud::Ptr
noisySphere (double noise, double grid = 0.0)
{
  Cloud::Ptr cloud (new Cloud);
  std::mt19937_64 rng (7);
  std::normal_distribution<double> normal (0.0, 1.0);
  for (int i = 0; i < 3000; ++i)
  {
    Eigen::Vector3d p (normal (rng), normal (rng), normal (rng));
    p = p.normalized () * (1.0 + noise * normal (rng));
    if (grid > 0.0)
      p = (p / grid).array ().round ().matrix () * grid;
    cloud->push_back (
      pcl::PointXYZ (static_cast<float> (p.x ()), static_cast<float> (p.y ()), static_cast<float> (p.z ())));
  }
  return cloud;
}

codec::EncoderOptions
pointsOptions (double e)
{
  codec::EncoderOptions options;
  options.error_bound = e;
  options.bound = codec::ErrorBound::Points;
  options.threads = 2;
  return options;
}

double
diagonalOf (const Cloud& cloud)
{
  Eigen::Vector3f lo = cloud[0].getVector3fMap (), hi = lo;
  for (const auto& p : cloud)
  {
    lo = lo.cwiseMin (p.getVector3fMap ());
    hi = hi.cwiseMax (p.getVector3fMap ());
  }
  return (hi - lo).cast<double> ().norm ();
}

/** The largest over \a input (every \a stride-th point) of the max-norm distance to the nearest decoded
 * point in max norm. */
double
worstMaxNormError (const Cloud& input, const std::vector<Eigen::Vector3f>& decoded, double bound,
                   std::size_t stride = 1)
{
  Cloud::Ptr cloud (new Cloud);
  for (const auto& p : decoded)
    cloud->push_back (pcl::PointXYZ (p.x (), p.y (), p.z ()));
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (cloud);
  double worst = 0.0;
  std::vector<int> indices;
  std::vector<float> distances;
  for (std::size_t k = 0; k < input.size (); k += stride)
  {
    const pcl::PointXYZ& p = input[k];
    double best = std::numeric_limits<double>::infinity ();
    if (tree.radiusSearch (p, static_cast<float> (2.0 * std::sqrt (3.0) * bound), indices, distances) > 0)
      for (const int i : indices)
        best = std::min (
          best, static_cast<double> (((*cloud)[i].getVector3fMap () - p.getVector3fMap ()).cwiseAbs ().maxCoeff ()));
    worst = std::max (worst, best);
  }
  return worst;
}

struct Coded
{
  std::vector<std::uint8_t> stream;
  refine::Hierarchy reconstruction;
  codec::CodecStatistics statistics;
};

Coded
encodeOrFail (const Cloud::Ptr& cloud, const codec::EncoderOptions& options)
{
  Coded coded;
  std::string error;
  EXPECT_TRUE (codec::encodePointSet (cloud, options, coded.stream, coded.reconstruction, coded.statistics, error))
    << error;
  return coded;
}

bool
decodePoints (const std::vector<std::uint8_t>& stream, std::size_t size, codec::DecodedPoints& points,
              codec::CodecStatistics& statistics, std::string& error, unsigned int threads = 2)
{
  codec::DecoderOptions options;
  options.threads = threads;
  refine::Hierarchy surface;
  codec::DecodedAttributes attributes;
  return codec::decodePointSet (stream.data (), size, options, surface, attributes, points, statistics, error);
}

} // namespace

TEST (PointsStream, EveryInputPointIsWithinTheBoundInMaxNorm)
{
  const Cloud::Ptr sphere = noisySphere (0.01);
  const double diagonal = diagonalOf (*sphere);
  for (const double e : {3e-3, 3e-4})
  {
    const Coded coded = encodeOrFail (sphere, pointsOptions (e));
    EXPECT_EQ (coded.stream[4], codec::stream_version);
    codec::DecodedPoints points;
    codec::CodecStatistics statistics;
    std::string error;
    ASSERT_TRUE (decodePoints (coded.stream, coded.stream.size (), points, statistics, error)) << error;
    ASSERT_TRUE (points.present);
    EXPECT_EQ (points.positions.size (), coded.statistics.points_count);
    EXPECT_EQ (statistics.points_bytes, coded.statistics.points_bytes);
    EXPECT_EQ (statistics.total_bytes, coded.stream.size ());
    // The bound, plus half a float's spacing at the sphere's scale (the output is float).
    EXPECT_LE (worstMaxNormError (*sphere, points.positions, e * diagonal), e * diagonal + 1e-7) << e;
    EXPECT_LE (points.positions.size (), sphere->size ());
    ASSERT_EQ (points.normals.size (), points.positions.size ());
  }
}

TEST (PointsStream, ThePointsNormalsAreTheirOwnPlanesOrientedByTheSurface)
{
  // The sphere's normals are radial; the points' come from their own neighbours, their sign from the
  // nearest surface point's, with the default surface (a sparse preview) and a finer one.
  const Cloud::Ptr sphere = noisySphere (0.01);
  for (const double base_scale : {0.0, 1.0})
  {
    codec::EncoderOptions options = pointsOptions (1e-3);
    options.base_scale = base_scale;
    const Coded coded = encodeOrFail (sphere, options);
    codec::DecodedPoints points;
    codec::CodecStatistics statistics;
    std::string error;
    ASSERT_TRUE (decodePoints (coded.stream, coded.stream.size (), points, statistics, error)) << error;
    ASSERT_EQ (points.normals.size (), points.positions.size ());
    ASSERT_EQ (points.nearest.size (), points.positions.size ());
    std::size_t radial = 0;
    for (std::size_t i = 0; i < points.positions.size (); ++i)
    {
      EXPECT_NEAR (points.normals[i].norm (), 1.0f, 1e-4f) << i;
      EXPECT_GT (points.normals[i].dot (coded.reconstruction.normals[points.nearest[i]]), 0.0f) << i;
      radial += std::abs (points.normals[i].dot (points.positions[i].normalized ())) > 0.95f ? 1 : 0;
    }
    EXPECT_GT (radial, points.positions.size () * 98 / 100) << base_scale;
  }
}

TEST (PointsStream, ATighterBoundCostsMoreAndHoldsTighter)
{
  const Cloud::Ptr sphere = noisySphere (0.01);
  const Coded coarse = encodeOrFail (sphere, pointsOptions (1e-3));
  const Coded fine = encodeOrFail (sphere, pointsOptions (1e-4));
  EXPECT_GT (fine.statistics.points_bytes, coarse.statistics.points_bytes);
  EXPECT_LT (fine.statistics.point_step, coarse.statistics.point_step);
  EXPECT_GE (fine.statistics.points_cells, coarse.statistics.points_cells);
}

TEST (PointsStream, ACloudOnItsOwnGridDecodesToItsOwnPoints)
{
  const double grid = 1.0 / 1024.0; // exact in float
  const Cloud::Ptr sphere = noisySphere (0.01, grid);
  codec::EncoderOptions options = pointsOptions (1e-3);
  options.point_step = grid;
  options.keep_duplicates = true;
  const Coded coded = encodeOrFail (sphere, options);
  codec::DecodedPoints points;
  codec::CodecStatistics statistics;
  std::string error;
  ASSERT_TRUE (decodePoints (coded.stream, coded.stream.size (), points, statistics, error)) << error;
  ASSERT_EQ (points.positions.size (), sphere->size ()); // duplicates kept
  std::multiset<std::tuple<float, float, float>> in, out;
  for (const auto& p : *sphere)
    in.emplace (p.x, p.y, p.z);
  for (const auto& p : points.positions)
    out.emplace (p.x (), p.y (), p.z ());
  EXPECT_TRUE (in == out);
}

TEST (PointsStream, DuplicatesAreMergedUnlessKept)
{
  Cloud::Ptr doubled = noisySphere (0.01);
  const std::size_t n = doubled->size ();
  for (std::size_t i = 0; i < n; i += 3)
    doubled->push_back ((*doubled)[i]);
  codec::EncoderOptions options = pointsOptions (1e-4);
  const Coded merged = encodeOrFail (doubled, options);
  options.keep_duplicates = true;
  const Coded kept = encodeOrFail (doubled, options);
  EXPECT_EQ (kept.statistics.points_count, doubled->size ());
  EXPECT_EQ (merged.statistics.points_count, merged.statistics.points_cells);
  EXPECT_LT (merged.statistics.points_count, doubled->size ());
  EXPECT_GT (kept.statistics.points_bytes, merged.statistics.points_bytes);
}

TEST (PointsStream, APrefixWithoutThePointsChunkDecodesToTheSurface)
{
  const Cloud::Ptr sphere = noisySphere (0.01);
  const Coded coded = encodeOrFail (sphere, pointsOptions (1e-3));
  const std::size_t surface_bytes = coded.stream.size () - coded.statistics.points_bytes;
  for (const std::size_t size : {surface_bytes, surface_bytes + 5, coded.stream.size () - 1})
  {
    codec::DecodedPoints points;
    codec::CodecStatistics statistics;
    std::string error;
    ASSERT_TRUE (decodePoints (coded.stream, size, points, statistics, error)) << error;
    EXPECT_FALSE (points.present) << size;
    EXPECT_TRUE (statistics.truncated) << size;
  }
  // The surface of the whole stream is the encoder's reconstruction, with or without the points.
  codec::DecoderOptions surface_only;
  surface_only.points_layer = false;
  refine::Hierarchy surface;
  codec::CodecStatistics statistics;
  std::string error;
  ASSERT_TRUE (
    codec::decodePointSet (coded.stream.data (), coded.stream.size (), surface_only, surface, statistics, error))
    << error;
  ASSERT_EQ (surface.points.size (), coded.reconstruction.points.size ());
  for (std::size_t i = 0; i < surface.points.size (); ++i)
    ASSERT_EQ (surface.points[i].getVector3fMap (), coded.reconstruction.points[i].getVector3fMap ()) << i;
}

TEST (PointsStream, TheSameBytesAndPointsForOneAndTwoThreads)
{
  const Cloud::Ptr sphere = noisySphere (0.01);
  codec::EncoderOptions options = pointsOptions (3e-4);
  options.threads = 1;
  const Coded one = encodeOrFail (sphere, options);
  options.threads = 2;
  const Coded two = encodeOrFail (sphere, options);
  EXPECT_EQ (one.stream, two.stream);
  codec::DecodedPoints a, b;
  codec::CodecStatistics statistics;
  std::string error;
  ASSERT_TRUE (decodePoints (one.stream, one.stream.size (), a, statistics, error, 1)) << error;
  ASSERT_TRUE (decodePoints (one.stream, one.stream.size (), b, statistics, error, 2)) << error;
  EXPECT_EQ (a.positions, b.positions);
  EXPECT_EQ (a.normals, b.normals);
}

TEST (PointsStream, ACorruptPointsChunkIsRefused)
{
  const Cloud::Ptr sphere = noisySphere (0.01);
  const Coded coded = encodeOrFail (sphere, pointsOptions (1e-3));
  const std::size_t start = coded.stream.size () - coded.statistics.points_bytes;
  for (const std::size_t at : {start + codec::detail::chunk_overhead, coded.stream.size () - 1})
  {
    std::vector<std::uint8_t> bad = coded.stream;
    bad[at] ^= 0x04;
    codec::DecodedPoints points;
    codec::CodecStatistics statistics;
    std::string error;
    EXPECT_FALSE (decodePoints (bad, bad.size (), points, statistics, error)) << at;
    EXPECT_NE (error.find ("points chunk"), std::string::npos) << error;
  }
}

TEST (PointsStream, MisuseIsRefusedWithAReason)
{
  const Cloud::Ptr sphere = noisySphere (0.01);
  codec::EncoderOptions options = pointsOptions (1e-3);
  options.schedule = codec::LevelSchedule::Uniform;
  std::vector<std::uint8_t> stream;
  refine::Hierarchy reconstruction;
  codec::CodecStatistics statistics;
  std::string error;
  EXPECT_FALSE (codec::encodePointSet (sphere, options, stream, reconstruction, statistics, error));
  EXPECT_NE (error.find ("local schedule"), std::string::npos) << error;
  options = pointsOptions (1e-3);
  options.point_step = -1.0;
  EXPECT_FALSE (codec::encodePointSet (sphere, options, stream, reconstruction, statistics, error));
  // Level gains do not apply to the points: a clear error, and the surface alone still filters.
  const Coded coded = encodeOrFail (sphere, pointsOptions (1e-3));
  codec::DecoderOptions gains;
  gains.level_gains = {1.0, 0.0};
  codec::DecodedAttributes attributes;
  codec::DecodedPoints points;
  EXPECT_FALSE (codec::decodePointSet (coded.stream.data (), coded.stream.size (), gains, reconstruction, attributes,
                                       points, statistics, error));
  EXPECT_NE (error.find ("level gains"), std::string::npos) << error;
  gains.points_layer = false;
  EXPECT_TRUE (codec::decodePointSet (coded.stream.data (), coded.stream.size (), gains, reconstruction, attributes,
                                      points, statistics, error))
    << error;
}

TEST (PointsStream, SurfaceModeStreamsStayFormat6)
{
  const Cloud::Ptr sphere = noisySphere (0.01);
  codec::EncoderOptions options = pointsOptions (1e-3);
  options.bound = codec::ErrorBound::Surface;
  const Coded coded = encodeOrFail (sphere, options);
  EXPECT_EQ (coded.stream[4], codec::stream_version);
  EXPECT_EQ (coded.statistics.points_bytes, 0u);
}

TEST (PointsStream, ThePclCodecReturnsThePointsOrTheSurface)
{
  const Cloud::Ptr sphere = noisySphere (0.01);
  PPSSCodec<pcl::PointXYZ> codec;
  codec.setErrorBound (1e-3);
  codec.setErrorTarget (codec::ErrorBound::Points);
  std::vector<std::uint8_t> stream;
  ASSERT_TRUE (codec.encode (*sphere, stream)) << codec.getErrorMessage ();
  pcl::PointCloud<pcl::PointNormal> points, surface;
  ASSERT_TRUE (codec.decode (stream.data (), stream.size (), points)) << codec.getErrorMessage ();
  EXPECT_EQ (points.size (), codec.getStatistics ().points_count);
  EXPECT_TRUE (codec.getDecodedPoints ().present);
  codec.setDecodePoints (false);
  ASSERT_TRUE (codec.decode (stream.data (), stream.size (), surface)) << codec.getErrorMessage ();
  EXPECT_FALSE (codec.getDecodedPoints ().present);
  EXPECT_EQ (surface.size (), codec.getHierarchy ().points.size ());
}

TEST (PointsStream, OffSurfacePointsAreCounted)
{
  // A clean sphere with 1% of its points pushed far off it (beyond the fits' reach): those are off the
  // surface, and few others.
  Cloud::Ptr cloud = noisySphere (0.002);
  const std::size_t n = cloud->size ();
  for (std::size_t i = 0; i < n; i += 100)
    (*cloud)[i].getVector3fMap () *= 1.6f;
  const Coded coded = encodeOrFail (cloud, pointsOptions (3e-4));
  EXPECT_GE (coded.statistics.off_surface_points, n / 100 - 5); // two outliers may fit each other
  EXPECT_LE (coded.statistics.off_surface_points, n / 100 + n / 50);
}

TEST (PointsStream, TheBoundHoldsOnEveryBundledCloud)
{
  PCL_PPSS_REQUIRE_DATA ();
  for (const char* name : {"bunny_small.pcd", "fandisk.pcd", "bunny.pcd", "horse.pcd", "kinect_table_scene.pcd",
                           "rgbd_learn10.pcd", "terrain_fsite8.pcd", "room_scan2.pcd"})
  {
    const Cloud::Ptr loaded = test::loadCloud<pcl::PointXYZ> (name);
    Cloud::Ptr finite (new Cloud);
    for (const auto& p : *loaded)
      if (pcl::isFinite (p))
        finite->push_back (p);
    const double e = 1e-4, bound = e * diagonalOf (*finite);
    PPSSCodec<pcl::PointXYZ> codec;
    codec.setErrorBound (e);
    codec.setErrorTarget (codec::ErrorBound::Points);
    std::vector<std::uint8_t> stream;
    ASSERT_TRUE (codec.encode (*loaded, stream)) << name << ": " << codec.getErrorMessage ();
    Cloud decoded;
    ASSERT_TRUE (codec.decode (stream.data (), stream.size (), decoded)) << name << ": " << codec.getErrorMessage ();
    ASSERT_TRUE (codec.getDecodedPoints ().present) << name;
    // The bound, plus half a float's spacing at the cloud's largest coordinate (the output is float).
    double largest = 0.0;
    for (const auto& p : *finite)
      largest = std::max (largest, static_cast<double> (p.getVector3fMap ().cwiseAbs ().maxCoeff ()));
    const double slack = 0.5 * largest * std::numeric_limits<float>::epsilon ();
    const std::size_t stride = 1 + finite->size () / 20000; // 20,000 of its points checked
    EXPECT_LE (worstMaxNormError (*finite, codec.getDecodedPoints ().positions, bound, stride), bound + slack) << name;
  }
}

TEST (PointsStream, FirstPointPerCubeKeepsTheLowestIndexOfEveryOccupiedCube)
{
  // Three parts, one beyond 2^21 cubes of the others (a hashed 21-bit key would merge some of its
  // cubes with theirs), with negative coordinates, in a shuffled order.
  Cloud cloud;
  std::mt19937_64 rng (3);
  std::uniform_real_distribution<double> unit (-1.0, 1.0);
  for (int i = 0; i < 3000; ++i)
  {
    const double far = (i % 3 == 2) ? 3e6 : (i % 3 == 1 ? -5.0 : 0.0);
    cloud.push_back (pcl::PointXYZ (static_cast<float> (far + unit (rng)), static_cast<float> (unit (rng)),
                                    static_cast<float> (unit (rng))));
  }
  const double side = 0.25;
  const auto cubeOf = [&] (std::size_t i) {
    const Eigen::Vector3d p = cloud[i].getVector3fMap ().cast<double> () / side;
    return std::make_tuple (std::floor (p.x ()), std::floor (p.y ()), std::floor (p.z ()));
  };
  std::map<std::tuple<double, double, double>, std::size_t> lowest;
  for (std::size_t i = 0; i < cloud.size (); ++i)
    lowest.emplace (cubeOf (i), i); // keeps the first, the lowest index
  std::vector<std::size_t> expected;
  for (const auto& entry : lowest)
    expected.push_back (entry.second);
  std::sort (expected.begin (), expected.end ());
  EXPECT_EQ (codec::detail::firstPointPerCube (cloud, side), expected);
  EXPECT_GT (expected.size (), 300u); // the test means something: most cubes hold one of many points
  EXPECT_LT (expected.size (), cloud.size ());
}

TEST (PointsStream, AWidePreviewsBasePointsComeFromTheWholeCloudAndStayApart)
{
  // Above largest_undecimated_base_scale the sampler tests a subset of R; its picks must map back to
  // R's own points. The base points are more than h apart (Sec. 4.2), less their grid's rounding.
  Cloud::Ptr sphere (new Cloud);
  std::mt19937_64 rng (5);
  std::normal_distribution<double> normal (0.0, 1.0);
  for (int i = 0; i < 40000; ++i)
  {
    const Eigen::Vector3d p = Eigen::Vector3d (normal (rng), normal (rng), normal (rng)).normalized ();
    sphere->push_back (
      pcl::PointXYZ (static_cast<float> (p.x ()), static_cast<float> (p.y ()), static_cast<float> (p.z ())));
  }
  codec::EncoderOptions options = pointsOptions (1e-3);
  options.base_scale = 2.0 * codec::largest_undecimated_base_scale;
  const Coded coded = encodeOrFail (sphere, options);
  ASSERT_GE (coded.reconstruction.levelCount (), 1);
  std::vector<Eigen::Vector3d> base;
  for (std::size_t i = 0; i < coded.reconstruction.prefixSize (0); ++i)
    base.push_back (coded.reconstruction.points[i].getVector3fMap ().cast<double> ());
  ASSERT_GE (base.size (), 20u);
  const double h =
    codec::default_base_width_over_spacing * mls::estimateSurfaceSpacing (*sphere, 1) * options.base_scale;
  const double rounding = 2.0 * std::sqrt (3.0) * options.error_bound * diagonalOf (*sphere);
  double closest = std::numeric_limits<double>::infinity ();
  for (std::size_t i = 0; i < base.size (); ++i)
    for (std::size_t j = i + 1; j < base.size (); ++j)
      closest = std::min (closest, (base[i] - base[j]).norm ());
  EXPECT_GT (closest, 0.99 * h - rounding) << base.size () << " base points";
  // And they cover the sphere: every input point within 3 h of one.
  double farthest = 0.0;
  for (std::size_t k = 0; k < sphere->size (); k += 97)
  {
    double nearest = std::numeric_limits<double>::infinity ();
    for (const auto& b : base)
      nearest = std::min (nearest, ((*sphere)[k].getVector3fMap ().cast<double> () - b).norm ());
    farthest = std::max (farthest, nearest);
  }
  EXPECT_LT (farthest, 3.0 * h);
}

TEST (PointsStream, AnOrganizedFrameIsCodedAsItsDepthImageWithinTheBound)
{
  PCL_PPSS_REQUIRE_DATA ();
  // The Kinect frame is organized (640 x 480, NaN where no depth): its points are a depth image whose
  // pixel rays a pinhole model reproduces to 8.7e-6 D.
  const Cloud::Ptr frame = test::loadCloud<pcl::PointXYZ> ("kinect_table_scene.pcd");
  ASSERT_GT (frame->height, 1u);
  Cloud::Ptr finite (new Cloud);
  for (const auto& p : *frame)
    if (pcl::isFinite (p))
      finite->push_back (p);
  const double diagonal = diagonalOf (*finite);
  for (const double e : {1e-4, 3e-6})
  {
    PPSSCodec<pcl::PointXYZ> codec;
    codec.setErrorBound (e);
    codec.setErrorTarget (codec::ErrorBound::Points);
    std::vector<std::uint8_t> stream;
    ASSERT_TRUE (codec.encode (*frame, stream)) << codec.getErrorMessage ();
    const codec::CodecStatistics coded = codec.getStatistics ();
    // Below the pinhole model's residual the octree holds the bound instead.
    EXPECT_EQ (coded.points_image, e > 1e-5) << e;
    Cloud decoded;
    ASSERT_TRUE (codec.decode (stream.data (), stream.size (), decoded)) << codec.getErrorMessage ();
    EXPECT_EQ (codec.getStatistics ().points_image, coded.points_image);
    const std::vector<Eigen::Vector3f>& points = codec.getDecodedPoints ().positions;
    const double bound = e * diagonal, slack = 0.5 * 4.0 * std::numeric_limits<float>::epsilon ();
    EXPECT_LE (worstMaxNormError (*finite, points, bound, 3), bound + slack);
    if (e > 1e-5)
    {
      // The same points without their pixels (an unorganized cloud) take the octree, at more bytes.
      PPSSCodec<pcl::PointXYZ> plain;
      plain.setErrorBound (e);
      plain.setErrorTarget (codec::ErrorBound::Points);
      std::vector<std::uint8_t> octree;
      ASSERT_TRUE (plain.encode (*finite, octree)) << plain.getErrorMessage ();
      EXPECT_FALSE (plain.getStatistics ().points_image);
      EXPECT_LT (coded.points_bytes, plain.getStatistics ().points_bytes);
    }
  }
}

TEST (PointsStream, ADepthImagesNormalsAreItsPlanesFromThePixelNeighbours)
{
  // An organized 160 x 120 frame of a pinhole camera (fx = fy = 131.25) looking at the plane
  // z = 1 + 0.3 x, depths on 1 mm steps: each decoded point's normal is the plane's, (-0.3, 0, 1)
  // normalized, up to the depth steps' roughness, from its pixel neighbours alone.
  Cloud::Ptr frame (new Cloud (160, 120));
  for (std::uint32_t v = 0; v < 120; ++v)
    for (std::uint32_t u = 0; u < 160; ++u)
    {
      const double rx = (u - 79.5) / 131.25, ry = (v - 59.5) / 131.25;
      const double z = std::round (1.0 / (1.0 - 0.3 * rx) / 1e-3) * 1e-3;
      (*frame) (u, v) =
        pcl::PointXYZ (static_cast<float> (rx * z), static_cast<float> (ry * z), static_cast<float> (z));
    }
  PPSSCodec<pcl::PointXYZ> codec;
  codec.setErrorBound (1e-5);
  codec.setErrorTarget (codec::ErrorBound::Points);
  std::vector<std::uint8_t> stream;
  ASSERT_TRUE (codec.encode (*frame, stream)) << codec.getErrorMessage ();
  ASSERT_TRUE (codec.getStatistics ().points_image);
  pcl::PointCloud<pcl::PointNormal> decoded;
  ASSERT_TRUE (codec.decode (stream.data (), stream.size (), decoded)) << codec.getErrorMessage ();
  ASSERT_EQ (decoded.size (), frame->size ());
  const Eigen::Vector3f plane = Eigen::Vector3f (-0.3f, 0.0f, 1.0f).normalized ();
  std::vector<double> angles;
  for (const auto& p : decoded)
    angles.push_back (std::acos (std::min (1.0f, std::abs (p.getNormalVector3fMap ().normalized ().dot (plane)))));
  std::sort (angles.begin (), angles.end ());
  const double degree = M_PI / 180.0;
  EXPECT_LT (angles[angles.size () / 2], 3.0 * degree);
  EXPECT_LT (angles[angles.size () * 95 / 100], 10.0 * degree);
}
