// SPDX-License-Identifier: BSD-3-Clause
// The pure parts of the codec: range coder, octree base-set coder, displacement coder, stream framing.
#include <pcl_ppss/codec/base_set_coder.h>
#include <pcl_ppss/codec/detail/byte_io.h>
#include <pcl_ppss/codec/detail/range_coder.h>
#include <pcl_ppss/codec/detail/stream_format.h>
#include <pcl_ppss/codec/displacement_coder.h>
#include <pcl_ppss/codec/displacement_predictor.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <set>

using namespace pcl_ppss::codec;
using namespace pcl_ppss::codec::detail;

namespace {

/** Decisions with a skewed, position-dependent probability and raw bit groups, coded and decoded. */
TEST (RangeCoder, RoundTripOfAdaptiveAndRawDecisions)
{
  std::mt19937_64 rng (7);
  std::vector<bool> bits;
  std::vector<std::uint32_t> raws;
  std::vector<std::uint8_t> bytes;
  {
    RangeEncoder encoder (bytes);
    std::vector<AdaptiveBit> models (4);
    for (int i = 0; i < 200000; ++i)
    {
      const double p_one = (i % 4 == 0) ? 0.02 : (i % 4 == 1 ? 0.5 : (i % 4 == 2 ? 0.97 : 0.3));
      const bool bit = std::uniform_real_distribution<double> (0, 1) (rng) < p_one;
      bits.push_back (bit);
      encoder.encode (models[i % 4], bit);
      if (i % 1000 == 0)
      {
        const auto raw = static_cast<std::uint32_t> (rng () & 0xFFFFFFu);
        raws.push_back (raw);
        encoder.encodeRaw (raw, 24);
      }
    }
    encoder.finish ();
  }
  RangeDecoder decoder (bytes.data (), bytes.size ());
  std::vector<AdaptiveBit> models (4);
  std::size_t raw_index = 0;
  for (int i = 0; i < 200000; ++i)
  {
    ASSERT_EQ (decoder.decode (models[i % 4]), bits[i]) << "decision " << i;
    if (i % 1000 == 0)
    {
      ASSERT_EQ (decoder.decodeRaw (24), raws[raw_index++]);
    }
  }
  EXPECT_EQ (decoder.overrun (), 0u);
  EXPECT_EQ (decoder.consumed (), bytes.size ());
  // Compression: the entropy of the mix is about 0.14 + 1 + 0.19 + 0.88 = 2.2 bits per 4 decisions,
  // plus 24 raw bits per 1000: an adaptive coder stays within a few percent of it.
  const double entropy_bits = 50000 * (0.1414 + 1.0 + 0.1944 + 0.8813) + 200 * 24;
  EXPECT_LT (8.0 * static_cast<double> (bytes.size ()), 1.03 * entropy_bits);
  EXPECT_GT (8.0 * static_cast<double> (bytes.size ()), 0.97 * entropy_bits);
}

TEST (RangeCoder, CarryPropagatesThroughRunsOfFF)
{
  // Long runs of the likely symbol with a very skewed model drive low towards 0xFF.. carries.
  for (int seed = 0; seed < 20; ++seed)
  {
    std::mt19937 rng (seed);
    std::vector<bool> bits;
    std::vector<std::uint8_t> bytes;
    RangeEncoder encoder (bytes);
    AdaptiveBit model;
    for (int i = 0; i < 50000; ++i)
    {
      const bool bit = (rng () % 1000) < 998;
      bits.push_back (bit);
      encoder.encode (model, bit);
    }
    encoder.finish ();
    RangeDecoder decoder (bytes.data (), bytes.size ());
    AdaptiveBit decoded_model;
    for (std::size_t i = 0; i < bits.size (); ++i)
      ASSERT_EQ (decoder.decode (decoded_model), bits[i]) << "seed " << seed << " decision " << i;
    EXPECT_EQ (decoder.overrun (), 0u);
  }
}

TEST (RangeCoder, DecoderOfEmptyOrShortDataCountsOverrun)
{
  RangeDecoder empty (nullptr, 0);
  AdaptiveBit model;
  for (int i = 0; i < 100; ++i)
    empty.decode (model);
  EXPECT_GT (empty.overrun (), 0u);
}

TEST (AdaptiveBit, FixedMovesAThirtySecondAndWarmUpFollowsTheCount)
{
  // Fixed (versions 1-4): every step 1/32 of the way (1024 -> 1056 -> 1087 on two zeros).
  AdaptiveBit fixed (ModelAdaptation::Fixed);
  fixed.update (false);
  EXPECT_EQ (fixed.probabilityOfZero (), 1056u);
  fixed.update (false);
  EXPECT_EQ (fixed.probabilityOfZero (), 1087u);
  // WarmUp (version 5): 1/2, then 1/4 (1024 -> 1536 -> 1664), about the count (n0 + 1/2) / (n + 1).
  AdaptiveBit warm (ModelAdaptation::WarmUp);
  warm.update (false);
  EXPECT_EQ (warm.probabilityOfZero (), 1536u);
  warm.update (false);
  EXPECT_EQ (warm.probabilityOfZero (), 1664u);
  // After the 15 warm-up decisions both move 1/32 of the way; a one then a zero never reach 0 or 1.
  AdaptiveBit run (ModelAdaptation::WarmUp);
  for (int i = 0; i < 15; ++i)
    run.update (true);
  const std::uint32_t before = run.probabilityOfZero ();
  EXPECT_GT (before, 0u);
  run.update (false);
  EXPECT_EQ (run.probabilityOfZero (), before + ((AdaptiveBit::one - before) >> 5));
  for (int i = 0; i < 10000; ++i)
    run.update (true);
  EXPECT_GT (run.probabilityOfZero (), 0u);
  EXPECT_LT (run.probabilityOfZero (), AdaptiveBit::one);
}

TEST (AdaptiveBit, WarmUpSavesTheLearningBitsOfShortSkewedRuns)
{
  // 64 models of 40 decisions each, p(one) = 0.05: the fixed rate spends far more than the entropy
  // learning; the warm-up less. Both round trip with their own decoder.
  std::mt19937 rng (11);
  std::vector<bool> bits;
  for (int i = 0; i < 64 * 40; ++i)
    bits.push_back (rng () % 100 < 5);
  std::size_t sizes[2] = {0, 0};
  for (const auto adaptation : {ModelAdaptation::Fixed, ModelAdaptation::WarmUp})
  {
    std::vector<std::uint8_t> bytes;
    RangeEncoder encoder (bytes);
    std::vector<AdaptiveBit> models (64, AdaptiveBit (adaptation));
    for (std::size_t i = 0; i < bits.size (); ++i)
      encoder.encode (models[i / 40], bits[i]);
    encoder.finish ();
    RangeDecoder decoder (bytes.data (), bytes.size ());
    std::vector<AdaptiveBit> decoding (64, AdaptiveBit (adaptation));
    for (std::size_t i = 0; i < bits.size (); ++i)
      ASSERT_EQ (decoder.decode (decoding[i / 40]), bits[i]) << i;
    EXPECT_EQ (decoder.overrun (), 0u);
    sizes[adaptation == ModelAdaptation::WarmUp] = bytes.size ();
  }
  EXPECT_LT (static_cast<double> (sizes[1]), 0.8 * static_cast<double> (sizes[0]));
}

TEST (BitTree, ModelsOfTheOtherAdaptationDoNotDecodeTheSymbols)
{
  std::vector<std::uint8_t> bytes;
  std::vector<std::uint32_t> symbols;
  std::mt19937 rng (5);
  {
    RangeEncoder encoder (bytes);
    BitTreeModel model (8, ModelAdaptation::WarmUp);
    for (int i = 0; i < 2000; ++i)
    {
      symbols.push_back ((rng () % 10 < 8) ? 0x11u : rng () % 256);
      model.encode (encoder, symbols.back ());
    }
    encoder.finish ();
  }
  RangeDecoder decoder (bytes.data (), bytes.size ());
  BitTreeModel wrong (8, ModelAdaptation::Fixed);
  std::size_t mismatches = 0;
  for (const auto s : symbols)
    mismatches += wrong.decode (decoder) != s;
  EXPECT_GT (mismatches, 100u);
}

TEST (BitTree, LearnsAnyDistributionOverItsSymbols)
{
  std::vector<std::uint8_t> bytes;
  std::vector<std::uint32_t> symbols;
  std::mt19937 rng (3);
  {
    RangeEncoder encoder (bytes);
    BitTreeModel model (8);
    for (int i = 0; i < 20000; ++i)
    {
      const std::uint32_t s = (rng () % 10 < 9) ? 0x81u : rng () % 256; // one symbol 90%
      symbols.push_back (s);
      model.encode (encoder, s);
    }
    encoder.finish ();
  }
  RangeDecoder decoder (bytes.data (), bytes.size ());
  BitTreeModel model (8);
  for (const auto s : symbols)
    ASSERT_EQ (model.decode (decoder), s);
  // about 0.47 + 0.1 x 8 = 1.3 bits per symbol, far below 8
  EXPECT_LT (8.0 * static_cast<double> (bytes.size ()) / 20000.0, 1.6);
}

TEST (BaseSetCoder, MortonCodeRoundTripAndOrder)
{
  std::mt19937 rng (11);
  for (int i = 0; i < 1000; ++i)
  {
    const unsigned int depth = 1 + rng () % max_grid_depth;
    const Eigen::Vector3i cell (static_cast<int> (rng () % (1u << depth)), static_cast<int> (rng () % (1u << depth)),
                                static_cast<int> (rng () % (1u << depth)));
    ASSERT_EQ (mortonCell (mortonCode (cell, depth), depth), cell);
  }
  EXPECT_LT (mortonCode (Eigen::Vector3i (1, 0, 0), 4), mortonCode (Eigen::Vector3i (0, 1, 0), 4));
  EXPECT_LT (mortonCode (Eigen::Vector3i (1, 1, 1), 4), mortonCode (Eigen::Vector3i (2, 0, 0), 4));
}

TEST (BaseSetCoder, QuantizesWithinHalfAStepAndMergesDuplicates)
{
  QuantizationGrid grid;
  std::string error;
  ASSERT_TRUE (makeQuantizationGrid (Eigen::Vector3d (-1, -2, -3), Eigen::Vector3d (1, 2, 3), 0.01, grid, error));
  EXPECT_EQ (grid.depth, 10u); // 600 cells on the longest axis
  std::mt19937 rng (5);
  std::uniform_real_distribution<double> u (-1.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 2000; ++i)
    points.emplace_back (u (rng), 2 * u (rng), 3 * u (rng));
  points.push_back (points.front () + Eigen::Vector3d (0.001, 0, 0)); // same cell as the first
  const auto codes = quantizeToCells (points, grid);
  EXPECT_EQ (codes.size (), 2000u);
  EXPECT_TRUE (std::is_sorted (codes.begin (), codes.end ()));
  // Every input point is within sqrt(3)/2 step of a decoded cell point.
  std::set<std::uint64_t> set (codes.begin (), codes.end ());
  for (const auto& p : points)
  {
    Eigen::Vector3i cell;
    for (int a = 0; a < 3; ++a)
      cell[a] = static_cast<int> (std::round ((p[a] - grid.origin[a]) / grid.step));
    ASSERT_TRUE (set.count (mortonCode (cell, grid.depth)));
    EXPECT_LE ((grid.position (cell).cast<double> () - p).norm (), 0.5 * std::sqrt (3.0) * grid.step * (1 + 1e-6));
  }
}

TEST (BaseSetCoder, RefusesGridsFinerThanTheFormat)
{
  QuantizationGrid grid;
  std::string error;
  EXPECT_FALSE (makeQuantizationGrid (Eigen::Vector3d::Zero (), Eigen::Vector3d::Ones (), 1e-7, grid, error));
  EXPECT_NE (error.find ("too fine"), std::string::npos);
  EXPECT_FALSE (makeQuantizationGrid (Eigen::Vector3d::Zero (), Eigen::Vector3d::Ones (), 0.0, grid, error));
  EXPECT_FALSE (makeQuantizationGrid (Eigen::Vector3d::Zero (), Eigen::Vector3d (NAN, 1, 1), 0.1, grid, error));
}

std::vector<std::uint64_t>
randomCells (std::size_t count, unsigned int depth, unsigned int seed)
{
  std::mt19937_64 rng (seed);
  std::set<std::uint64_t> set;
  while (set.size () < count)
    set.insert (rng () & ((std::uint64_t{1} << (3 * depth)) - 1));
  return {set.begin (), set.end ()};
}

TEST (BaseSetCoder, OctreeRoundTrip)
{
  for (const unsigned int depth : {1u, 3u, 8u, 13u, 21u})
  {
    const std::size_t count = std::min<std::size_t> (3000, (std::size_t{1} << (3 * depth)) / 2);
    const auto codes = randomCells (count, depth, depth);
    const auto bytes = encodeCells (codes, depth);
    std::vector<std::uint64_t> decoded;
    std::string error;
    ASSERT_TRUE (decodeCells (bytes.data (), bytes.size (), depth, codes.size (), decoded, error)) << error;
    EXPECT_EQ (decoded, codes);
  }
}

TEST (BaseSetCoder, SurfacePointsCostFewerBitsThanCoordinates)
{
  // 4,000 points of a sphere on a 2^12 grid: raw coordinates cost 36 bits per point. Occupancy coding
  // pays little for the coarse levels of a 2-manifold, about 3 bits for each level below the points'
  // spacing (where a node has one child): 26.4 here.
  QuantizationGrid grid;
  std::string error;
  ASSERT_TRUE (
    makeQuantizationGrid (Eigen::Vector3d::Constant (-1), Eigen::Vector3d::Constant (1), 2.0 / 4000.0, grid, error));
  std::vector<Eigen::Vector3d> points;
  const double golden = M_PI * (3.0 - std::sqrt (5.0));
  for (int i = 0; i < 4000; ++i)
  {
    const double z = 1.0 - 2.0 * (i + 0.5) / 4000.0, r = std::sqrt (1 - z * z);
    points.emplace_back (r * std::cos (golden * i), r * std::sin (golden * i), z);
  }
  const auto codes = quantizeToCells (points, grid);
  const auto bytes = encodeCells (codes, grid.depth);
  const double bits_per_point = 8.0 * static_cast<double> (bytes.size ()) / static_cast<double> (codes.size ());
  EXPECT_LT (bits_per_point, 28.0);
  EXPECT_GT (bits_per_point, 10.0);
}

TEST (BaseSetCoder, RejectsWrongCountsAndCutData)
{
  const auto codes = randomCells (500, 10, 1);
  const auto bytes = encodeCells (codes, 10);
  std::vector<std::uint64_t> decoded;
  std::string error;
  EXPECT_FALSE (decodeCells (bytes.data (), bytes.size (), 10, 499, decoded, error));
  EXPECT_NE (error.find ("more occupied cells"), std::string::npos) << error;
  EXPECT_FALSE (decodeCells (bytes.data (), bytes.size (), 10, 501, decoded, error));
  EXPECT_FALSE (decodeCells (bytes.data (), bytes.size () / 2, 10, 500, decoded, error));
  EXPECT_FALSE (decodeCells (bytes.data (), bytes.size (), 0, 500, decoded, error));
  EXPECT_FALSE (decodeCells (bytes.data (), bytes.size (), 22, 500, decoded, error));
  EXPECT_TRUE (decoded.empty ());
}

TEST (DisplacementCoder, QuantizerIsMidTreadWithinHalfAStep)
{
  const DisplacementQuantizer q{0.25};
  EXPECT_EQ (q.index (0.0), 0);
  EXPECT_EQ (q.index (0.124), 0);
  EXPECT_EQ (q.index (-0.124), 0);
  EXPECT_EQ (q.index (0.126), 1);
  EXPECT_EQ (q.index (-0.376), -2);
  std::mt19937 rng (1);
  std::uniform_real_distribution<double> u (-10, 10);
  for (int i = 0; i < 10000; ++i)
  {
    const double d = u (rng);
    EXPECT_LE (std::abs (q.value (q.index (d)) - d), 0.125 + 1e-12);
  }
  EXPECT_EQ (q.index (1e300), max_quantized_magnitude);
}

/** Laplacian-like symbols in runs of four that share a scale (1 or 40, at random: what a point's
 * neighbours say about it, and what a single adaptive model cannot follow), with skips; the sign
 * follows the sign of the curvature 4 times in 5. */
std::vector<CodedDisplacement>
syntheticSymbols (std::size_t count, unsigned int seed, std::vector<double>& curvatures)
{
  std::mt19937 rng (seed);
  std::vector<CodedDisplacement> symbols;
  curvatures.clear ();
  double scale = 1.0, curvature = 0.0;
  for (std::size_t i = 0; i < count; ++i)
  {
    if (i % 4 == 0)
    {
      scale = rng () % 2 ? 40.0 : 1.0;
      curvature = rng () % 2 ? 0.3 : -0.3;
    }
    curvatures.push_back (curvature);
    CodedDisplacement s;
    s.skip = rng () % 500 == 0;
    if (!s.skip)
    {
      std::exponential_distribution<double> e (1.0 / scale);
      const double sign = (rng () % 5 < 4) == (curvature > 0) ? 1.0 : -1.0;
      s.k = static_cast<std::int64_t> (std::round (sign * e (rng)));
    }
    symbols.push_back (s);
  }
  symbols.push_back ({false, max_coded_magnitude});
  symbols.push_back ({false, -max_coded_magnitude});
  curvatures.push_back (0.0);
  curvatures.push_back (0.0);
  return symbols;
}

std::size_t
codedSize (ContextMode mode, const std::vector<CodedDisplacement>& symbols, const std::vector<double>& curvatures,
           std::vector<std::uint8_t>& bytes)
{
  bytes.clear ();
  RangeEncoder encoder (bytes);
  DisplacementModels models;
  for (std::size_t i = 0; i < symbols.size (); ++i)
    models.encode (encoder, makeDisplacementContext (mode, curvatures[i]), symbols[i]);
  encoder.finish ();
  return bytes.size ();
}

TEST (DisplacementCoder, RoundTripInBothContextModes)
{
  std::vector<double> curvatures;
  const auto symbols = syntheticSymbols (30000, 2, curvatures);
  for (const auto mode : {ContextMode::PerLevel, ContextMode::Neighbourhood})
  {
    std::vector<std::uint8_t> bytes;
    codedSize (mode, symbols, curvatures, bytes);
    RangeDecoder decoder (bytes.data (), bytes.size ());
    DisplacementModels models;
    for (std::size_t i = 0; i < symbols.size (); ++i)
    {
      CodedDisplacement s;
      ASSERT_TRUE (models.decode (decoder, makeDisplacementContext (mode, curvatures[i]), s));
      ASSERT_EQ (s, symbols[i]) << "symbol " << i;
    }
    EXPECT_EQ (decoder.overrun (), 0u);
  }
}

/** Codes a level's symbols through the predictor as both sides of the codec do; returns the bytes
 * and checks that decoding gives the symbols back. */
std::size_t
codeThroughPredictor (ContextMode mode, const std::vector<pcl_ppss::refine::InsertionContext>& insertions,
                      const std::vector<CodedDisplacement>& symbols,
                      const std::vector<pcl_ppss::refine::LevelParameters>& schedule)
{
  std::vector<std::uint8_t> bytes;
  {
    RangeEncoder encoder (bytes);
    DisplacementModels models;
    DisplacementPredictor predictor (mode, schedule);
    for (std::size_t i = 0; i < symbols.size (); ++i)
    {
      const auto prediction = predictor.predict (insertions[i]);
      CodedDisplacement residual = symbols[i];
      if (!residual.skip)
        residual.k -= prediction.value;
      models.encode (encoder, prediction.context, residual);
      predictor.record (insertions[i], symbols[i], prediction);
    }
    encoder.finish ();
  }
  RangeDecoder decoder (bytes.data (), bytes.size ());
  DisplacementModels models;
  DisplacementPredictor predictor (mode, schedule);
  for (std::size_t i = 0; i < symbols.size (); ++i)
  {
    const auto prediction = predictor.predict (insertions[i]);
    CodedDisplacement s;
    EXPECT_TRUE (models.decode (decoder, prediction.context, s));
    if (!s.skip)
      s.k += prediction.value;
    EXPECT_EQ (s, symbols[i]) << "symbol " << i;
    if (!(s == symbols[i]))
      break;
    predictor.record (insertions[i], s, prediction);
  }
  EXPECT_EQ (decoder.overrun (), 0u);
  return bytes.size ();
}

TEST (DisplacementPredictor, SpatiallySmoothDisplacementsCostFewerBitsThanOneModelPerLevel)
{
  // A level on the plane z = 0: points every rho in raster order, a smooth displacement field (what
  // S_R - S_P looks like) plus noise whose scale differs between two halves, and a few skips.
  const double rho = 0.01;
  const std::vector<pcl_ppss::refine::LevelParameters> schedule{{rho, 4 * rho}};
  std::mt19937 rng (17);
  std::vector<pcl_ppss::refine::InsertionContext> insertions;
  std::vector<CodedDisplacement> symbols;
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 120; ++x)
    {
      pcl_ppss::refine::InsertionContext c;
      c.level = 0;
      c.on_surface = Eigen::Vector3d (x * rho, y * rho, 0.0);
      c.mean_curvature = 0.0;
      insertions.push_back (c);
      const double noise_scale = x < 60 ? 1.0 : 6.0;
      std::normal_distribution<double> noise (0.0, noise_scale);
      CodedDisplacement s;
      s.skip = rng () % 400 == 0;
      s.k = s.skip
              ? 0
              : static_cast<std::int64_t> (std::round (40.0 * std::sin (x / 9.0) * std::cos (y / 13.0) + noise (rng)));
      symbols.push_back (s);
    }
  const std::size_t per_level = codeThroughPredictor (ContextMode::PerLevel, insertions, symbols, schedule);
  const std::size_t neighbourhood = codeThroughPredictor (ContextMode::Neighbourhood, insertions, symbols, schedule);
  EXPECT_LT (static_cast<double> (neighbourhood), 0.8 * static_cast<double> (per_level))
    << per_level << " vs " << neighbourhood << " bytes";
}

