// SPDX-License-Identifier: BSD-3-Clause
// PPSSCodec end to end on real scans: closed loop (the decoder repeats the encoder bit for bit, for
// any thread count on either side), progressive and cut streams, corruption, error bounds, bad input.
#include <pcl_ppss/eval/error_measures.h>
#include <pcl_ppss/point_spacing.h>
#include <pcl_ppss/ppss_codec.h>

#include "test_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <sstream>

using namespace pcl_ppss;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

std::string
encode (const Cloud& cloud, double error_bound, unsigned int threads, PPSSCodec<pcl::PointXYZ>& codec, int levels = 3)
{
  codec.setErrorBound (error_bound);
  codec.setNumberOfLevels (levels);
  codec.setNumberOfThreads (threads);
  std::ostringstream out;
  EXPECT_TRUE (codec.encode (cloud, out)) << codec.getErrorMessage ();
  return out.str ();
}

bool
decode (const std::string& stream, unsigned int threads, Cloud& out, PPSSCodec<pcl::PointXYZ>& codec,
        int max_level = -1)
{
  codec.setNumberOfThreads (threads);
  std::istringstream in (stream);
  return codec.decode (in, out, max_level);
}

/** Same points, normals, levels and displacements, bit for bit. */
void
expectIdentical (const refine::Hierarchy& a, const refine::Hierarchy& b)
{
  ASSERT_EQ (a.points.size (), b.points.size ());
  EXPECT_EQ (a.level_offsets, b.level_offsets);
  EXPECT_EQ (std::memcmp (a.points.data (), b.points.data (), a.points.size () * sizeof (pcl::PointXYZ)), 0);
  EXPECT_EQ (a.displacements, b.displacements);
  EXPECT_EQ (a.parents, b.parents);
  ASSERT_EQ (a.normals.size (), b.normals.size ());
  EXPECT_EQ (std::memcmp (a.normals.data (), b.normals.data (), a.normals.size () * sizeof (Eigen::Vector3f)), 0);
  EXPECT_EQ (a.curvatures, b.curvatures);
}

TEST (PPSSCodec, ClosedLoopBitIdenticalOnTheBunnyForOneAndTwoThreads)
{
  PCL_PPSS_REQUIRE_DATA ();
  const auto bunny = test::loadCloud ("bunny.pcd");
  PPSSCodec<pcl::PointXYZ> encoder1, encoder2;
  const std::string s1 = encode (*bunny, 1e-4, 1, encoder1);
  const std::string s2 = encode (*bunny, 1e-4, 2, encoder2);
  ASSERT_FALSE (s1.empty ());
  EXPECT_EQ (s1, s2) << "the stream depends on the thread count";
  expectIdentical (encoder1.getHierarchy (), encoder2.getHierarchy ());
  const auto& reconstruction = encoder1.getHierarchy ();
  EXPECT_EQ (reconstruction.levelCount (), 4);
  // The local schedule ends at R's density: the last level within 10% of R's count.
  EXPECT_NEAR (static_cast<double> (reconstruction.points.size ()) / static_cast<double> (bunny->size ()), 1.0, 0.1);

  for (const unsigned int threads : {1u, 2u})
  {
    PPSSCodec<pcl::PointXYZ> decoder;
    Cloud decoded;
    ASSERT_TRUE (decode (s1, threads, decoded, decoder)) << decoder.getErrorMessage ();
    expectIdentical (decoder.getHierarchy (), reconstruction);
    ASSERT_EQ (decoded.size (), reconstruction.points.size ());
    EXPECT_EQ (decoded[decoded.size () - 1].x, reconstruction.points.back ().x);
    EXPECT_FALSE (decoder.getStatistics ().truncated);
    EXPECT_EQ (decoder.getStatistics ().total_bytes, s1.size ());
  }
  // Statistics add up: header + base + levels = the stream.
  const auto& stats = encoder1.getStatistics ();
  std::size_t sum = stats.header_bytes + stats.base_bytes + stats.spacing_bytes;
  EXPECT_GT (stats.spacing_bytes, 0u);
  for (const auto& level : stats.levels)
    sum += level.bytes;
  EXPECT_EQ (sum, s1.size ());
  EXPECT_NEAR (stats.bits_per_input_point, 8.0 * s1.size () / bunny->size (), 1e-9);
  EXPECT_EQ (stats.output_points, reconstruction.points.size ());
}

