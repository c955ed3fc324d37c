// SPDX-License-Identifier: BSD-3-Clause
// codec::IncrementalDecoder and PPSSStreamDecoder: a stream decoded as its bytes arrive gives, at every
// level, decodePointSet's result for that level (bit for bit), as soon as the level's chunk is complete
// and not a byte before; bad bytes are refused without a crash.
#include "test_data.h"

#include <pcl_ppss/codec/incremental_decoder.h>
#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/ppss_codec.h>
#include <pcl_ppss/ppss_stream_decoder.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <vector>

using namespace pcl_ppss;

namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes
encodeModel (const std::string& name, double error, codec::EncoderOptions options = codec::EncoderOptions ())
{
  options.error_bound = error;
  options.threads = 2;
  Bytes stream;
  refine::Hierarchy reconstruction;
  codec::CodecStatistics statistics;
  std::string message;
  EXPECT_TRUE (
    codec::encodePointSet (test::loadCloud<pcl::PointXYZ> (name), options, stream, reconstruction, statistics, message))
    << message;
  return stream;
}

refine::Hierarchy
decodeWhole (const Bytes& stream, int max_level, codec::DecoderOptions options = codec::DecoderOptions ())
{
  options.max_level = max_level;
  refine::Hierarchy out;
  codec::CodecStatistics statistics;
  std::string message;
  EXPECT_TRUE (codec::decodePointSet (stream.data (), stream.size (), options, out, statistics, message)) << message;
  return out;
}

/** \brief Bit for bit: the same floats (memcmp), the same structure. */
void
expectSame (const refine::Hierarchy& a, const refine::Hierarchy& b, const std::string& what)
{
  ASSERT_EQ (a.points.size (), b.points.size ()) << what;
  EXPECT_EQ (a.level_offsets, b.level_offsets) << what;
  EXPECT_EQ (a.parents, b.parents) << what;
  EXPECT_EQ (0, std::memcmp (a.points.data (), b.points.data (), a.points.size () * sizeof (pcl::PointXYZ))) << what;
  ASSERT_EQ (a.normals.size (), b.normals.size ()) << what;
  EXPECT_EQ (0, std::memcmp (a.normals.data (), b.normals.data (), a.normals.size () * sizeof (Eigen::Vector3f)))
    << what;
  ASSERT_EQ (a.curvatures.size (), b.curvatures.size ()) << what;
  EXPECT_EQ (0, std::memcmp (a.curvatures.data (), b.curvatures.data (), a.curvatures.size () * sizeof (float)))
    << what;
  EXPECT_EQ (0,
             std::memcmp (a.displacements.data (), b.displacements.data (), a.displacements.size () * sizeof (double)))
    << what;
}

/** \brief Every level's hierarchy, taken in the callback, feeding \a stream in chunks of \a chunk. */
std::vector<refine::Hierarchy>
feedInChunks (const Bytes& stream, std::size_t chunk, codec::DecoderOptions options = codec::DecoderOptions ())
{
  codec::IncrementalDecoder decoder (options);
  std::vector<refine::Hierarchy> levels;
  decoder.setLevelCallback ([&] (int level) {
    EXPECT_EQ (static_cast<std::size_t> (level), levels.size ());
    levels.push_back (decoder.hierarchy ());
  });
  for (std::size_t at = 0; at < stream.size (); at += chunk)
    EXPECT_TRUE (decoder.append (stream.data () + at, std::min (chunk, stream.size () - at))) << decoder.error ();
  EXPECT_TRUE (decoder.complete ());
  EXPECT_EQ (decoder.bytesReceived (), stream.size ());
  return levels;
}

/** \brief The byte after which each level's last byte is in: describeStream's sizes (0: the base set). */
std::vector<std::size_t>
levelEnds (const Bytes& stream)
{
  codec::StreamHeader header;
  codec::CodecStatistics s;
  std::string message;
  EXPECT_TRUE (codec::describeStream (stream.data (), stream.size (), header, s, message)) << message;
  std::vector<std::size_t> ends{s.header_bytes + s.base_bytes + s.base_attribute_bytes + s.spacing_bytes};
  for (const auto& level : s.levels)
    ends.push_back (ends.back () + (ends.size () > 1 ? s.levels[ends.size () - 2].attribute_bytes : 0) + level.bytes);
  return ends;
}

