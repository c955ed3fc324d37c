// SPDX-License-Identifier: BSD-3-Clause
// Format 8: the decoded normals and curvatures come from each point's latest projection in the levels
// (no final projection). On spheres, whose normals and curvature are known, they are as accurate as the
// final pass's (more, under noise); the final pass is still there on request and leaves the positions
// alone; formats 6 and 7 (data/fandisk_format6.ppss, data/fandisk_points_format7.ppss) decode as their
// decoders did, normals included.
#include <pcl_ppss/codec/detail/stream_format.h>
#include <pcl_ppss/ppss_codec.h>

#include "test_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace pcl_ppss;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Decoded = pcl::PointCloud<pcl::PointNormal>;

namespace {

/** 20,000 points of a sphere of radius \a radius about (0.3, -0.2, 0.1), denser towards +z (a uniform
 * density times 0.3 to 1), radial Gaussian noise \a noise. */
Cloud::Ptr
unevenSphere (double radius, double noise)
{
  Cloud::Ptr cloud (new Cloud);
  std::mt19937_64 rng (11);
  std::normal_distribution<double> normal (0.0, 1.0);
  std::uniform_real_distribution<double> uniform (0.0, 1.0);
  while (cloud->size () < 20000)
  {
    const Eigen::Vector3d d = Eigen::Vector3d (normal (rng), normal (rng), normal (rng)).normalized ();
    if (uniform (rng) > 0.3 + 0.35 * (d.z () + 1.0))
      continue;
    const Eigen::Vector3d p = Eigen::Vector3d (0.3, -0.2, 0.1) + d * radius * (1.0 + noise * normal (rng));
    cloud->push_back (
      pcl::PointXYZ (static_cast<float> (p.x ()), static_cast<float> (p.y ()), static_cast<float> (p.z ())));
  }
  return cloud;
}

std::string
encodeOrFail (const Cloud& cloud)
{
  PPSSCodec<pcl::PointXYZ> encoder;
  encoder.setErrorBound (1e-4);
  std::ostringstream out;
  EXPECT_TRUE (encoder.encode (cloud, out)) << encoder.getErrorMessage ();
  return out.str ();
}

Decoded
decodeOrFail (const std::string& stream, bool final_pass, unsigned int threads = 2,
              CurvatureField field = CurvatureField::SurfaceVariation)
{
  PPSSCodec<pcl::PointXYZ> decoder;
  decoder.setFinalPass (final_pass);
  decoder.setNumberOfThreads (threads);
  decoder.setCurvatureField (field);
  std::istringstream in (stream);
  Decoded decoded;
  EXPECT_TRUE (decoder.decode (in, decoded)) << decoder.getErrorMessage ();
  return decoded;
}

/** Angles (degrees) between each decoded normal and the sphere's radial direction, sorted. */
std::vector<double>
radialAngles (const Decoded& decoded)
{
  std::vector<double> angles;
  for (const auto& p : decoded)
  {
    const Eigen::Vector3d radial = (Eigen::Vector3d (p.x, p.y, p.z) - Eigen::Vector3d (0.3, -0.2, 0.1)).normalized ();
    const Eigen::Vector3d n (p.normal_x, p.normal_y, p.normal_z);
    angles.push_back (std::acos (std::min (1.0, std::abs (radial.dot (n)) / n.norm ())) * 180.0 / M_PI);
  }
  std::sort (angles.begin (), angles.end ());
  return angles;
}

double
meanOf (const std::vector<double>& v)
{
  double sum = 0.0;
  for (const double x : v)
    sum += x;
  return sum / static_cast<double> (v.size ());
}

std::uint64_t
hashOf (const std::vector<float>& v)
{
  std::uint64_t h = 0xcbf29ce484222325ull; // FNV-1a over the floats' bytes
  const auto* p = reinterpret_cast<const unsigned char*> (v.data ());
  for (std::size_t i = 0; i < v.size () * sizeof (float); ++i)
  {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

} // namespace

TEST (FitNormals, AreAsAccurateAsTheFinalPassOnASphereAndMoreUnderNoise)
{
  for (const double noise : {0.0, 0.002})
  {
    const std::string stream = encodeOrFail (*unevenSphere (1.0, noise));
    ASSERT_EQ (stream[4], static_cast<char> (codec::fit_normals_stream_version));
    const Decoded fits = decodeOrFail (stream, false), pass = decodeOrFail (stream, true);
    ASSERT_EQ (fits.size (), pass.size ());
    ASSERT_GT (fits.size (), 10000u);
    for (std::size_t i = 0; i < fits.size (); ++i)
      ASSERT_TRUE (fits[i].x == pass[i].x && fits[i].y == pass[i].y && fits[i].z == pass[i].z) << i;
    const std::vector<double> a = radialAngles (fits), b = radialAngles (pass);
    // Measured: 0.15 / 0.17 degrees (mean) without noise, 1.9 / 3.3 with 0.2% radial noise.
    EXPECT_LE (meanOf (a), 1.05 * meanOf (b)) << "noise " << noise;
    EXPECT_LT (a.back (), 20.0) << "noise " << noise; // no point without a normal of the surface
    if (noise == 0.0)
      EXPECT_LT (meanOf (a), 0.5);
    else
      EXPECT_LT (meanOf (a), 0.8 * meanOf (b));
  }
}

TEST (FitNormals, CurvatureIsTheSpheresAndTheResultTheSameForAnyThreadCount)
{
  const double radius = 0.5;
  const std::string stream = encodeOrFail (*unevenSphere (radius, 0.0));
  const Decoded one = decodeOrFail (stream, false, 1, CurvatureField::MeanCurvature);
  const Decoded two = decodeOrFail (stream, false, 2, CurvatureField::MeanCurvature);
  ASSERT_EQ (one.size (), two.size ());
  EXPECT_EQ (std::memcmp (one.data (), two.data (), one.size () * sizeof (pcl::PointNormal)), 0);
  std::vector<double> k;
  for (const auto& p : one)
    k.push_back (std::abs (p.curvature));
  std::sort (k.begin (), k.end ());
  const double median = k[k.size () / 2];
  EXPECT_NEAR (median, 1.0 / radius, 0.05 / radius); // |H| = 1 / r
}

TEST (FitNormals, FormatSixAndSevenStreamsDecodeAsTheirDecodersDid)
{
  // `ppss_encode data/fandisk.pcd -error 1e-3` (format 6) and the same with `-bound points` (format 7)
  // of the release before format 8; that release's ppss_decode gave the points whose xyz and normals
  // hash (FNV-1a over the floats, in order) to the values below. Their normals come from the final pass.
  PCL_PPSS_REQUIRE_DATA ();
  const struct
  {
    const char* name;
    std::size_t points;
    std::uint64_t xyz, normals;
  } fixtures[] = {{"fandisk_format6.ppss", 6533u, 0x106e75e07d09e02eull, 0x7e83cc376b9fa484ull},
                  {"fandisk_points_format7.ppss", 6475u, 0x3583c31c74999757ull, 0xcbd01969b1e38978ull}};
  for (const auto& f : fixtures)
  {
    std::ifstream in_file (test::dataPath (f.name), std::ios::binary);
    const std::string stream{std::istreambuf_iterator<char> (in_file), std::istreambuf_iterator<char> ()};
    ASSERT_GT (stream.size (), 8u) << f.name;
    EXPECT_EQ (stream[4], f.points == 6533u ? 6 : 7) << f.name;
    const Decoded decoded = decodeOrFail (stream, false);
    ASSERT_EQ (decoded.size (), f.points) << f.name;
    std::vector<float> xyz, normals;
    for (const auto& p : decoded)
    {
      xyz.insert (xyz.end (), {p.x, p.y, p.z});
      normals.insert (normals.end (), {p.normal_x, p.normal_y, p.normal_z});
    }
    EXPECT_EQ (hashOf (xyz), f.xyz) << f.name;
    EXPECT_EQ (hashOf (normals), f.normals) << f.name;
  }
}