TEST (PPSSCodec, BuffersAndStreamsGiveTheSameBytesAndPoints)
{
  PCL_PPSS_REQUIRE_DATA ();
  const auto fandisk = test::loadCloud ("fandisk.pcd");
  PPSSCodec<pcl::PointXYZ> to_stream, to_buffer;
  const std::string streamed = encode (*fandisk, 1e-3, 2, to_stream);
  to_buffer.setErrorBound (1e-3);
  to_buffer.setNumberOfLevels (3);
  std::vector<std::uint8_t> buffer;
  ASSERT_TRUE (to_buffer.encode (*fandisk, buffer)) << to_buffer.getErrorMessage ();
  ASSERT_EQ (buffer.size (), streamed.size ());
  EXPECT_EQ (std::memcmp (buffer.data (), streamed.data (), buffer.size ()), 0);

  // The whole buffer and a prefix of it decode as the istream of the same bytes does.
  for (const std::size_t size : {buffer.size (), buffer.size () * 3 / 4})
  {
    PPSSCodec<pcl::PointXYZ> from_stream, from_buffer;
    Cloud a, b;
    const bool ok = decode (streamed.substr (0, size), 2, a, from_stream);
    EXPECT_EQ (from_buffer.decode (buffer.data (), size, b), ok);
    ASSERT_TRUE (ok) << from_stream.getErrorMessage ();
    expectIdentical (from_stream.getHierarchy (), from_buffer.getHierarchy ());
    EXPECT_EQ (a.size (), b.size ());
  }

  // Nothing, or a null buffer, is an error and no points.
  PPSSCodec<pcl::PointXYZ> decoder;
  Cloud out;
  out.resize (3);
  EXPECT_FALSE (decoder.decode (nullptr, 100, out));
  EXPECT_TRUE (out.empty ());
  EXPECT_FALSE (decoder.getErrorMessage ().empty ());
  EXPECT_FALSE (decoder.decode (buffer.data (), 0, out));
  EXPECT_TRUE (out.empty ());

  // A failed encode leaves an empty buffer.
  Cloud three;
  three.push_back ({0.0f, 0.0f, 0.0f});
  three.push_back ({1.0f, 0.0f, 0.0f});
  three.push_back ({0.0f, 1.0f, 0.0f});
  std::vector<std::uint8_t> failed (7, 1);
  EXPECT_FALSE (to_buffer.encode (three, failed));
  EXPECT_TRUE (failed.empty ());
}

TEST (PPSSCodec, QuantizedDisplacementsAndBasePointsKeepTheirBounds)
{
  PCL_PPSS_REQUIRE_DATA ();
  const auto fandisk = test::loadCloud ("fandisk.pcd");
  PPSSCodec<pcl::PointXYZ> codec;
  const std::string stream = encode (*fandisk, 1e-3, 0, codec, 2);
  const auto& h = codec.getHierarchy ();
  const auto& stats = codec.getStatistics ();
  const double step = stats.displacement_step;
  EXPECT_NEAR (step, 2e-3 * stats.diagonal, 1e-15);
  for (std::size_t i = h.prefixSize (0); i < h.points.size (); ++i)
  {
    const double k = h.displacements[i] / step;
    ASSERT_EQ (k, std::round (k)) << "displacement " << i << " is not on the quantizer's grid";
  }
  // Every base point is within the base bound (sqrt(3)/2 grid step <= e D) of an input point.
  const double bound = stats.base_guaranteed_error;
  EXPECT_LE (bound, 1e-3 * stats.diagonal * (1 + 1e-12));
  for (std::size_t i = 0; i < h.prefixSize (0); ++i)
  {
    const Eigen::Vector3d p = h.points[i].getVector3fMap ().cast<double> ();
    double best = INFINITY;
    for (const auto& r : *fandisk)
      best = std::min (best, (r.getVector3fMap ().cast<double> () - p).norm ());
    ASSERT_LE (best, bound * (1 + 1e-6) + 1e-7) << "base point " << i;
  }
}