TEST (DisplacementPredictor, ResetsAtEveryLevelAndPredictsNothingWithoutNeighbours)
{
  const std::vector<pcl_ppss::refine::LevelParameters> schedule{{0.1, 0.4}, {0.05, 0.2}};
  DisplacementPredictor predictor (ContextMode::Neighbourhood, schedule);
  pcl_ppss::refine::InsertionContext c;
  c.level = 0;
  auto first = predictor.predict (c);
  EXPECT_EQ (first.value, 0);
  EXPECT_EQ (first.context.activity, 0u);
  predictor.record (c, {false, 50}, first);
  c.on_surface = Eigen::Vector3d (0.05, 0, 0);
  const auto near = predictor.predict (c);
  EXPECT_EQ (near.value, 50);
  EXPECT_GT (near.context.activity, 0u);
  c.on_surface = Eigen::Vector3d (1.0, 0, 0); // beyond 2.5 rho
  EXPECT_EQ (predictor.predict (c).value, 0);
  c.level = 1;
  c.on_surface = Eigen::Vector3d (0.01, 0, 0);
  EXPECT_EQ (predictor.predict (c).value, 0) << "the previous level's points must not predict";
}

/** The bytes of the version-6 header \a h, from docs/FORMAT.md's table: the frame (12), the layout
 * byte, the varint point count, the box, e, the two steps, four bytes, the final width unless 0, the
 * varint base count, the level count and one (rho, h) of a halving schedule or one per level, the
 * attribute bounds with an attribute, the refine region, the CRC. */