void
expectLevelsAsWholeDecodes (const Bytes& stream, const std::vector<std::size_t>& chunks,
                            const codec::DecoderOptions& options = codec::DecoderOptions ())
{
  std::vector<refine::Hierarchy> whole;
  for (std::size_t k = 0; k < levelEnds (stream).size (); ++k)
    whole.push_back (decodeWhole (stream, static_cast<int> (k), options));
  for (const std::size_t chunk : chunks)
  {
    const std::vector<refine::Hierarchy> levels = feedInChunks (stream, chunk, options);
    ASSERT_EQ (levels.size (), whole.size ()) << "chunk " << chunk;
    for (std::size_t k = 0; k < levels.size (); ++k)
      expectSame (levels[k], whole[k], "chunk " + std::to_string (chunk) + ", level " + std::to_string (k));
  }
}

} // namespace

TEST (IncrementalDecoder, EveryLevelIsTheWholeDecodeOfThatLevelForAnyChunkSize)
{
  PCL_PPSS_REQUIRE_DATA ();
  const Bytes stream = encodeModel ("bunny_small.pcd", 3e-4);
  ASSERT_GE (levelEnds (stream).size (), 3u);
  expectLevelsAsWholeDecodes (stream, {1, 4096, stream.size ()});
}

TEST (IncrementalDecoder, FormatTwoAndTheFinalPassToo)
{
  PCL_PPSS_REQUIRE_DATA ();
  codec::EncoderOptions uniform;
  uniform.schedule = codec::LevelSchedule::Uniform;
  expectLevelsAsWholeDecodes (encodeModel ("bunny_small.pcd", 1e-3, uniform), {4096});
  codec::DecoderOptions final_pass;
  final_pass.final_pass = true;
  expectLevelsAsWholeDecodes (encodeModel ("bunny_small.pcd", 1e-3), {777}, final_pass);
}

TEST (IncrementalDecoder, ALevelIsReadyWhenTheLastByteOfItsChunkIsInAndNotBefore)
{
  PCL_PPSS_REQUIRE_DATA ();
  const Bytes stream = encodeModel ("fandisk.pcd", 1e-3);
  const std::vector<std::size_t> ends = levelEnds (stream);
  ASSERT_GE (ends.size (), 3u);
  EXPECT_EQ (ends.back (), stream.size ());
  for (std::size_t k = 0; k < ends.size (); ++k)
  {
    codec::IncrementalDecoder decoder;
    int calls = 0;
    decoder.setLevelCallback ([&] (int) { ++calls; });
    ASSERT_TRUE (decoder.append (stream.data (), ends[k] - 1)) << decoder.error ();
    EXPECT_EQ (decoder.levelsReady (), static_cast<int> (k)) << "one byte short of level " << k;
    EXPECT_EQ (calls, static_cast<int> (k));
    ASSERT_TRUE (decoder.append (stream.data () + ends[k] - 1, 1)) << decoder.error ();
    EXPECT_EQ (decoder.levelsReady (), static_cast<int> (k) + 1) << "level " << k << "'s last byte";
    EXPECT_EQ (calls, static_cast<int> (k) + 1);
    EXPECT_EQ (decoder.complete (), k + 1 == ends.size ());
  }
}

TEST (IncrementalDecoder, OneAndTwoThreadsGiveTheSameLevels)
{
  PCL_PPSS_REQUIRE_DATA ();
  const Bytes stream = encodeModel ("fandisk.pcd", 1e-3);
  codec::DecoderOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const auto a = feedInChunks (stream, 4096, one), b = feedInChunks (stream, 1000, two);
  ASSERT_EQ (a.size (), b.size ());
  for (std::size_t k = 0; k < a.size (); ++k)
    expectSame (a[k], b[k], "level " + std::to_string (k));
}

TEST (IncrementalDecoder, MaxLevelStopsThereAsTheWholeDecodeDoes)
{
  PCL_PPSS_REQUIRE_DATA ();
  const Bytes stream = encodeModel ("bunny_small.pcd", 3e-4);
  codec::DecoderOptions options;
  options.max_level = 1;
  codec::IncrementalDecoder decoder (options);
  ASSERT_TRUE (decoder.append (stream.data (), stream.size ()));
  EXPECT_TRUE (decoder.complete ());
  EXPECT_EQ (decoder.levelsReady (), 2);
  EXPECT_EQ (decoder.levelsWanted (), 1);
  expectSame (decoder.hierarchy (), decodeWhole (stream, 1), "max_level 1");
  EXPECT_LT (decoder.bytesRead (), stream.size ());
}