TEST (PPSSCodec, SmallerErrorBoundsCostMoreAndMeasureLess)
{
  PCL_PPSS_REQUIRE_DATA ();
  const auto bunny = test::loadCloud ("bunny.pcd");
  const double h_ref = default_h_over_spacing * estimatePointSpacing (*bunny);
  std::vector<std::size_t> sizes;
  std::vector<double> errors;
  for (const double e : {5e-3, 1e-3, 1e-4})
  {
    PPSSCodec<pcl::PointXYZ> codec;
    const std::string stream = encode (*bunny, e, 0, codec);
    sizes.push_back (stream.size ());
    auto decoded = pcl::make_shared<Cloud> ();
    PPSSCodec<pcl::PointXYZ> decoder;
    ASSERT_TRUE (decode (stream, 0, *decoded, decoder));
    const double h_test = default_h_over_spacing * estimatePointSpacing (*decoded);
    errors.push_back (eval::metroErrorOfClouds (decoded, bunny, h_test, h_ref, 5000, 1).mean);
  }
  EXPECT_GT (sizes[0] * 1.5, 0.0);
  EXPECT_LT (sizes[0], sizes[1]);
  EXPECT_LT (sizes[1], sizes[2]);
  EXPECT_GT (errors[0], errors[1]);
  EXPECT_GT (errors[1], errors[2]);
  // The 5e-3 stream is coarse but still a bunny: its error stays within a few bounds.
  const double diagonal = 0.2502466;
  EXPECT_LT (errors[0], 5e-3 * diagonal);
}

TEST (PPSSCodec, MaxLevelAndCutStreamsDecodeCompleteLevels)
{
  PCL_PPSS_REQUIRE_DATA ();
  const auto fandisk = test::loadCloud ("fandisk.pcd");
  PPSSCodec<pcl::PointXYZ> encoder;
  const std::string stream = encode (*fandisk, 1e-3, 0, encoder, 3);
  const auto& full = encoder.getHierarchy ();
  const auto& stats = encoder.getStatistics ();

  for (int k = 0; k <= 3; ++k)
  {
    PPSSCodec<pcl::PointXYZ> decoder;
    Cloud out;
    ASSERT_TRUE (decode (stream, 0, out, decoder, k)) << decoder.getErrorMessage ();
    ASSERT_EQ (out.size (), full.prefixSize (k)) << "level " << k;
    EXPECT_EQ (std::memcmp (out.data (), full.points.data (), out.size () * sizeof (pcl::PointXYZ)), 0);
    EXPECT_EQ (decoder.getStatistics ().levels.size (), static_cast<std::size_t> (k));
    EXPECT_FALSE (decoder.getStatistics ().truncated);
  }

  // Chunk boundaries: header | base | spacing | level 1 | level 2 | ...
  std::vector<std::size_t> ends{stats.header_bytes, stats.header_bytes + stats.base_bytes,
                                stats.header_bytes + stats.base_bytes + stats.spacing_bytes};
  for (const auto& level : stats.levels)
    ends.push_back (ends.back () + level.bytes);
  ASSERT_EQ (ends.back (), stream.size ());
  std::mt19937 rng (9);
  for (int trial = 0; trial < 40; ++trial)
  {
    const std::size_t cut = trial < 6 ? ends[trial] : rng () % stream.size ();
    PPSSCodec<pcl::PointXYZ> decoder;
    Cloud out;
    const bool ok = decode (stream.substr (0, cut), 1, out, decoder);
    if (cut < ends[2]) // inside the header, the base or the spacing chunk: nothing to decode
    {
      EXPECT_FALSE (ok) << "cut at " << cut;
      EXPECT_NE (decoder.getErrorMessage ().find ("truncated"), std::string::npos) << decoder.getErrorMessage ();
      continue;
    }
    ASSERT_TRUE (ok) << "cut at " << cut << ": " << decoder.getErrorMessage ();
    std::size_t complete = 0;
    while (complete < 3 && ends[complete + 3] <= cut)
      ++complete;
    EXPECT_EQ (decoder.getStatistics ().levels.size (), complete) << "cut at " << cut;
    EXPECT_EQ (decoder.getStatistics ().truncated, complete < 3);
    EXPECT_EQ (out.size (), full.prefixSize (static_cast<int> (complete)));
  }
}