std::size_t
compactHeaderBytes (const StreamHeader& h, bool halving)
{
  const auto varint_bytes = [] (std::uint64_t v) {
    std::size_t n = 1;
    for (; v >= 0x80u; v >>= 7)
      ++n;
    return n;
  };
  return 12 + 1 + varint_bytes (h.input_points) + 48 + 24 + 4 + (h.final_h != 0.0 ? 8 : 0) +
         varint_bytes (h.base_points) + 1 + 16 * (halving ? 1 : h.schedule.size ()) +
         (h.attributeFlags () != 0 ? 10 : 0) + (h.hasRefineRegion () ? 40 : 0) + 4;
}

/** A valid header of two levels (format 6, no attribute), the base of the header tests. */
StreamHeader
twoLevelHeader ()
{
  StreamHeader h;
  h.input_points = 1234;
  h.box_min = Eigen::Vector3d (-1, -1, -1);
  h.box_max = Eigen::Vector3d (1, 2, 3);
  h.error_bound = 1e-4;
  h.displacement_step = 2e-4 * h.diagonal ();
  h.grid_step = 1e-4;
  h.grid_depth = 16;
  h.base_points = 100;
  h.schedule = {{0.1, 0.4}, {0.05, 0.2}};
  return h;
}

TEST (StreamFormat, RefineRegionRoundTripsAndIsChecked)
{
  StreamHeader h = twoLevelHeader ();
  h.flags = refine_region_flag;
  h.region = RefineRegion{Eigen::Vector2d (-0.5, 0.0), Eigen::Vector2d (0.5, 1.5), 2.0};
  StreamHeader read;
  std::size_t size = 0;
  std::string error;
  const auto rewritten = [&] (const StreamHeader& header) {
    std::vector<std::uint8_t> bytes;
    writeHeader (header, bytes);
    return readHeader (bytes.data (), bytes.size (), read, size, error);
  };
  ASSERT_EQ (rewritten (h), ReadStatus::Ok) << error;
  EXPECT_EQ (size, compactHeaderBytes (h, true));
  EXPECT_TRUE (read.hasRefineRegion ());
  EXPECT_FALSE (read.hasAttributes ());
  EXPECT_EQ (read.region.min, h.region.min);
  EXPECT_EQ (read.region.max, h.region.max);
  EXPECT_EQ (read.region.margin, 2.0);
  StreamHeader five = h;
  five.version = warm_up_stream_version; // version 5: every field at its fixed width
  ASSERT_EQ (rewritten (five), ReadStatus::Ok) << error;
  EXPECT_EQ (size, 131u + 40u + 16u * 2u);
  EXPECT_EQ (read.region.max, h.region.max);
  StreamHeader bad = h;
  bad.region.max.x () = bad.region.min.x (); // empty
  EXPECT_EQ (rewritten (bad), ReadStatus::Invalid);
  EXPECT_NE (error.find ("refine region"), std::string::npos) << error;
  bad = h;
  bad.region.margin = 65.0;
  EXPECT_EQ (rewritten (bad), ReadStatus::Invalid);
  bad = h;
  bad.region.min.y () = std::numeric_limits<double>::quiet_NaN ();
  EXPECT_EQ (rewritten (bad), ReadStatus::Invalid);
  bad = h;
  bad.version = compact_header_stream_version;
  bad.flags = 8; // not a version-5 or 6 bit
  EXPECT_EQ (rewritten (bad), ReadStatus::Invalid);
  bad = h;
  bad.version = attribute_stream_version; // version 4: no region bit
  bad.flags = 1 | refine_region_flag;
  bad.luma_error = 1;
  EXPECT_EQ (rewritten (bad), ReadStatus::Invalid);
  bad.flags = 1;
  EXPECT_EQ (rewritten (bad), ReadStatus::Ok) << error;
  EXPECT_FALSE (read.hasRefineRegion ());
}