TEST (IncrementalDecoder, AttributeStreamsDecodeTheirGeometryAndSaySo)
{
  PCL_PPSS_REQUIRE_DATA ();
  const auto cloud = test::loadCloud<pcl::PointXYZ> ("bunny_small.pcd");
  codec::EncoderOptions options;
  options.attribute_kind = codec::AttributeKind::Intensity;
  options.intensity_error = 0.01;
  options.attributes.channels = 1;
  for (const auto& p : *cloud)
    options.attributes.values.push_back (p.z);
  const Bytes stream = encodeModel ("bunny_small.pcd", 1e-3, options);
  const auto levels = feedInChunks (stream, 513);
  ASSERT_FALSE (levels.empty ());
  codec::DecoderOptions geometry;
  geometry.geometry_only = true;
  expectSame (levels.back (), decodeWhole (stream, -1, geometry), "attribute stream");
  codec::IncrementalDecoder decoder;
  decoder.append (stream.data (), stream.size ());
  EXPECT_NE (decoder.skipped ().find ("attribute"), std::string::npos) << decoder.skipped ();
  // The PCL shell: a point type without the field decodes the geometry; one with it is refused, never
  // given points without their values.
  PPSSStreamDecoder<pcl::PointNormal> shell;
  EXPECT_TRUE (shell.append (stream.data (), stream.size ())) << shell.getErrorMessage ();
  EXPECT_TRUE (shell.isComplete ());
  PPSSStreamDecoder<pcl::PointXYZI> with_field;
  int shown = 0;
  with_field.setLevelCallback ([&] (int, const pcl::PointCloud<pcl::PointXYZI>&) { ++shown; });
  EXPECT_FALSE (with_field.append (stream.data (), stream.size ()));
  EXPECT_NE (with_field.getErrorMessage ().find ("intensity"), std::string::npos) << with_field.getErrorMessage ();
  EXPECT_EQ (shown, 0);
  pcl::PointCloud<pcl::PointXYZI> none;
  EXPECT_FALSE (with_field.getCloud (none));
}

TEST (IncrementalDecoder, APointsChunkStreamDecodesItsSurfaceAndSaysSo)
{
  PCL_PPSS_REQUIRE_DATA ();
  codec::EncoderOptions options;
  options.bound = codec::ErrorBound::Points;
  const Bytes stream = encodeModel ("bunny_small.pcd", 1e-3, options);
  const auto levels = feedInChunks (stream, 4096);
  ASSERT_FALSE (levels.empty ());
  codec::DecoderOptions surface;
  surface.points_layer = false;
  refine::Hierarchy whole;
  codec::DecodedAttributes attributes;
  codec::DecodedPoints points;
  codec::CodecStatistics statistics;
  std::string message;
  ASSERT_TRUE (
    codec::decodePointSet (stream.data (), stream.size (), surface, whole, attributes, points, statistics, message))
    << message;
  expectSame (levels.back (), whole, "the surface of a points-chunk stream");
  codec::IncrementalDecoder decoder;
  decoder.append (stream.data (), stream.size ());
  EXPECT_NE (decoder.skipped ().find ("points chunk"), std::string::npos) << decoder.skipped ();
  EXPECT_LT (decoder.bytesRead (), stream.size ()) << "the points chunk is not read";
}