TEST (PPSSCodec, CorruptForeignAndWrongVersionStreamsAreRejected)
{
  PCL_PPSS_REQUIRE_DATA ();
  const auto fandisk = test::loadCloud ("fandisk.pcd");
  PPSSCodec<pcl::PointXYZ> encoder;
  const std::string stream = encode (*fandisk, 1e-3, 0, encoder, 2);
  std::mt19937 rng (21);
  for (int trial = 0; trial < 60; ++trial)
  {
    std::string bad = stream;
    const std::size_t at = rng () % bad.size ();
    bad[at] = static_cast<char> (bad[at] ^ (1 + rng () % 255));
    PPSSCodec<pcl::PointXYZ> decoder;
    Cloud out;
    EXPECT_FALSE (decode (bad, 1, out, decoder)) << "byte " << at << " changed and the stream still decodes";
    EXPECT_FALSE (decoder.getErrorMessage ().empty ());
    EXPECT_TRUE (out.empty ());
  }
  std::string version = stream;
  version[4] = 9;
  PPSSCodec<pcl::PointXYZ> decoder;
  Cloud out;
  EXPECT_FALSE (decode (version, 1, out, decoder));
  EXPECT_NE (decoder.getErrorMessage ().find ("version 9"), std::string::npos) << decoder.getErrorMessage ();
  EXPECT_FALSE (decode ("ply\nformat binary_little_endian 1.0\n", 1, out, decoder));
  EXPECT_NE (decoder.getErrorMessage ().find ("not a ppss stream"), std::string::npos);
  EXPECT_FALSE (decode ("", 1, out, decoder));
  EXPECT_NE (decoder.getErrorMessage ().find ("truncated"), std::string::npos);
  // A stream announcing more points than the decoder accepts.
  PPSSCodec<pcl::PointXYZ> limited;
  limited.setMaxDecodedPoints (1000);
  EXPECT_FALSE (decode (stream, 1, out, limited));
  EXPECT_NE (limited.getErrorMessage ().find ("max_points"), std::string::npos) << limited.getErrorMessage ();
}

TEST (PPSSCodec, NeighbourhoodContextsCodeTheBunnysDisplacementsInFewerBits)
{
  PCL_PPSS_REQUIRE_DATA ();
  const auto bunny = test::loadCloud ("bunny.pcd");
  PPSSCodec<pcl::PointXYZ> per_level, neighbourhood;
  per_level.setContextMode (codec::ContextMode::PerLevel);
  const std::string a = encode (*bunny, 1e-4, 0, per_level);
  const std::string b = encode (*bunny, 1e-4, 0, neighbourhood);
  // Same points (the contexts change only the coding), fewer bits.
  expectIdentical (per_level.getHierarchy (), neighbourhood.getHierarchy ());
  EXPECT_LT (neighbourhood.getStatistics ().mean_bits_per_displacement,
             0.97 * per_level.getStatistics ().mean_bits_per_displacement);
  PPSSCodec<pcl::PointXYZ> decoder;
  Cloud out;
  ASSERT_TRUE (decode (a, 0, out, decoder)) << decoder.getErrorMessage ();
  expectIdentical (decoder.getHierarchy (), per_level.getHierarchy ());
}

