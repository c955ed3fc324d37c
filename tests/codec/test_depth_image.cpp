// SPDX-License-Identifier: BSD-3-Clause
// The depth-image coder of an RGB-D frame's points (codec/depth_image_coder.h).
#include <pcl_ppss/codec/depth_image_coder.h>

#include "test_data.h"

#include <pcl/common/point_tests.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

using namespace pcl_ppss;

namespace {

/** A 160 x 120 frame of a pinhole camera (fx = fy = 131.25, cx = 79.5, cy = 59.5) looking at a plane
 * z = 1 + 0.3 x and a sphere in front of it, depths rounded to \a quantum (a sensor's depth steps), no
 * point where the ray misses both or in a seeded sprinkle of dropouts; x and y computed in float as a
 * driver does. */
struct Frame
{
  std::vector<Eigen::Vector3f> points;
  codec::PixelGrid grid;
  codec::PinholeModel model{131.25, 131.25, 79.5, 59.5};
};

Frame
syntheticFrame (double quantum)
{
  Frame f;
  f.grid.width = 160;
  f.grid.height = 120;
  std::mt19937_64 rng (9);
  std::uniform_real_distribution<double> unit (0.0, 1.0);
  for (std::uint32_t v = 0; v < f.grid.height; ++v)
    for (std::uint32_t u = 0; u < f.grid.width; ++u)
    {
      const double rx = (u - f.model.cx) / f.model.fx, ry = (v - f.model.cy) / f.model.fy;
      double z = 1.0 / (1.0 - 0.3 * rx); // the plane along the ray (x = rx z)
      // The sphere of radius 0.2 about (0.1, 0, 0.8): the nearer root of |t r - c|^2 = R^2.
      const Eigen::Vector3d r (rx, ry, 1.0), c (0.1, 0.0, 0.8);
      const double b = r.dot (c), disc = b * b - r.squaredNorm () * (c.squaredNorm () - 0.04);
      if (disc >= 0.0)
        z = (b - std::sqrt (disc)) / r.squaredNorm ();
      if (unit (rng) < 0.05 || (u < 20 && v < 30))
        continue;
      const float zq = static_cast<float> (std::round (z / quantum) * quantum);
      f.points.emplace_back (static_cast<float> ((u - f.model.cx) * zq / f.model.fx),
                             static_cast<float> ((v - f.model.cy) * zq / f.model.fy), zq);
      f.grid.pixels.push_back (v * f.grid.width + u);
    }
  return f;
}

/** The largest over the points of \a f of the max-norm distance to the nearest decoded point among
 * those within 4 pixels of its own (the widest lattice stride). */
double
maxError (const Frame& f, const codec::DepthImagePoints& decoded)
{
  std::vector<int> at (std::size_t (f.grid.width) * f.grid.height, -1);
  for (std::size_t i = 0; i < decoded.pixels.size (); ++i)
    at[decoded.pixels[i]] = static_cast<int> (i);
  double worst = 0.0;
  for (std::size_t i = 0; i < f.points.size (); ++i)
  {
    const int u = int (f.grid.pixels[i] % f.grid.width), v = int (f.grid.pixels[i] / f.grid.width);
    double best = std::numeric_limits<double>::infinity ();
    for (int y = std::max (0, v - 4); y <= std::min (int (f.grid.height) - 1, v + 4); ++y)
      for (int x = std::max (0, u - 4); x <= std::min (int (f.grid.width) - 1, u + 4); ++x)
        if (const int j = at[std::size_t (y) * f.grid.width + std::size_t (x)]; j >= 0)
          best =
            std::min (best, (decoded.positions[std::size_t (j)] - f.points[i]).cast<double> ().cwiseAbs ().maxCoeff ());
    worst = std::max (worst, best);
  }
  return worst;
}

bool
roundTrip (const Frame& f, double bound, std::vector<std::uint8_t>& bytes, codec::DepthImagePoints& decoded)
{
  std::size_t count = 0;
  std::string why, error;
  if (!codec::encodeDepthImage (f.points, f.grid, bound, bytes, count, why))
  {
    ADD_FAILURE () << why;
    return false;
  }
  if (!codec::decodeDepthImage (bytes.data (), bytes.size (), f.points.size (), decoded, error))
  {
    ADD_FAILURE () << error;
    return false;
  }
  EXPECT_EQ (decoded.positions.size (), count);
  return true;
}

} // namespace