TEST (IncrementalDecoder, GarbageTruncatedAndCorruptBytesAreRefusedWithoutACrash)
{
  PCL_PPSS_REQUIRE_DATA ();
  const Bytes stream = encodeModel ("fandisk.pcd", 1e-3);
  const std::vector<std::size_t> ends = levelEnds (stream);
  { // not a stream
    codec::IncrementalDecoder decoder;
    const Bytes garbage = {'N', 'O', 'P', 'E', 1, 2, 3};
    EXPECT_FALSE (decoder.append (garbage.data (), garbage.size ()));
    EXPECT_NE (decoder.error ().find ("PPSS"), std::string::npos) << decoder.error ();
    EXPECT_FALSE (decoder.append (stream.data (), stream.size ())) << "a refused stream stays refused";
    EXPECT_EQ (decoder.levelsReady (), 0);
  }
  { // cut inside the base set: waits, no error, nothing ready
    codec::IncrementalDecoder decoder;
    EXPECT_TRUE (decoder.append (stream.data (), ends[0] - 10));
    EXPECT_TRUE (decoder.headerReady ());
    EXPECT_EQ (decoder.levelsReady (), 0);
    EXPECT_TRUE (decoder.error ().empty ());
    EXPECT_TRUE (decoder.hierarchy ().points.empty ());
  }
  { // a flipped byte inside level 2's chunk: levels 0 and 1, then the CRC's refusal
    Bytes corrupt = stream;
    corrupt[ends[1] + (ends[2] - ends[1]) / 2] ^= 0x5a;
    codec::IncrementalDecoder decoder;
    EXPECT_FALSE (decoder.append (corrupt.data (), corrupt.size ()));
    EXPECT_NE (decoder.error ().find ("level 2"), std::string::npos) << decoder.error ();
    EXPECT_EQ (decoder.levelsReady (), 0) << "nothing is given after an error";
  }
  std::mt19937 random (7);
  for (int trial = 0; trial < 30; ++trial)
  { // random bytes after a valid header, random flips anywhere: never a crash
    Bytes bytes = stream;
    const std::size_t at = random () % bytes.size ();
    bytes[at] = static_cast<std::uint8_t> (random ());
    codec::IncrementalDecoder decoder;
    for (std::size_t k = 0; k < bytes.size (); k += 301)
      if (!decoder.append (bytes.data () + k, std::min<std::size_t> (301, bytes.size () - k)))
        break;
    // a longer length field waits for more bytes; anything else the CRCs refuse
    EXPECT_FALSE (decoder.complete () && !decoder.error ().empty ()) << "byte " << at;
    EXPECT_TRUE (decoder.complete () || !decoder.error ().empty () || decoder.bytesRead () < bytes.size ())
      << "byte " << at;
  }
  codec::DecoderOptions gains;
  gains.level_gains = {0.5};
  codec::IncrementalDecoder refused (gains);
  EXPECT_FALSE (refused.append (stream.data (), stream.size ()));
  EXPECT_NE (refused.error ().find ("level gains"), std::string::npos) << refused.error ();
}

TEST (PPSSStreamDecoder, LevelsAreThePclCodecsDecodesAndErrorsAreReported)
{
  PCL_PPSS_REQUIRE_DATA ();
  const Bytes stream = encodeModel ("fandisk.pcd", 1e-3);
  PPSSStreamDecoder<pcl::PointNormal> decoder;
  decoder.setNumberOfThreads (2);
  std::vector<pcl::PointCloud<pcl::PointNormal>> shown;
  decoder.setLevelCallback ([&] (int, const pcl::PointCloud<pcl::PointNormal>& cloud) { shown.push_back (cloud); });
  for (std::size_t at = 0; at < stream.size (); at += 4096)
    ASSERT_TRUE (decoder.append (stream.data () + at, std::min<std::size_t> (4096, stream.size () - at)));
  ASSERT_TRUE (decoder.isComplete ());
  PPSSCodec<pcl::PointXYZ> codec;
  for (std::size_t k = 0; k < shown.size (); ++k)
  {
    pcl::PointCloud<pcl::PointNormal> whole;
    ASSERT_TRUE (codec.decode (stream.data (), stream.size (), whole, static_cast<int> (k)));
    ASSERT_EQ (whole.size (), shown[k].size ()) << "level " << k;
    for (std::size_t i = 0; i < whole.size (); ++i)
      ASSERT_TRUE (whole[i].x == shown[k][i].x && whole[i].y == shown[k][i].y && whole[i].z == shown[k][i].z &&
                   whole[i].normal_x == shown[k][i].normal_x && whole[i].curvature == shown[k][i].curvature)
        << "level " << k << ", point " << i;
  }
  pcl::PointCloud<pcl::PointNormal> base;
  ASSERT_TRUE (decoder.getCloud (base, 0));
  EXPECT_EQ (base.size (), shown.front ().size ());
  EXPECT_FALSE (decoder.getCloud (base, static_cast<int> (shown.size ())));
  decoder.reset ();
  EXPECT_FALSE (decoder.append (std::string ("PPSS garbage, not a header")));
  EXPECT_NE (decoder.getErrorMessage ().find ("[pcl_ppss::PPSSStreamDecoder::append]"), std::string::npos)
    << decoder.getErrorMessage ();
}