TEST (StreamFormat, HeaderRoundTripAndValidation)
{
  StreamHeader h = twoLevelHeader ();
  std::vector<std::uint8_t> bytes;
  writeHeader (h, bytes);
  StreamHeader read;
  std::size_t size = 0;
  std::string error;
  ASSERT_EQ (readHeader (bytes.data (), bytes.size (), read, size, error), ReadStatus::Ok) << error;
  EXPECT_EQ (size, bytes.size ());
  EXPECT_EQ (read.input_points, 1234u);
  EXPECT_EQ (read.box_max, h.box_max);
  EXPECT_EQ (read.schedule.size (), 2u);
  EXPECT_EQ (read.schedule[1].h, 0.2);
  EXPECT_EQ (read.grid_depth, 16);
  EXPECT_EQ (size, compactHeaderBytes (h, true)) << "a halving schedule holds its first level only";

  // Version 6 with what it leaves out when it can: a schedule that does not halve, a final width,
  // an attribute; and version 5, every field at its width. Both read back every field.
  StreamHeader full = h;
  full.schedule = {{0.1, 0.4}, {0.06, 0.2}};
  full.final_h = 0.25;
  full.flags = 2;
  full.intensity_error = 0.5;
  full.input_points = 5000000000ull;
  for (const std::uint16_t version : {stream_version, warm_up_stream_version})
  {
    full.version = version;
    std::vector<std::uint8_t> b;
    writeHeader (full, b);
    ASSERT_EQ (readHeader (b.data (), b.size (), read, size, error), ReadStatus::Ok) << error;
    EXPECT_EQ (size, version == stream_version ? compactHeaderBytes (full, false) : 131 + 16 * 2u);
    EXPECT_EQ (read.input_points, full.input_points);
    EXPECT_EQ (read.final_h, 0.25);
    EXPECT_EQ (read.intensity_error, 0.5);
    EXPECT_EQ (read.base_points, full.base_points);
    ASSERT_EQ (read.schedule.size (), 2u);
    EXPECT_EQ (read.schedule[1].rho, 0.06);
    EXPECT_EQ (read.schedule[1].h, 0.2);
  }

  // Every proper prefix is "truncated" (or, under 4 bytes, still a possible signature).
  for (std::size_t cut = 0; cut < bytes.size (); ++cut)
    EXPECT_EQ (readHeader (bytes.data (), cut, read, size, error), ReadStatus::Truncated) << cut;
  // Every single-bit flip is rejected.
  for (std::size_t at = 0; at < bytes.size (); ++at)
  {
    auto flipped = bytes;
    flipped[at] ^= 0x10;
    EXPECT_NE (readHeader (flipped.data (), flipped.size (), read, size, error), ReadStatus::Ok) << at;
  }
  auto version = bytes;
  version[4] = newest_stream_version + 1; // one past the newest version
  EXPECT_EQ (readHeader (version.data (), version.size (), read, size, error), ReadStatus::Invalid);
  EXPECT_NE (error.find ("version " + std::to_string (newest_stream_version + 1)), std::string::npos) << error;
  version[4] = 0; // before the oldest
  EXPECT_EQ (readHeader (version.data (), version.size (), read, size, error), ReadStatus::Invalid);
  EXPECT_NE (error.find ("version 0"), std::string::npos) << error;
  const std::uint8_t foreign[] = "# .PCD v0.7 - Point Cloud Data file format";
  EXPECT_EQ (readHeader (foreign, sizeof foreign, read, size, error), ReadStatus::Invalid);
  EXPECT_NE (error.find ("not a ppss stream"), std::string::npos);

  // Fields out of range are refused even with a valid CRC.
  for (int field = 0; field < 5; ++field)
  {
    StreamHeader bad = h;
    if (field == 0)
      bad.schedule[0].rho = bad.schedule[0].h / 20.0; // h / rho > 16: too many candidates
    if (field == 1)
      bad.base_points = max_stream_base_points + 1;
    if (field == 2)
      bad.grid_depth = 22;
    if (field == 3)
      bad.error_bound = std::nan ("");
    if (field == 4)
      bad.schedule.assign (17, {0.1, 0.4});
    std::vector<std::uint8_t> b;
    writeHeader (bad, b);
    EXPECT_EQ (readHeader (b.data (), b.size (), read, size, error), ReadStatus::Invalid) << field;
  }
}

