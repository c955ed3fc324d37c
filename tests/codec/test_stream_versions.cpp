// SPDX-License-Identifier: BSD-3-Clause
// Format versions: version 6 (compact kernel, cell-grid neighbourhoods, local schedule, warm-up models,
// a compact header) is written by default; version 1 (the Gaussian, kd-tree order), 3 (fixed-rate
// models), 4 (attributes, fixed-rate models) and 5 (the fixed-width header) streams still decode
// exactly as the decoders of those versions did.
#include <pcl_ppss/codec/detail/stream_format.h>
#include <pcl_ppss/ppss_codec.h>

#include "test_data.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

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

/** The xyz, normal and (with colour) r, g, b hashes of a decoded cloud, in order. */
struct DecodedHashes
{
  std::uint64_t xyz = 0, normals = 0, rgb = 0;
};

DecodedHashes
hashesOf (const pcl::PointCloud<pcl::PointXYZRGBNormal>& decoded)
{
  std::vector<float> xyz, normals;
  std::vector<std::uint8_t> rgb;
  for (const auto& p : decoded)
  {
    xyz.insert (xyz.end (), {p.x, p.y, p.z});
    normals.insert (normals.end (), {p.normal_x, p.normal_y, p.normal_z});
    rgb.insert (rgb.end (), {p.r, p.g, p.b});
  }
  return {hashOf (xyz.data (), xyz.size () * sizeof (float)),
          hashOf (normals.data (), normals.size () * sizeof (float)), hashOf (rgb.data (), rgb.size ())};
}

/** The stream in data/ \a name, its version checked, decoded with 2 threads. */
pcl::PointCloud<pcl::PointXYZRGBNormal>
decodeFixture (const std::string& name, std::size_t bytes, std::uint16_t version)
{
  const std::string stream = readFile (test::dataPath (name));
  EXPECT_EQ (stream.size (), bytes);
  codec::StreamHeader header;
  std::size_t header_bytes = 0;
  std::string error;
  EXPECT_EQ (codec::detail::readHeader (reinterpret_cast<const std::uint8_t*> (stream.data ()), stream.size (), header,
                                        header_bytes, error),
             codec::detail::ReadStatus::Ok)
    << error;
  EXPECT_EQ (header.version, version);
  EXPECT_EQ (header.adaptation (), version >= codec::warm_up_stream_version ? codec::detail::ModelAdaptation::WarmUp
                                                                            : codec::detail::ModelAdaptation::Fixed);
  PPSSCodec<pcl::PointXYZRGBNormal> codec;
  codec.setNumberOfThreads (2);
  std::istringstream in (stream);
  pcl::PointCloud<pcl::PointXYZRGBNormal> decoded;
  EXPECT_TRUE (codec.decode (in, decoded)) << codec.getErrorMessage ();
  return decoded;
}

} // namespace

TEST (StreamVersions, FormatThreeAndFourStreamsDecodeAsTheirDecodersDid)
{
  // data/fandisk_format3.ppss is `ppss_encode data/fandisk.pcd -error 1e-3` of the release before
  // format 5, and data/fandisk_color_format4.ppss the same of fandisk with a colour made from the
  // position (data/README.md): models of a fixed rate. That release's ppss_decode gave 5,892 points
  // whose xyz, normals and r, g, b hash (FNV-1a, in order) to the values below; the geometry of the
  // two is the same. A decoder whose models warmed up would lose sync with the coded decisions.
  PCL_PPSS_REQUIRE_DATA ();
  const auto three = decodeFixture ("fandisk_format3.ppss", 3019u, 3);
  const auto four = decodeFixture ("fandisk_color_format4.ppss", 7338u, 4);
  ASSERT_EQ (three.size (), 5892u);
  ASSERT_EQ (four.size (), 5892u);
  const DecodedHashes a = hashesOf (three), b = hashesOf (four);
  EXPECT_EQ (a.xyz, 0x40c28b2a815afa61ull);
  EXPECT_EQ (a.normals, 0x5d55c741b5b36adbull);
  EXPECT_EQ (b.xyz, a.xyz);
  EXPECT_EQ (b.normals, a.normals);
  EXPECT_EQ (b.rgb, 0xcb6e8fc8eb881b17ull);
}

