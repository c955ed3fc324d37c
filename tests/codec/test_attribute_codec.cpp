// SPDX-License-Identifier: BSD-3-Clause
// Colour and intensity in the .ppss stream (format 4): the YCoCg-R transform, the attribute quantizer
// and coder, and whole streams of a coloured sphere.
#include <pcl_ppss/codec/attribute_coder.h>
#include <pcl_ppss/codec/color_transform.h>
#include <pcl_ppss/codec/detail/stream_format.h>
#include <pcl_ppss/codec/stream_codec.h>

#include <pcl/kdtree/kdtree_flann.h>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <cstring>
#include <map>
#include <random>
#include <utility>

using namespace pcl_ppss;
using namespace pcl_ppss::codec;

namespace {

TEST (ColorTransform, YCoCgRRoundTripOfEveryColour)
{
  std::size_t wrong = 0, out_of_range = 0;
  for (std::int32_t r = 0; r < 256; ++r)
    for (std::int32_t g = 0; g < 256; ++g)
      for (std::int32_t b = 0; b < 256; ++b)
      {
        const YCoCg c = rgbToYCoCg (r, g, b);
        out_of_range += (c.y < 0 || c.y > 255 || c.co < -255 || c.co > 255 || c.cg < -255 || c.cg > 255) ? 1 : 0;
        std::int32_t rgb[3];
        yCoCgToRgb (c, rgb);
        wrong += (rgb[0] != r || rgb[1] != g || rgb[2] != b) ? 1 : 0;
      }
  EXPECT_EQ (wrong, 0u);
  EXPECT_EQ (out_of_range, 0u);
  EXPECT_EQ (floorHalf (-3), -2);
  EXPECT_EQ (floorHalf (-1), -1);
  EXPECT_EQ (floorHalf (3), 1);
}

TEST (ColorTransform, CorruptCodedValuesGiveColoursInRange)
{
  // Values a corrupt stream can decode to (far beyond int, infinite, NaN) become colours in 0..255;
  // valid ones convert as before.
  refine::AttributeTable coded;
  coded.channels = 3;
  const float inf = std::numeric_limits<float>::infinity (), nan = std::numeric_limits<float>::quiet_NaN ();
  coded.values = {-1.09951e12f, 3e9f, -3e9f, inf, -inf, nan, 100.0f, 20.0f, -10.0f};
  const auto rgb = codec::fromCodedChannels (codec::AttributeKind::Color, coded);
  for (const float v : rgb.values)
    EXPECT_TRUE (v >= 0.0f && v <= 255.0f) << v;
  refine::AttributeTable valid;
  valid.channels = 3;
  valid.values = {100.0f, 20.0f, -10.0f};
  const auto row = codec::fromCodedChannels (codec::AttributeKind::Color, valid);
  EXPECT_EQ (std::vector<float> (rgb.values.end () - 3, rgb.values.end ()), row.values);
  const auto back = codec::toCodedChannels (codec::AttributeKind::Color, row);
  EXPECT_EQ (back.values, valid.values);
}

TEST (AttributeQuantizer, EveryIntegerWithinItsBound)
{
  for (unsigned int e = 0; e <= 6; ++e)
  {
    const ChannelQuantizer q = channelQuantizers (AttributeKind::Color, e, e, 0.0)[0];
    for (int v = -300; v <= 300; ++v)
      ASSERT_LE (std::abs (q.value (q.index (v)) - v), static_cast<double> (e)) << "e " << e << " v " << v;
  }
  const ChannelQuantizer intensity = channelQuantizers (AttributeKind::Intensity, 0, 0, 0.25)[0];
  for (double v = -10.0; v < 10.0; v += 0.01)
    ASSERT_LE (std::abs (intensity.value (intensity.index (v)) - v), 0.25 + 1e-12);
}

TEST (AttributeCoder, RowsRoundTripWithBothPredictions)
{
  std::mt19937 rng (3);
  refine::AttributeTable targets;
  targets.channels = 3;
  for (int k = 0; k < 3000; ++k)
  {
    const float y = static_cast<float> (rng () % 256);
    targets.values.insert (targets.values.end (), {y, static_cast<float> (static_cast<int> (rng () % 511) - 255),
                                                   static_cast<float> (k % 7 == 0 ? 200 : 3)});
  }
  const auto quantizers = channelQuantizers (AttributeKind::Color, 1, 3, 0.0);
  for (const RowPrediction prediction : {RowPrediction::Previous, RowPrediction::InPlace})
  {
    refine::AttributeTable encoded = targets, decoded = targets;
    for (float& v : encoded.values)
      v = std::floor (v * 0.5f); // an in-place prediction (ignored by Previous)
    decoded.values = encoded.values;
    std::vector<std::uint8_t> payload;
    std::string error;
    ASSERT_TRUE (encodeAttributeRows (targets, quantizers, prediction, 100, 3000, encoded, nullptr, payload, error))
      << error;
    ASSERT_TRUE (decodeAttributeRows (payload.data (), payload.size (), quantizers, prediction, 100, 3000, decoded,
                                      nullptr, error))
      << error;
    EXPECT_EQ (encoded.values, decoded.values);
    for (std::size_t k = 100; k < 3000; ++k)
      for (std::size_t c = 0; c < 3; ++c)
        ASSERT_LE (std::abs (decoded.row (k)[c] - targets.row (k)[c]), c == 0 ? 1.0f : 3.0f);
    EXPECT_FALSE (decodeAttributeRows (payload.data (), payload.size () / 2, quantizers, prediction, 100, 3000, decoded,
                                       nullptr, error));
    EXPECT_FALSE (decodeAttributeRows (payload.data (), payload.size (), quantizers, prediction, 100, 2999, decoded,
                                       nullptr, error));
  }
}

TEST (AttributeCoder, TheSpreadSelectsTheModelsOnBothSides)
{
  // Rows whose residuals are large exactly where the spread says so: with the spread as a context the
  // payload is smaller, the decoder given the same spread decodes the rows, and one given none does not.
  std::mt19937 rng (5);
  refine::AttributeTable targets, prediction, spread;
  targets.channels = prediction.channels = spread.channels = 1;
  for (int k = 0; k < 4000; ++k)
  {
    const bool textured = (k / 50) % 2 == 1;
    const float base = static_cast<float> (rng () % 200);
    const float residual = textured ? static_cast<float> (static_cast<int> (rng () % 61) - 30) : 0.0f;
    prediction.values.push_back (base);
    targets.values.push_back (base + residual);
    spread.values.push_back (textured ? 20.0f : 0.0f);
  }
  // One channel, so one quantizer (the luma's).
  const std::vector<ChannelQuantizer> quantizers{channelQuantizers (AttributeKind::Color, 1, 1, 0.0)[0]};
  refine::AttributeTable with = prediction, without = prediction;
  std::vector<std::uint8_t> payload, plain;
  std::string error;
  ASSERT_TRUE (
    encodeAttributeRows (targets, quantizers, RowPrediction::InPlace, 0, 4000, with, &spread, payload, error))
    << error;
  ASSERT_TRUE (
    encodeAttributeRows (targets, quantizers, RowPrediction::InPlace, 0, 4000, without, nullptr, plain, error))
    << error;
  EXPECT_EQ (with.values, without.values);
  EXPECT_LT (payload.size (), plain.size ());
  refine::AttributeTable decoded = prediction;
  ASSERT_TRUE (decodeAttributeRows (payload.data (), payload.size (), quantizers, RowPrediction::InPlace, 0, 4000,
                                    decoded, &spread, error))
    << error;
  EXPECT_EQ (decoded.values, with.values);
  decoded = prediction;
  const bool ok = decodeAttributeRows (payload.data (), payload.size (), quantizers, RowPrediction::InPlace, 0, 4000,
                                       decoded, nullptr, error);
  EXPECT_TRUE (!ok || decoded.values != with.values);
}

TEST (AttributeCoder, QuantizersThatDoNotMatchTheChannelsAreRefused)
{
  // One intensity channel given the three colour quantizers, and three colour channels given one:
  // both coders refuse them (they would read past the rows) and leave the table as it was.
  refine::AttributeTable one, three;
  one.channels = 1;
  one.values.assign (50, 7.0f);
  three.channels = 3;
  three.values.assign (150, 7.0f);
  const auto colour = channelQuantizers (AttributeKind::Color, 1, 1, 0.0);
  const auto intensity = channelQuantizers (AttributeKind::Intensity, 0, 0, 0.5);
  for (const auto& [table, quantizers] : {std::make_pair (one, colour), std::make_pair (three, intensity)})
  {
    refine::AttributeTable rows = table;
    std::vector<std::uint8_t> payload{1, 2, 3};
    std::string error;
    EXPECT_FALSE (
      encodeAttributeRows (table, quantizers, RowPrediction::Previous, 0, 50, rows, nullptr, payload, error));
    EXPECT_NE (error.find ("quantizers for a table of " + std::to_string (table.channels) + " channels"),
               std::string::npos)
      << error;
    EXPECT_TRUE (payload.empty ());
    EXPECT_EQ (rows.values, table.values);
    // A payload that is valid for the table's own quantizers.
    const auto own = table.channels == 1 ? intensity : colour;
    ASSERT_TRUE (encodeAttributeRows (table, own, RowPrediction::Previous, 0, 50, rows, nullptr, payload, error))
      << error;
    error.clear ();
    EXPECT_FALSE (decodeAttributeRows (payload.data (), payload.size (), quantizers, RowPrediction::Previous, 0, 50,
                                       rows, nullptr, error));
    EXPECT_NE (error.find ("channels (one quantizer per channel)"), std::string::npos) << error;
  }
  // Rows beyond the table are refused too.
  refine::AttributeTable rows = one;
  std::vector<std::uint8_t> payload;
  std::string error;
  EXPECT_FALSE (encodeAttributeRows (one, intensity, RowPrediction::Previous, 40, 51, rows, nullptr, payload, error));
  EXPECT_NE (error.find ("beyond"), std::string::npos) << error;
}

/** A sphere of radius 1 (Fibonacci points) with a colour ramp over its height and around it. */
pcl::PointCloud<pcl::PointXYZ>::Ptr
sphere (std::size_t n, refine::AttributeTable& colour, refine::AttributeTable& intensity)
{
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  colour.channels = 3;
  intensity.channels = 1;
  const double golden = M_PI * (3.0 - std::sqrt (5.0));
  for (std::size_t k = 0; k < n; ++k)
  {
    const double z = 1.0 - 2.0 * (static_cast<double> (k) + 0.5) / static_cast<double> (n);
    const double r = std::sqrt (1.0 - z * z), phi = golden * static_cast<double> (k);
    cloud->push_back (pcl::PointXYZ (static_cast<float> (r * std::cos (phi)), static_cast<float> (r * std::sin (phi)),
                                     static_cast<float> (z)));
    colour.values.push_back (std::round (static_cast<float> (40.0 + 80.0 * (z + 1.0))));
    colour.values.push_back (std::round (static_cast<float> (120.0 + 90.0 * std::cos (phi))));
    colour.values.push_back (std::round (static_cast<float> (60.0 + 50.0 * (1.0 - z))));
    intensity.values.push_back (static_cast<float> (1000.0 + 300.0 * std::sin (3.0 * z) + 40.0 * std::cos (phi)));
  }
  return cloud;
}

struct Sphere
{
  refine::AttributeTable colour, intensity;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = sphere (6000, colour, intensity);
};

const Sphere&
theSphere ()
{
  static const Sphere s;
  return s;
}

EncoderOptions
optionsFor (AttributeKind kind, double luma, double chroma, double intensity)
{
  EncoderOptions options;
  options.error_bound = 1e-3;
  options.threads = 2;
  options.attribute_kind = kind;
  options.attributes = kind == AttributeKind::Color ? theSphere ().colour : theSphere ().intensity;
  options.color_error = luma;
  options.chroma_error = chroma;
  options.intensity_error = intensity;
  return options;
}

struct Encoded
{
  std::vector<std::uint8_t> stream;
  refine::Hierarchy reconstruction;
  DecodedAttributes attributes;
  CodecStatistics statistics;
};

Encoded
encode (const EncoderOptions& options)
{
  Encoded out;
  std::string error;
  EXPECT_TRUE (
    encodePointSet (theSphere ().cloud, options, out.stream, out.reconstruction, out.attributes, out.statistics, error))
    << error;
  return out;
}

/** The chunks of a stream after its header: (offset, tag, payload). */
struct Chunk
{
  std::size_t offset = 0;
  std::uint8_t tag = 0;
  std::vector<std::uint8_t> payload;
};

std::vector<Chunk>
chunksOf (const std::vector<std::uint8_t>& stream)
{
  StreamHeader header;
  std::size_t position = 0;
  std::string error;
  EXPECT_EQ (detail::readHeader (stream.data (), stream.size (), header, position, error), detail::ReadStatus::Ok);
  std::vector<Chunk> chunks;
  while (position < stream.size ())
  {
    Chunk chunk;
    chunk.offset = position;
    chunk.tag = stream[position];
    const std::uint8_t* payload = nullptr;
    std::size_t size = 0;
    if (detail::readChunk (stream.data (), stream.size (), position, chunk.tag, payload, size, error) !=
        detail::ReadStatus::Ok)
      break;
    chunk.payload.assign (payload, payload + size);
    chunks.push_back (chunk);
  }
  return chunks;
}

/** The target of every reconstructed point: the attribute of its nearest input point. */
refine::AttributeTable
targetsOf (const refine::Hierarchy& hierarchy, const refine::AttributeTable& input)
{
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (theSphere ().cloud);
  refine::AttributeTable targets;
  targets.channels = input.channels;
  pcl::Indices index (1);
  std::vector<float> d2 (1);
  for (const auto& p : hierarchy.points)
  {
    tree.nearestKSearch (p, 1, index, d2);
    const float* row = input.row (static_cast<std::size_t> (index[0]));
    targets.values.insert (targets.values.end (), row, row + input.channels);
  }
  return targets;
}

bool
decode (const std::vector<std::uint8_t>& stream, const DecoderOptions& options, refine::Hierarchy& result,
        DecodedAttributes& attributes, CodecStatistics& statistics, std::string& error)
{
  return decodePointSet (stream.data (), stream.size (), options, result, attributes, statistics, error);
}

void
expectSameGeometry (const refine::Hierarchy& a, const refine::Hierarchy& b)
{
  ASSERT_EQ (a.points.size (), b.points.size ());
  EXPECT_EQ (std::memcmp (a.points.data (), b.points.data (), a.points.size () * sizeof (pcl::PointXYZ)), 0);
  EXPECT_EQ (a.level_offsets, b.level_offsets);
}

TEST (AttributeStream, ColourWithinItsBoundsAndTheGeometryChunksUnchanged)
{
  const Encoded plain = encode (optionsFor (AttributeKind::None, 0, 0, 0));
  for (const auto& [luma, chroma] : std::vector<std::pair<int, int>>{{0, 0}, {2, 5}})
  {
    const Encoded coloured = encode (optionsFor (AttributeKind::Color, luma, chroma, 0));
    ASSERT_EQ (coloured.stream[4], stream_version);
    ASSERT_EQ (plain.stream[4], stream_version);
    // The same chunks but the attribute ones, byte for byte.
    std::vector<Chunk> geometry;
    for (const auto& chunk : chunksOf (coloured.stream))
      if (chunk.tag != detail::attribute_chunk_tag)
        geometry.push_back (chunk);
    const std::vector<Chunk> expected = chunksOf (plain.stream);
    ASSERT_EQ (geometry.size (), expected.size ());
    for (std::size_t k = 0; k < geometry.size (); ++k)
    {
      EXPECT_EQ (geometry[k].tag, expected[k].tag);
      EXPECT_EQ (geometry[k].payload, expected[k].payload) << "chunk " << k;
    }
    EXPECT_EQ (chunksOf (coloured.stream).size (), 2 * expected.size () - 1); // A after B and after every L
    expectSameGeometry (coloured.reconstruction, plain.reconstruction);

    refine::Hierarchy decoded;
    DecodedAttributes attributes;
    CodecStatistics statistics;
    std::string error;
    ASSERT_TRUE (decode (coloured.stream, DecoderOptions (), decoded, attributes, statistics, error)) << error;
    expectSameGeometry (decoded, coloured.reconstruction);
    ASSERT_EQ (attributes.kind, AttributeKind::Color);
    EXPECT_EQ (attributes.levels, static_cast<int> (decoded.statistics.size ()));
    EXPECT_EQ (attributes.values.values, coloured.attributes.values.values);
    EXPECT_EQ (statistics.attribute_bytes, coloured.statistics.attribute_bytes);
    ASSERT_EQ (attributes.values.size (), decoded.points.size ());
    const refine::AttributeTable targets = targetsOf (decoded, theSphere ().colour);
    std::size_t exact = 0;
    for (std::size_t k = 0; k < decoded.points.size (); ++k)
    {
      const float* a = attributes.values.row (k);
      const float* t = targets.row (k);
      const YCoCg c = rgbToYCoCg (static_cast<int> (a[0]), static_cast<int> (a[1]), static_cast<int> (a[2]));
      const YCoCg ct = rgbToYCoCg (static_cast<int> (t[0]), static_cast<int> (t[1]), static_cast<int> (t[2]));
      ASSERT_LE (std::abs (c.y - ct.y), luma) << k;
      ASSERT_LE (std::abs (c.co - ct.co), chroma) << k;
      ASSERT_LE (std::abs (c.cg - ct.cg), chroma) << k;
      exact += (a[0] == t[0] && a[1] == t[1] && a[2] == t[2]) ? 1 : 0;
    }
    if (luma == 0 && chroma == 0)
    {
      EXPECT_EQ (exact, decoded.points.size ());
    }
  }
}

/** The blended target of every reconstructed point: the mean of its nearest input point's row and the
 * rows of the input points whose nearest reconstructed point it is (in YCoCg-R for a colour). */
std::vector<std::array<double, 3>>
blendedTargetsOf (const refine::Hierarchy& hierarchy, const refine::AttributeTable& input)
{
  std::vector<std::array<double, 3>> sums;
  std::vector<double> counts (hierarchy.points.size (), 1.0);
  const auto coded = [&] (std::size_t i) {
    const float* c = input.row (i);
    const YCoCg y = rgbToYCoCg (static_cast<int> (c[0]), static_cast<int> (c[1]), static_cast<int> (c[2]));
    return std::array<double, 3>{double (y.y), double (y.co), double (y.cg)};
  };
  pcl::KdTreeFLANN<pcl::PointXYZ> to_input, to_decoded;
  to_input.setInputCloud (theSphere ().cloud);
  to_decoded.setInputCloud (pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> (hierarchy.points));
  pcl::Indices index (1);
  std::vector<float> d2 (1);
  for (const auto& p : hierarchy.points)
  {
    to_input.nearestKSearch (p, 1, index, d2);
    sums.push_back (coded (static_cast<std::size_t> (index[0])));
  }
  for (std::size_t i = 0; i < theSphere ().cloud->size (); ++i)
  {
    to_decoded.nearestKSearch ((*theSphere ().cloud)[i], 1, index, d2);
    const auto c = coded (i);
    for (int j = 0; j < 3; ++j)
      sums[static_cast<std::size_t> (index[0])][j] += c[j];
    counts[static_cast<std::size_t> (index[0])] += 1.0;
  }
  for (std::size_t k = 0; k < sums.size (); ++k)
    for (int j = 0; j < 3; ++j)
      sums[k][j] /= counts[k];
  return sums;
}

TEST (AttributeStream, BlendedTargetsBoundTheColoursAndKeepTheGeometry)
{
  EncoderOptions options = optionsFor (AttributeKind::Color, 2, 5, 0);
  const Encoded nearest = encode (options);
  options.blend_attribute_targets = true;
  const Encoded blended = encode (options);
  expectSameGeometry (blended.reconstruction, nearest.reconstruction);
  EXPECT_NE (blended.attributes.values.values, nearest.attributes.values.values);
  refine::Hierarchy decoded;
  DecodedAttributes attributes;
  CodecStatistics statistics;
  std::string error;
  ASSERT_TRUE (decode (blended.stream, DecoderOptions (), decoded, attributes, statistics, error)) << error;
  EXPECT_EQ (attributes.values.values, blended.attributes.values.values);
  const auto targets = blendedTargetsOf (decoded, theSphere ().colour);
  ASSERT_EQ (attributes.values.size (), targets.size ());
  std::size_t blends = 0;
  for (std::size_t k = 0; k < targets.size (); ++k)
  {
    const float* a = attributes.values.row (k);
    const YCoCg c = rgbToYCoCg (static_cast<int> (a[0]), static_cast<int> (a[1]), static_cast<int> (a[2]));
    // Within the bound of the target rounded to an integer (the quantizer's first step), and the
    // decoded rgb clamped to 0..255 (none is near the cube's faces here).
    ASSERT_LE (std::abs (c.y - std::floor (targets[k][0] + 0.5)), 2.0) << k;
    ASSERT_LE (std::abs (c.co - std::floor (targets[k][1] + 0.5)), 5.0) << k;
    ASSERT_LE (std::abs (c.cg - std::floor (targets[k][2] + 0.5)), 5.0) << k;
    blends += targets[k][0] != std::floor (targets[k][0]) ? 1 : 0;
  }
  EXPECT_GT (blends, targets.size () / 10); // the targets are blends, not input colours
  // The same stream for one and two threads.
  options.threads = 1;
  EXPECT_EQ (encode (options).stream, blended.stream);
}

TEST (AttributeStream, GeometryOnlyDecodeSkipsTheAttributes)
{
  const Encoded coloured = encode (optionsFor (AttributeKind::Color, 1, 2, 0));
  refine::Hierarchy full, geometry;
  DecodedAttributes full_attributes, no_attributes;
  CodecStatistics statistics;
  std::string error;
  ASSERT_TRUE (decode (coloured.stream, DecoderOptions (), full, full_attributes, statistics, error)) << error;
  DecoderOptions options;
  options.geometry_only = true;
  // A corrupt attribute chunk is not even looked at.
  std::vector<std::uint8_t> corrupt = coloured.stream;
  const std::vector<Chunk> chunks = chunksOf (corrupt);
  corrupt[chunks[1].offset + detail::chunk_overhead + 6] ^= 0x5A;
  ASSERT_EQ (chunks[1].tag, detail::attribute_chunk_tag);
  ASSERT_TRUE (decode (corrupt, options, geometry, no_attributes, statistics, error)) << error;
  expectSameGeometry (geometry, full);
  EXPECT_EQ (no_attributes.kind, AttributeKind::None);
  EXPECT_EQ (no_attributes.levels, -1);
  // A full decode refuses it: a CRC mismatch is an error, as in every chunk.
  EXPECT_FALSE (decode (corrupt, DecoderOptions (), geometry, no_attributes, statistics, error));
  EXPECT_NE (error.find ("attributes"), std::string::npos) << error;
  EXPECT_NE (error.find ("CRC"), std::string::npos) << error;
}

TEST (AttributeStream, ACutInsideALevelsAttributesKeepsItsGeometry)
{
  const Encoded coloured = encode (optionsFor (AttributeKind::Color, 1, 2, 0));
  const std::vector<Chunk> chunks = chunksOf (coloured.stream);
  ASSERT_GE (chunks.size (), 7u); // B A S L A L A ...
  ASSERT_EQ (chunks[4].tag, detail::attribute_chunk_tag);
  const std::size_t base_points = coloured.reconstruction.level_offsets[1];
  {
    // Inside level 1's attribute chunk: level 1's geometry, the base set's attributes only.
    const std::vector<std::uint8_t> cut (coloured.stream.begin (),
                                         coloured.stream.begin () + static_cast<long> (chunks[4].offset + 20));
    refine::Hierarchy decoded;
    DecodedAttributes attributes;
    CodecStatistics statistics;
    std::string error;
    ASSERT_TRUE (decode (cut, DecoderOptions (), decoded, attributes, statistics, error)) << error;
    EXPECT_TRUE (statistics.truncated);
    ASSERT_EQ (decoded.statistics.size (), 1u);
    EXPECT_EQ (decoded.points.size (), coloured.reconstruction.level_offsets[2]);
    EXPECT_EQ (attributes.levels, 0);
    ASSERT_EQ (attributes.values.size (), base_points);
    EXPECT_TRUE (std::equal (attributes.values.values.begin (), attributes.values.values.end (),
                             coloured.attributes.values.values.begin ()));
  }
  {
    // Inside the base set's attribute chunk: refused as truncated, as a cut in the base chunk.
    const std::vector<std::uint8_t> cut (coloured.stream.begin (),
                                         coloured.stream.begin () + static_cast<long> (chunks[1].offset + 12));
    refine::Hierarchy decoded;
    DecodedAttributes attributes;
    CodecStatistics statistics;
    std::string error;
    EXPECT_FALSE (decode (cut, DecoderOptions (), decoded, attributes, statistics, error));
    EXPECT_NE (error.find ("truncated"), std::string::npos) << error;
  }
}

TEST (AttributeStream, IntensityWithinItsBound)
{
  const double bound = 0.5;
  const Encoded encoded = encode (optionsFor (AttributeKind::Intensity, 0, 0, bound));
  ASSERT_EQ (encoded.stream[6], 2); // flags: intensity
  refine::Hierarchy decoded;
  DecodedAttributes attributes;
  CodecStatistics statistics;
  std::string error;
  ASSERT_TRUE (decode (encoded.stream, DecoderOptions (), decoded, attributes, statistics, error)) << error;
  ASSERT_EQ (attributes.kind, AttributeKind::Intensity);
  ASSERT_EQ (attributes.values.size (), decoded.points.size ());
  EXPECT_EQ (attributes.values.values, encoded.attributes.values.values);
  const refine::AttributeTable targets = targetsOf (decoded, theSphere ().intensity);
  for (std::size_t k = 0; k < decoded.points.size (); ++k)
    ASSERT_LE (std::abs (attributes.values.values[k] - targets.values[k]), bound + 1e-3) << k;
}

TEST (AttributeStream, TheSameStreamForOneAndTwoThreads)
{
  EncoderOptions options = optionsFor (AttributeKind::Color, 2, 3, 0);
  const Encoded two = encode (options);
  options.threads = 1;
  const Encoded one = encode (options);
  EXPECT_EQ (one.stream, two.stream);
  EXPECT_EQ (one.attributes.values.values, two.attributes.values.values);
}

TEST (AttributeStream, TheSameDecodedColoursForOneAndTwoThreads)
{
  const Encoded coloured = encode (optionsFor (AttributeKind::Color, 3, 8, 0));
  DecoderOptions one, two;
  one.threads = 1;
  two.threads = 2;
  refine::Hierarchy a, b;
  DecodedAttributes colours_a, colours_b;
  CodecStatistics statistics;
  std::string error;
  ASSERT_TRUE (decode (coloured.stream, one, a, colours_a, statistics, error)) << error;
  ASSERT_TRUE (decode (coloured.stream, two, b, colours_b, statistics, error)) << error;
  expectSameGeometry (a, b);
  EXPECT_EQ (colours_a.values.values, colours_b.values.values);
  EXPECT_EQ (colours_a.values.values, coloured.attributes.values.values);
}

TEST (AttributeStream, TheHeaderAndItsFlags)
{
  const Encoded coloured = encode (optionsFor (AttributeKind::Color, 3, 5, 0));
  StreamHeader header, read;
  std::size_t size = 0;
  std::string error;
  ASSERT_EQ (detail::readHeader (coloured.stream.data (), coloured.stream.size (), header, size, error),
             detail::ReadStatus::Ok);
  EXPECT_EQ (header.version, stream_version);
  EXPECT_EQ (header.flags, 1);
  EXPECT_EQ (header.luma_error, 3);
  EXPECT_EQ (header.chroma_error, 5);
  // Version 6 (docs/FORMAT.md): the frame, the layout byte, the varint point count, 76 bytes of box,
  // bounds, steps and small fields, the varint base count, the level count, one (rho, h) of the
  // halving schedule, the colour bounds (10) and the CRC.
  const auto varint_bytes = [] (std::uint64_t v) { return v < 128 ? 1 : v < 16384 ? 2 : v < 2097152 ? 3 : 4; };
  EXPECT_EQ (size,
             12 + 1 + varint_bytes (header.input_points) + 76 + varint_bytes (header.base_points) + 1 + 16 + 10 + 4);
  const auto rewritten = [&] (const StreamHeader& h) {
    std::vector<std::uint8_t> bytes;
    detail::writeHeader (h, bytes);
    return detail::readHeader (bytes.data (), bytes.size (), read, size, error);
  };
  StreamHeader h = header;
  h.flags = 3; // colour and intensity: not in version 5
  EXPECT_EQ (rewritten (h), detail::ReadStatus::Invalid);
  h = header;
  h.luma_error = 128;
  EXPECT_EQ (rewritten (h), detail::ReadStatus::Invalid);
  h = header;
  h.flags = 2; // intensity without its bound
  EXPECT_EQ (rewritten (h), detail::ReadStatus::Invalid);
  h.intensity_error = 0.5;
  h.luma_error = h.chroma_error = 0;
  EXPECT_EQ (rewritten (h), detail::ReadStatus::Ok) << error;
  h = header;
  h.flags = 0; // version 6 without attributes holds no bounds
  EXPECT_EQ (rewritten (h), detail::ReadStatus::Ok) << error;
  EXPECT_FALSE (read.hasAttributes ());
  EXPECT_EQ (read.luma_error, 0);
  h.version = warm_up_stream_version; // version 5 without attributes: its bounds must be 0 too
  EXPECT_EQ (rewritten (h), detail::ReadStatus::Invalid);
  h.luma_error = h.chroma_error = 0;
  EXPECT_EQ (rewritten (h), detail::ReadStatus::Ok) << error;
  EXPECT_FALSE (read.hasAttributes ());
  EXPECT_EQ (size, 131 + 16 * header.schedule.size ());
  h.version = attribute_stream_version; // version 4 always holds one attribute
  EXPECT_EQ (rewritten (h), detail::ReadStatus::Invalid);
  h = header;
  h.version = attribute_stream_version;
  EXPECT_EQ (rewritten (h), detail::ReadStatus::Ok) << error;
  EXPECT_TRUE (read.hasAttributes ());
  EXPECT_EQ (read.adaptation (), detail::ModelAdaptation::Fixed);
  h = header;
  h.version = 3; // flags are reserved before version 4
  EXPECT_EQ (rewritten (h), detail::ReadStatus::Invalid);
  EXPECT_NE (error.find ("flags"), std::string::npos) << error;
  h.flags = 0;
  EXPECT_EQ (rewritten (h), detail::ReadStatus::Ok) << error;
  EXPECT_EQ (size, 121 + 16 * header.schedule.size ());
}

TEST (AttributeStream, BadAttributeOptionsAreRefused)
{
  std::vector<std::uint8_t> stream;
  refine::Hierarchy reconstruction;
  CodecStatistics statistics;
  std::string error;
  EncoderOptions options = optionsFor (AttributeKind::Color, 1.5, 0, 0);
  EXPECT_FALSE (encodePointSet (theSphere ().cloud, options, stream, reconstruction, statistics, error));
  options = optionsFor (AttributeKind::Color, 1, 1, 0);
  options.schedule = LevelSchedule::Uniform;
  EXPECT_FALSE (encodePointSet (theSphere ().cloud, options, stream, reconstruction, statistics, error));
  options = optionsFor (AttributeKind::Intensity, 0, 0, 0.0);
  EXPECT_FALSE (encodePointSet (theSphere ().cloud, options, stream, reconstruction, statistics, error));
  options = optionsFor (AttributeKind::Color, 1, 1, 0);
  options.attributes.values.resize (30);
  EXPECT_FALSE (encodePointSet (theSphere ().cloud, options, stream, reconstruction, statistics, error));
}

} // namespace