TEST (StreamFormat, ChunksCheckTagLengthAndCrc)
{
  std::vector<std::uint8_t> payload (300);
  for (std::size_t i = 0; i < payload.size (); ++i)
    payload[i] = static_cast<std::uint8_t> (i * 7);
  std::vector<std::uint8_t> bytes;
  writeChunk (base_chunk_tag, payload, bytes);
  EXPECT_EQ (bytes.size (), chunk_overhead + payload.size ());
  const std::uint8_t* p = nullptr;
  std::size_t n = 0, position = 0;
  std::string error;
  ASSERT_EQ (readChunk (bytes.data (), bytes.size (), position, base_chunk_tag, p, n, error), ReadStatus::Ok);
  EXPECT_EQ (n, payload.size ());
  EXPECT_EQ (position, bytes.size ());
  EXPECT_EQ (std::memcmp (p, payload.data (), n), 0);
  position = 0;
  EXPECT_EQ (readChunk (bytes.data (), bytes.size (), position, level_chunk_tag, p, n, error), ReadStatus::Invalid);
  for (std::size_t cut = 0; cut < bytes.size (); cut += 17)
  {
    position = 0;
    EXPECT_EQ (readChunk (bytes.data (), cut, position, base_chunk_tag, p, n, error), ReadStatus::Truncated) << cut;
    EXPECT_EQ (position, 0u);
  }
  auto corrupt = bytes;
  corrupt[100] ^= 1;
  position = 0;
  EXPECT_EQ (readChunk (corrupt.data (), corrupt.size (), position, base_chunk_tag, p, n, error), ReadStatus::Invalid);
  EXPECT_NE (error.find ("CRC"), std::string::npos);
  // CRC-32 check value of the IEEE polynomial.
  const char* check = "123456789";
  EXPECT_EQ (crc32 (reinterpret_cast<const std::uint8_t*> (check), 9), 0xCBF43926u);
}