TEST (PPSSCodec, OtherPointTypesAndBadInput)
{
  PCL_PPSS_REQUIRE_DATA ();
  const auto fandisk = test::loadCloud ("fandisk.pcd");
  pcl::PointCloud<pcl::PointNormal> with_normals;
  for (const auto& p : *fandisk)
  {
    pcl::PointNormal q;
    q.x = p.x;
    q.y = p.y;
    q.z = p.z;
    with_normals.push_back (q);
  }
  pcl::PointNormal nan_point;
  nan_point.x = NAN;
  with_normals.push_back (nan_point);
  PPSSCodec<pcl::PointNormal> codec;
  codec.setErrorBound (1e-3);
  codec.setNumberOfLevels (1);
  std::ostringstream out;
  ASSERT_TRUE (codec.encode (with_normals, out)) << codec.getErrorMessage ();
  EXPECT_EQ (codec.getSkippedNonFiniteCount (), 1u);
  std::istringstream in (out.str ());
  pcl::PointCloud<pcl::PointNormal> decoded;
  ASSERT_TRUE (codec.decode (in, decoded));
  EXPECT_EQ (decoded.size (), codec.getHierarchy ().points.size ());
  EXPECT_NEAR (Eigen::Vector3f (decoded[5].normal_x, decoded[5].normal_y, decoded[5].normal_z).norm (), 1.0f, 1e-5f);

  PPSSCodec<pcl::PointXYZ> bad;
  std::ostringstream sink;
  EXPECT_FALSE (bad.encode (Cloud (), sink));
  EXPECT_NE (bad.getErrorMessage ().find ("at least 16"), std::string::npos);
  Cloud same (20, 1, pcl::PointXYZ (1, 2, 3));
  EXPECT_FALSE (bad.encode (same, sink));
  EXPECT_NE (bad.getErrorMessage ().find ("no extent"), std::string::npos) << bad.getErrorMessage ();
  for (const double e : {0.0, -1e-3, 1.0, static_cast<double> (NAN)})
  {
    bad.setErrorBound (e);
    EXPECT_FALSE (bad.encode (*fandisk, sink)) << e;
    EXPECT_NE (bad.getErrorMessage ().find ("error bound"), std::string::npos);
  }
  bad.setErrorBound (1e-12); // a grid finer than 2^21 cells per axis
  EXPECT_FALSE (bad.encode (*fandisk, sink));
  EXPECT_NE (bad.getErrorMessage ().find ("too fine"), std::string::npos) << bad.getErrorMessage ();
  bad.setErrorBound (1e-3);
  bad.setNumberOfLevels (17);
  EXPECT_FALSE (bad.encode (*fandisk, sink));
  EXPECT_TRUE (sink.str ().empty ()) << "a failed encode wrote bytes";
}

} // namespace

