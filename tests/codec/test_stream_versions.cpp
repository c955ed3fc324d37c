// SPDX-License-Identifier: BSD-3-Clause
// Format versions: version 2 (compact kernel, cell-grid neighbourhoods) is written by default;
// version-1 streams (the Gaussian, kd-tree order) still decode exactly as the decoder of version 1 did.
#include <pcl_ppss/codec/detail/stream_format.h>
#include <pcl_ppss/ppss_codec.h>

#include "test_data.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

using namespace pcl_ppss;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

/** FNV-1a over the bytes of an array of floats triples. */
std::uint64_t
hashOf (const void* data, std::size_t bytes)
{
  std::uint64_t h = 0xcbf29ce484222325ull;
  const auto* p = static_cast<const unsigned char*> (data);
  for (std::size_t i = 0; i < bytes; ++i)
  {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string
readFile (const std::string& path)
{
  std::ifstream in (path, std::ios::binary);
  return {std::istreambuf_iterator<char> (in), std::istreambuf_iterator<char> ()};
}

} // namespace

TEST (StreamVersions, AFormatOneStreamDecodesAsTheFormatOneDecoderDid)
{
  // data/bunny_format1.ppss was written by `ppss_encode data/bunny.pcd` of release 0.1 (format 1).
  // That release's ppss_decode gave 38,988 points whose xyz and normals hash (FNV-1a, in order) to
  // the values below. A decoder that refers the displacements to another surface loses sync with
  // the coded symbols and fails or gives other points.
  PCL_PPSS_REQUIRE_DATA ();
  const std::string stream = readFile (test::dataPath ("bunny_format1.ppss"));
  ASSERT_EQ (stream.size (), 18134u);
  codec::StreamHeader header;
  std::size_t header_bytes = 0;
  std::string error;
  ASSERT_EQ (codec::detail::readHeader (reinterpret_cast<const std::uint8_t*> (stream.data ()), stream.size (), header,
                                        header_bytes, error),
             codec::detail::ReadStatus::Ok)
    << error;
  EXPECT_EQ (header.version, 1);
  EXPECT_EQ (header.kernel (), mls::WeightKernel::Gaussian);

  PPSSCodec<pcl::PointXYZ> codec;
  codec.setNumberOfThreads (2);
  std::istringstream in (stream);
  pcl::PointCloud<pcl::PointNormal> decoded;
  ASSERT_TRUE (codec.decode (in, decoded)) << codec.getErrorMessage ();
  ASSERT_EQ (decoded.size (), 38988u);
  std::vector<float> xyz, normals;
  for (const auto& p : decoded)
  {
    xyz.insert (xyz.end (), {p.x, p.y, p.z});
    normals.insert (normals.end (), {p.normal_x, p.normal_y, p.normal_z});
  }
  EXPECT_EQ (hashOf (xyz.data (), xyz.size () * sizeof (float)), 0xc6756fdd8be51a5cull);
  EXPECT_EQ (hashOf (normals.data (), normals.size () * sizeof (float)), 0x8be2db78fb202e07ull);
}

TEST (StreamVersions, TheKernelChoosesTheVersionAndBothRoundTrip)
{
  PCL_PPSS_REQUIRE_DATA ();
  const auto cloud = test::loadCloud ("fandisk.pcd");
  ASSERT_FALSE (cloud->empty ());
  std::string streams[3];
  int slot = 0;
  // (kernel, schedule) -> version: Gaussian 1 (the schedule is uniform), compact uniform 2, compact local 3.
  const std::pair<mls::WeightKernel, codec::LevelSchedule> cases[] = {
    {mls::WeightKernel::Gaussian, codec::LevelSchedule::Local},
    {mls::WeightKernel::Compact, codec::LevelSchedule::Uniform},
    {mls::WeightKernel::Compact, codec::LevelSchedule::Local}};
  for (const auto& [kernel, schedule] : cases)
  {
    PPSSCodec<pcl::PointXYZ> encoder;
    encoder.setWeightKernel (kernel);
    encoder.setLevelSchedule (schedule);
    encoder.setNumberOfLevels (2);
    std::ostringstream out;
    ASSERT_TRUE (encoder.encode (*cloud, out)) << encoder.getErrorMessage ();
    const std::string stream = out.str ();
    streams[slot++] = stream;
    codec::StreamHeader header;
    std::size_t bytes = 0;
    std::string error;
    ASSERT_EQ (codec::detail::readHeader (reinterpret_cast<const std::uint8_t*> (stream.data ()), stream.size (),
                                          header, bytes, error),
               codec::detail::ReadStatus::Ok);
    EXPECT_EQ (header.version, slot);
    EXPECT_EQ (header.localSchedule (), slot == 3);
    EXPECT_EQ (encoder.getStatistics ().local_schedule, slot == 3);
    EXPECT_EQ (header.kernel (), kernel);
    PPSSCodec<pcl::PointXYZ> decoder;
    std::istringstream in (stream);
    Cloud decoded;
    ASSERT_TRUE (decoder.decode (in, decoded)) << decoder.getErrorMessage ();
    const auto& a = encoder.getHierarchy ().points;
    const auto& b = decoder.getHierarchy ().points;
    ASSERT_EQ (a.size (), b.size ());
    EXPECT_EQ (std::memcmp (a.data (), b.data (), a.size () * sizeof (pcl::PointXYZ)), 0) << mls::toString (kernel);
  }
  EXPECT_NE (streams[0], streams[1]);
  EXPECT_NE (streams[1], streams[2]);
}

TEST (StreamVersions, AnUnknownVersionIsRefusedWithItsNumber)
{
  PCL_PPSS_REQUIRE_DATA ();
  std::string stream = readFile (test::dataPath ("bunny_format1.ppss"));
  ASSERT_GT (stream.size (), 8u);
  stream[4] = 5; // the version field (u16, little endian) after the 4-byte signature
  stream[5] = 0;
  PPSSCodec<pcl::PointXYZ> codec;
  std::istringstream in (stream);
  Cloud decoded;
  EXPECT_FALSE (codec.decode (in, decoded));
  EXPECT_NE (codec.getErrorMessage ().find ("version 5"), std::string::npos) << codec.getErrorMessage ();
  EXPECT_NE (codec.getErrorMessage ().find ("versions 1 to 4"), std::string::npos) << codec.getErrorMessage ();
}