TEST (StreamFormat, LevelPayloadCounts)
{
  std::vector<std::uint8_t> payload;
  ByteWriter w (payload);
  w.u32 (10);
  w.u32 (11);
  LevelPayload level;
  std::string error;
  EXPECT_FALSE (parseLevelPayload (payload.data (), payload.size (), level, error)); // points > symbols
  EXPECT_FALSE (parseLevelPayload (payload.data (), 7, level, error));
  payload[4] = 9;
  EXPECT_TRUE (parseLevelPayload (payload.data (), payload.size (), level, error));
  EXPECT_EQ (level.symbols, 10u);
  EXPECT_EQ (level.points, 9u);
  EXPECT_EQ (level.coded_size, 0u);
}

TEST (ByteIo, VarintsTakeSevenBitsAByteAndRefuseCutOrOverlongOnes)
{
  const std::uint64_t values[] = {0, 1, 127, 128, 16383, 16384, 0xffffffffu, ~std::uint64_t (0)};
  const std::size_t lengths[] = {1, 1, 1, 2, 2, 3, 5, 10};
  std::vector<std::uint8_t> bytes;
  ByteWriter w (bytes);
  std::size_t total = 0;
  for (std::size_t k = 0; k < 8; ++k)
  {
    w.varint (values[k]);
    total += lengths[k];
    EXPECT_EQ (bytes.size (), total) << values[k];
  }
  w.f32 (0.1f);
  ByteReader r (bytes.data (), bytes.size ());
  for (const std::uint64_t v : values)
  {
    std::uint64_t read = 0;
    ASSERT_TRUE (r.varint (read));
    EXPECT_EQ (read, v);
  }
  float f = 0.0f;
  ASSERT_TRUE (r.f32 (f));
  EXPECT_EQ (f, 0.1f);
  EXPECT_EQ (r.remaining (), 0u);
  std::uint64_t v = 0;
  const std::uint8_t cut[] = {0x80, 0x80};
  ByteReader short_reader (cut, 2);
  EXPECT_FALSE (short_reader.varint (v)) << "cut inside a varint";
  EXPECT_TRUE (short_reader.failed ());
  std::vector<std::uint8_t> overlong (10, 0xff);
  overlong.push_back (0x01);
  ByteReader long_reader (overlong.data (), overlong.size ());
  EXPECT_FALSE (long_reader.varint (v)) << "eleven bytes";
  std::vector<std::uint8_t> wide (9, 0xff);
  wide.push_back (0x02); // bit 64 set
  ByteReader wide_reader (wide.data (), wide.size ());
  EXPECT_FALSE (wide_reader.varint (v)) << "beyond 64 bits";
}

} // namespace