TEST (DepthImage, APinholeFitRecoversTheCamera)
{
  const Frame f = syntheticFrame (1e-3);
  codec::PinholeModel model;
  double residual = 0.0;
  ASSERT_TRUE (codec::fitPinhole (f.points, f.grid, model, residual));
  EXPECT_NEAR (model.fx, f.model.fx, 1e-3);
  EXPECT_NEAR (model.fy, f.model.fy, 1e-3);
  EXPECT_NEAR (model.cx, f.model.cx, 1e-4);
  EXPECT_NEAR (model.cy, f.model.cy, 1e-4);
  EXPECT_LT (residual, 1e-6); // float rounding of x and y only
}

TEST (DepthImage, EveryPointIsWithinTheBoundAndTheRateFallsWithIt)
{
  const Frame f = syntheticFrame (1e-3);
  std::size_t previous = std::numeric_limits<std::size_t>::max ();
  for (const double bound : {1e-6, 1e-4, 4e-4, 2e-3, 1e-2})
  {
    std::vector<std::uint8_t> bytes;
    codec::DepthImagePoints decoded;
    ASSERT_TRUE (roundTrip (f, bound, bytes, decoded));
    EXPECT_LE (maxError (f, decoded), bound) << bound;
    EXPECT_LE (bytes.size (), previous) << bound;
    previous = bytes.size ();
  }
}

TEST (DepthImage, BelowTheDepthStepTheDepthsComeBackExactly)
{
  const Frame f = syntheticFrame (1e-3);
  std::vector<std::uint8_t> bytes;
  codec::DepthImagePoints decoded;
  ASSERT_TRUE (roundTrip (f, 1e-6, bytes, decoded));
  // Every point is its own: no lattice point is within 1e-6 of another point.
  ASSERT_EQ (decoded.positions.size (), f.points.size ());
  EXPECT_EQ (decoded.pixels, f.grid.pixels); // raster order, as generated
  for (std::size_t i = 0; i < f.points.size (); ++i)
    ASSERT_EQ (decoded.positions[i].z (), f.points[i].z ()) << i;
  // A smooth scene's depth indices cost a few bits each, far below the 96 of three floats.
  EXPECT_LT (8.0 * bytes.size () / f.points.size (), 6.0);
}

TEST (DepthImage, AtACoarseBoundPointsOffALatticeAreLeftOutWhereTheLatticeCoversThem)
{
  // At 1 cm the frame's neighbours (0.8 cm apart at 1 m) cover each other: a lattice of stride > 1
  // decodes to fewer points, each input point still within the bound of one of them.
  const Frame f = syntheticFrame (1e-3);
  std::vector<std::uint8_t> bytes;
  codec::DepthImagePoints decoded;
  ASSERT_TRUE (roundTrip (f, 1e-2, bytes, decoded));
  EXPECT_LT (decoded.positions.size (), f.points.size () / 2);
  EXPECT_LE (maxError (f, decoded), 1e-2);
}

TEST (DepthImage, PointsThatAreNoDepthImageAreRefused)
{
  const Frame f = syntheticFrame (1e-3);
  std::vector<std::uint8_t> bytes;
  std::size_t count = 0;
  std::string why;
  Frame twice = f;
  twice.grid.pixels[1] = twice.grid.pixels[0];
  EXPECT_FALSE (codec::encodeDepthImage (twice.points, twice.grid, 1e-3, bytes, count, why));
  Frame outside = f;
  outside.grid.pixels.back () = outside.grid.width * outside.grid.height;
  EXPECT_FALSE (codec::encodeDepthImage (outside.points, outside.grid, 1e-3, bytes, count, why));
  Frame behind = f;
  behind.points[5].z () = -1.0f;
  EXPECT_FALSE (codec::encodeDepthImage (behind.points, behind.grid, 1e-3, bytes, count, why));
  Frame shuffled = f; // the points are not where their pixels' rays go
  std::mt19937_64 rng (4);
  std::shuffle (shuffled.grid.pixels.begin (), shuffled.grid.pixels.end (), rng);
  EXPECT_FALSE (codec::encodeDepthImage (shuffled.points, shuffled.grid, 1e-3, bytes, count, why));
  EXPECT_FALSE (why.empty ());
  Frame fewer = f;
  fewer.grid.pixels.pop_back ();
  EXPECT_FALSE (codec::encodeDepthImage (fewer.points, fewer.grid, 1e-3, bytes, count, why));
}