TEST (StreamVersions, AFormatFiveStreamDecodesAsItsDecoderDidAndFormatSixOnlyShortensTheHeader)
{
  // data/fandisk_format5.ppss is `ppss_encode data/fandisk.pcd -error 1e-3` of the release before
  // format 6. That release's ppss_decode gave 6,533 points whose xyz and normals hash (FNV-1a, in
  // order) to the values below.
  PCL_PPSS_REQUIRE_DATA ();
  const auto five = decodeFixture ("fandisk_format5.ppss", 3058u, 5);
  ASSERT_EQ (five.size (), 6533u);
  const DecodedHashes hashes = hashesOf (five);
  EXPECT_EQ (hashes.xyz, 0x106e75e07d09e02eull);
  EXPECT_EQ (hashes.normals, 0x7e83cc376b9fa484ull);
  // Today's stream of the same command (16 plane rounds, as that release): format 8, whose chunks
  // are those of the format-5 stream (format 8 differs in the decoded normals only).
  const auto cloud = test::loadCloud ("fandisk.pcd");
  PPSSCodec<pcl::PointXYZ> encoder;
  encoder.setErrorBound (1e-3);
  encoder.setMaxRounds (16);
  std::ostringstream out;
  ASSERT_TRUE (encoder.encode (*cloud, out)) << encoder.getErrorMessage ();
  const std::string six = out.str (), old = readFile (test::dataPath ("fandisk_format5.ppss"));
  const auto headerBytes = [] (const std::string& stream, std::uint16_t version) {
    codec::StreamHeader header;
    std::size_t bytes = 0;
    std::string error;
    EXPECT_EQ (codec::detail::readHeader (reinterpret_cast<const std::uint8_t*> (stream.data ()), stream.size (),
                                          header, bytes, error),
               codec::detail::ReadStatus::Ok)
      << error;
    EXPECT_EQ (header.version, version);
    return bytes;
  };
  const std::size_t six_header = headerBytes (six, codec::stream_version), old_header = headerBytes (old, 5);
  // Version 5's 131 + 16 L bytes: the point count's 8 become a 2-byte varint (6,475) and the base
  // count's 4 another (552); the cutoff and the final width (16), the levels after the first of the
  // halving schedule (16 x 2) and the attribute bounds (10) are left out; a layout byte is added.
  EXPECT_EQ (old_header, 131u + 16u * 3u);
  EXPECT_EQ (six_header, old_header - 6 - 2 - 16 - 32 - 10 + 1);
  EXPECT_EQ (six.substr (six_header), old.substr (old_header)) << "the same chunks follow the header";
}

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
  // (kernel, schedule) -> version: Gaussian 1 (the schedule is uniform), compact uniform 2, compact local 5.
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
    EXPECT_EQ (header.version, slot == 3 ? codec::stream_version : slot);
    EXPECT_EQ (header.localSchedule (), slot == 3);
    EXPECT_EQ (header.adaptation () == codec::detail::ModelAdaptation::WarmUp, slot == 3);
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
  stream[4] = codec::newest_stream_version + 1; // the version field (u16, little endian) after the signature
  stream[5] = 0;
  PPSSCodec<pcl::PointXYZ> codec;
  std::istringstream in (stream);
  Cloud decoded;
  EXPECT_FALSE (codec.decode (in, decoded));
  const std::string newest = std::to_string (codec::newest_stream_version);
  EXPECT_NE (codec.getErrorMessage ().find ("version " + std::to_string (codec::newest_stream_version + 1)),
             std::string::npos)
    << codec.getErrorMessage ();
  EXPECT_NE (codec.getErrorMessage ().find ("versions 1 to " + newest), std::string::npos) << codec.getErrorMessage ();
}