TEST (PPSSCodec, ColouredAndIntensityCloudsKeepTheirAttributes)
{
  // A jittered sphere with a colour and an intensity ramp, through PPSSCodec<PointXYZRGB> and
  // <PointXYZI>: decoded values follow the ramp within the bounds plus the ramp's change between a
  // decoded point and its nearest input point, and a geometry-only decode gives the same points.
  std::mt19937_64 rng (5);
  std::normal_distribution<double> normal (0.0, 1.0);
  pcl::PointCloud<pcl::PointXYZRGB> colored;
  pcl::PointCloud<pcl::PointXYZI> intense;
  for (int k = 0; k < 6000; ++k)
  {
    Eigen::Vector3d d (normal (rng), normal (rng), normal (rng));
    d.normalize ();
    pcl::PointXYZRGB p;
    p.x = float (d.x ()), p.y = float (d.y ()), p.z = float (d.z ());
    p.r = std::uint8_t (std::lround (127.5 * (1.0 + d.z ())));
    p.g = 40;
    p.b = std::uint8_t (255 - p.r);
    colored.push_back (p);
    pcl::PointXYZI q;
    q.x = p.x, q.y = p.y, q.z = p.z;
    q.intensity = float (500.0 + 100.0 * d.x ());
    intense.push_back (q);
  }
  PPSSCodec<pcl::PointXYZRGB> color_codec;
  color_codec.setErrorBound (1e-3);
  std::vector<std::uint8_t> stream;
  {
    // The default bounds: chosen per cloud from codec::color_bound_ladder (tests/codec/test_color_loss.cpp).
    ASSERT_TRUE (color_codec.encode (colored, stream)) << color_codec.getErrorMessage ();
    codec::StreamHeader header;
    codec::CodecStatistics described;
    std::string error;
    ASSERT_TRUE (codec::describeStream (stream.data (), stream.size (), header, described, error)) << error;
    bool on_ladder = false;
    for (const auto& pair : codec::color_bound_ladder)
      on_ladder = on_ladder || (header.luma_error == pair[0] && header.chroma_error == pair[1]);
    EXPECT_TRUE (on_ladder) << int (header.luma_error) << ", " << int (header.chroma_error);
  }
  color_codec.setColorError (2, 4);
  ASSERT_TRUE (color_codec.encode (colored, stream)) << color_codec.getErrorMessage ();
  EXPECT_GT (color_codec.getStatistics ().attribute_bytes, 0u);
  pcl::PointCloud<pcl::PointXYZRGB> decoded;
  ASSERT_TRUE (color_codec.decode (stream.data (), stream.size (), decoded)) << color_codec.getErrorMessage ();
  ASSERT_GT (decoded.size (), 1000u);
  double worst = 0.0;
  for (const auto& p : decoded)
  {
    worst = std::max (worst, std::abs (p.r - 127.5 * (1.0 + p.z)));
    ASSERT_NEAR (p.g, 40, 6) << "green: the chroma bound 4 and the luma bound 2";
  }
  // Bounds 2 (Y) and 4 (Co, Cg) allow about 6 levels in r; the ramp moves up to ~4 levels between
  // neighbouring input points (6,000 points on the unit sphere: spacing about 0.05).
  EXPECT_LT (worst, 14.0);
  pcl::PointCloud<pcl::PointXYZ> geometry;
  ASSERT_TRUE (color_codec.decode (stream.data (), stream.size (), geometry));
  ASSERT_EQ (geometry.size (), decoded.size ());
  for (std::size_t k = 0; k < geometry.size (); ++k)
    ASSERT_EQ (geometry[k].getVector3fMap (), decoded[k].getVector3fMap ()) << k;

  PPSSCodec<pcl::PointXYZI> intensity_codec;
  intensity_codec.setErrorBound (1e-3);
  intensity_codec.setIntensityError (0.5);
  ASSERT_TRUE (intensity_codec.encode (intense, stream)) << intensity_codec.getErrorMessage ();
  pcl::PointCloud<pcl::PointXYZI> decoded_intensity;
  ASSERT_TRUE (intensity_codec.decode (stream.data (), stream.size (), decoded_intensity));
  worst = 0.0;
  for (const auto& p : decoded_intensity)
    worst = std::max (worst, std::abs (p.intensity - (500.0 + 100.0 * p.x)));
  EXPECT_LT (worst, 8.0); // the bound 0.5, plus 100 per unit over the nearest input point's offset

  // Geometry only, on request: no attribute chunk.
  PPSSCodec<pcl::PointXYZRGB> plain;
  plain.setErrorBound (1e-3);
  plain.setCodeAttributes (false);
  ASSERT_TRUE (plain.encode (colored, stream)) << plain.getErrorMessage ();
  EXPECT_EQ (plain.getStatistics ().attribute_bytes, 0u);
}

namespace {

/** \brief \a n jittered points on the unit sphere with a colour ramp in z (alpha \a alpha where the
 * type has one) or an intensity ramp in x. */
template <typename PointT>
pcl::PointCloud<PointT>
attributedSphere (int n, std::uint8_t alpha = 255)
{
  std::mt19937_64 rng (11);
  std::normal_distribution<double> normal (0.0, 1.0);
  pcl::PointCloud<PointT> cloud;
  for (int k = 0; k < n; ++k)
  {
    Eigen::Vector3d d (normal (rng), normal (rng), normal (rng));
    d.normalize ();
    PointT p;
    p.x = float (d.x ()), p.y = float (d.y ()), p.z = float (d.z ());
    if constexpr (pcl::traits::has_color_v<PointT>)
    {
      p.r = std::uint8_t (std::lround (127.5 * (1.0 + d.z ())));
      p.g = 40;
      p.b = std::uint8_t (255 - p.r);
      p.a = alpha;
    }
    if constexpr (pcl::traits::has_intensity_v<PointT>)
      p.intensity = float (500.0 + 100.0 * d.x ());
    cloud.push_back (p);
  }
  return cloud;
}

} // namespace