TEST (DepthImage, CorruptOrCutBytesAreRefusedWithoutACrash)
{
  const Frame f = syntheticFrame (1e-3);
  std::vector<std::uint8_t> bytes;
  std::string error;
  {
    codec::DepthImagePoints first;
    ASSERT_TRUE (roundTrip (f, 1e-4, bytes, first));
  }
  codec::DepthImagePoints decoded;
  for (std::size_t cut = 0; cut < bytes.size (); cut += 1 + bytes.size () / 200)
    EXPECT_FALSE (codec::decodeDepthImage (bytes.data (), cut, f.points.size (), decoded, error)) << cut;
  EXPECT_FALSE (codec::decodeDepthImage (bytes.data (), bytes.size (), f.points.size () - 1, decoded, error));
  std::mt19937_64 rng (12);
  for (int trial = 0; trial < 200; ++trial)
  {
    std::vector<std::uint8_t> flipped = bytes;
    flipped[rng () % flipped.size ()] ^= static_cast<std::uint8_t> (1u << (rng () % 8));
    if (codec::decodeDepthImage (flipped.data (), flipped.size (), f.points.size (), decoded, error))
    {
      EXPECT_LE (decoded.positions.size (), f.points.size ());
    }
  }
}

TEST (DepthImage, AKinectFrameRoundTripsWithinTheBound)
{
  pcl::PointCloud<pcl::PointXYZ> frame;
  ASSERT_EQ (pcl::io::loadPCDFile (test::dataPath ("kinect_table_scene.pcd"), frame), 0);
  ASSERT_GT (frame.height, 1u);
  Frame f;
  f.grid.width = frame.width;
  f.grid.height = frame.height;
  for (std::size_t i = 0; i < frame.size (); ++i)
    if (pcl::isFinite (frame[i]))
    {
      f.points.push_back (frame[i].getVector3fMap ());
      f.grid.pixels.push_back (static_cast<std::uint32_t> (i));
    }
  for (const double bound : {1e-4, 1e-3})
  {
    std::vector<std::uint8_t> bytes;
    codec::DepthImagePoints decoded;
    ASSERT_TRUE (roundTrip (f, bound, bytes, decoded));
    EXPECT_LE (maxError (f, decoded), bound);
  }
}

TEST (DepthImage, AHeaderClaimingAHugeImageForFewPointsIsRefused)
{
  // 2^28 pixels for one point: a few kilobytes of range-coded "no point" decisions would make the
  // decoder allocate a gigabyte, so the header is refused first.
  std::vector<std::uint8_t> bytes;
  const auto put = [&bytes] (std::uint64_t v, int count) {
    for (int k = 0; k < count; ++k)
      bytes.push_back (static_cast<std::uint8_t> (v >> (8 * k)));
  };
  const auto putDouble = [&put] (double d) {
    std::uint64_t b = 0;
    std::memcpy (&b, &d, sizeof b);
    put (b, 8);
  };
  put (16384, 4);
  put (16384, 4);
  put (1, 1); // stride
  for (const double d : {500.0, 500.0, 8192.0, 8192.0})
    putDouble (d);
  put (1, 1); // points (varint)
  put (1, 1); // levels (varint)
  const float z = 1.0f;
  std::uint32_t zb = 0;
  std::memcpy (&zb, &z, sizeof zb);
  put (zb, 4);
  bytes.resize (bytes.size () + 64, 0);
  codec::DepthImagePoints decoded;
  std::string error;
  EXPECT_FALSE (codec::decodeDepthImage (bytes.data (), bytes.size (), 1000, decoded, error));
  EXPECT_NE (error.find ("pixels"), std::string::npos) << error;
}