TEST (PPSSCodec, KeptAttributesAreTheEncodersReconstructionInEveryPointType)
{
  // PointXYZRGBA in (alpha not coded), then PointNormal (without and with setKeepAttributes),
  // PointXYZRGBA and PointXYZRGBNormal out: every decode gives the encoder's rows, in its fields.
  const auto colored = attributedSphere<pcl::PointXYZRGBA> (4000, 7);
  PPSSCodec<pcl::PointXYZRGBA> codec;
  codec.setErrorBound (1e-3);
  std::vector<std::uint8_t> stream;
  ASSERT_TRUE (codec.encode (colored, stream)) << codec.getErrorMessage ();
  const codec::DecodedAttributes reconstruction = codec.getDecodedAttributes ();
  ASSERT_EQ (reconstruction.kind, codec::AttributeKind::Color);
  ASSERT_EQ (reconstruction.values.size (), codec.getHierarchy ().points.size ());

  pcl::PointCloud<pcl::PointNormal> plain;
  ASSERT_TRUE (codec.decode (stream.data (), stream.size (), plain));
  EXPECT_EQ (codec.getDecodedAttributes ().kind, codec::AttributeKind::None) << "skipped without a field";
  codec.setKeepAttributes (true);
  ASSERT_TRUE (codec.decode (stream.data (), stream.size (), plain));
  EXPECT_EQ (codec.getDecodedAttributes ().kind, codec::AttributeKind::Color);
  EXPECT_EQ (codec.getDecodedAttributes ().values.values, reconstruction.values.values);

  pcl::PointCloud<pcl::PointXYZRGBA> rgba;
  pcl::PointCloud<pcl::PointXYZRGBNormal> rgb_normal;
  ASSERT_TRUE (codec.decode (stream.data (), stream.size (), rgba));
  ASSERT_TRUE (codec.decode (stream.data (), stream.size (), rgb_normal));
  ASSERT_EQ (rgba.size (), reconstruction.values.size ());
  ASSERT_EQ (rgb_normal.size (), rgba.size ());
  for (std::size_t k = 0; k < rgba.size (); ++k)
  {
    const float* row = reconstruction.values.row (k);
    ASSERT_EQ (rgba[k].r, detail::colorChannel (row[0])) << k;
    ASSERT_EQ (rgba[k].g, detail::colorChannel (row[1])) << k;
    ASSERT_EQ (rgba[k].b, detail::colorChannel (row[2])) << k;
    ASSERT_EQ (rgba[k].a, 255) << "alpha is not coded: decoded opaque";
    ASSERT_EQ (rgb_normal[k].rgba & 0xffffffu, rgba[k].rgba & 0xffffffu) << k;
    ASSERT_EQ (rgb_normal[k].getVector3fMap (), rgba[k].getVector3fMap ()) << k;
  }
}

TEST (PPSSCodec, IntensityThroughPointXYZINormalAndPointXYZI)
{
  const auto intense = attributedSphere<pcl::PointXYZINormal> (4000);
  PPSSCodec<pcl::PointXYZINormal> codec;
  codec.setErrorBound (1e-3);
  codec.setIntensityError (0.5);
  EXPECT_EQ (codec.getIntensityError (), 0.5);
  std::vector<std::uint8_t> stream;
  ASSERT_TRUE (codec.encode (intense, stream)) << codec.getErrorMessage ();
  const codec::DecodedAttributes reconstruction = codec.getDecodedAttributes ();
  ASSERT_EQ (reconstruction.kind, codec::AttributeKind::Intensity);
  pcl::PointCloud<pcl::PointXYZINormal> with_normals;
  pcl::PointCloud<pcl::PointXYZI> without;
  ASSERT_TRUE (codec.decode (stream.data (), stream.size (), with_normals));
  ASSERT_TRUE (codec.decode (stream.data (), stream.size (), without));
  ASSERT_EQ (with_normals.size (), reconstruction.values.size ());
  ASSERT_EQ (without.size (), with_normals.size ());
  double worst = 0.0;
  for (std::size_t k = 0; k < without.size (); ++k)
  {
    ASSERT_EQ (with_normals[k].intensity, reconstruction.values.row (k)[0]) << k;
    ASSERT_EQ (without[k].intensity, with_normals[k].intensity) << k;
    worst = std::max (worst, std::abs (without[k].intensity - (500.0 + 100.0 * without[k].x)));
  }
  EXPECT_LT (worst, 8.0); // the bound 0.5, plus 100 per unit over the nearest input point's offset
}
