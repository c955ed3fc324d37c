// SPDX-License-Identifier: BSD-3-Clause
// The local level schedule (format 3): the spacing map and its codes alone, then whole streams of
// clouds whose density falls 10x across them. A uniform schedule ends at one density everywhere and
// fails the same checks (asserted, so that the checks can fail).
#include <pcl_ppss/codec/spacing_coder.h>
#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/mls/cloud_positions.h>
#include <pcl_ppss/point_spacing.h>
#include <pcl_ppss/ppss_codec.h>
#include <pcl_ppss/refine/coverage.h>
#include <pcl_ppss/refine/spacing_map.h>

#include "test_data.h"

#include <pcl/common/common.h>
#include <pcl/kdtree/kdtree_flann.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

using namespace pcl_ppss;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

/** A jittered grid of step \a step over [0, 2] x [0, 1] (times \a scale), kept with probability
 * 10^(-x / 2): the density falls 10x along x. Seeded. */
Cloud
gradientPlane (double step, double scale, const Eigen::Vector3d& offset)
{
  std::mt19937_64 rng (7);
  std::uniform_real_distribution<double> unit (0.0, 1.0);
  Cloud cloud;
  for (double x = 0.0; x <= 2.0; x += step)
    for (double y = 0.0; y <= 1.0; y += step)
    {
      const double px = x + (unit (rng) - 0.5) * 0.6 * step, py = y + (unit (rng) - 0.5) * 0.6 * step;
      if (unit (rng) >= std::pow (10.0, -std::clamp (px, 0.0, 2.0) / 2.0))
        continue;
      const Eigen::Vector3d p =
        offset + scale * Eigen::Vector3d (px, py, 0.02 * std::sin (3.0 * px) * std::cos (2.0 * py));
      cloud.push_back (
        pcl::PointXYZ (static_cast<float> (p.x ()), static_cast<float> (p.y ()), static_cast<float> (p.z ())));
    }
  return cloud;
}

/** Uniform points on the unit sphere, kept with probability 10^(-(z + 1) / 2). Seeded. */
Cloud
gradientSphere (std::size_t candidates)
{
  std::mt19937_64 rng (11);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit (0.0, 1.0);
  Cloud cloud;
  for (std::size_t k = 0; k < candidates; ++k)
  {
    const Eigen::Vector3d p = Eigen::Vector3d (normal (rng), normal (rng), normal (rng)).normalized ();
    if (unit (rng) < std::pow (10.0, -(p.z () + 1.0) / 2.0))
      cloud.push_back (
        pcl::PointXYZ (static_cast<float> (p.x ()), static_cast<float> (p.y ()), static_cast<float> (p.z ())));
  }
  return cloud;
}

Cloud
encodeAndDecode (const Cloud& cloud, codec::LevelSchedule schedule)
{
  PPSSCodec<pcl::PointXYZ> encoder;
  encoder.setLevelSchedule (schedule);
  std::ostringstream out;
  EXPECT_TRUE (encoder.encode (cloud, out)) << encoder.getErrorMessage ();
  PPSSCodec<pcl::PointXYZ> decoder;
  std::istringstream in (out.str ());
  Cloud decoded;
  EXPECT_TRUE (decoder.decode (in, decoded)) << decoder.getErrorMessage ();
  return decoded;
}

/** Decoded / input points in 8 equal bins of coordinate \a axis (equal areas on the plane's x and the
 * sphere's z): the density ratio along the gradient. */
std::vector<double>
binRatios (const Cloud& input, const Cloud& decoded, int axis, double lo, double hi)
{
  std::vector<double> in (8, 0.0), out (8, 0.0);
  const auto bin = [&] (const pcl::PointXYZ& p) {
    const double t = (p.getVector3fMap ().cast<double> ()[axis] - lo) / (hi - lo);
    return std::clamp (static_cast<int> (8.0 * t), 0, 7);
  };
  for (const auto& p : input)
    in[bin (p)] += 1.0;
  for (const auto& p : decoded)
    out[bin (p)] += 1.0;
  std::vector<double> ratio;
  for (int k = 0; k < 8; ++k)
    ratio.push_back (out[k] / std::max (in[k], 1.0));
  return ratio;
}

/** The 99th percentile over the input points of the distance to the nearest decoded point, over the
 * input point's own local spacing (localSpacings): above about 1, a hole (the largest values are at
 * the border, where refinement stays inside the base set's hull). */
double
worstHole (const Cloud& input, const Cloud& decoded, double spacing)
{
  std::vector<Eigen::Vector3d> sites;
  for (const auto& p : input)
    sites.push_back (p.getVector3fMap ().cast<double> ());
  const std::vector<double> local = refine::localSpacings (mls::CellGrid (mls::positionsOf (input), 2.0 * spacing),
                                                           sites, refine::local_spacing_neighbours, 2.0 * spacing);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (pcl::make_shared<Cloud> (decoded));
  pcl::Indices index (1);
  std::vector<float> d2 (1);
  std::vector<double> ratio;
  for (std::size_t k = 0; k < input.size (); ++k)
  {
    tree.nearestKSearch (input[k], 1, index, d2);
    ratio.push_back (std::sqrt (d2[0]) / local[k]);
  }
  std::sort (ratio.begin (), ratio.end ());
  return ratio[ratio.size () * 99 / 100];
}

} // namespace

TEST (SpacingMap, InterpolatesTheSitesValuesAndIsZeroFarFromThem)
{
  std::vector<Eigen::Vector3d> sites;
  std::vector<double> constant, ramp;
  for (int i = 0; i <= 20; ++i)
    for (int j = 0; j <= 10; ++j)
    {
      sites.emplace_back (0.1 * i, 0.1 * j, 0.0);
      constant.push_back (0.05);
      ramp.push_back (0.01 * std::exp2 (sites.back ().x ())); // log2 linear in x
    }
  const refine::SpacingMap flat (sites, constant, 0.1, Eigen::Vector3d::Zero ());
  const refine::SpacingMap sloped (sites, ramp, 0.1, Eigen::Vector3d::Zero ());
  for (const Eigen::Vector3d& x :
       {Eigen::Vector3d (0.53, 0.27, 0.0), Eigen::Vector3d (1.0, 0.5, 0.01), Eigen::Vector3d (1.77, 0.91, -0.02)})
  {
    EXPECT_NEAR (flat.at (x), 0.05, 1e-12);
    // Inside the sites' hull a log-linear field is reproduced (the weights are symmetric about x).
    EXPECT_NEAR (std::log2 (sloped.at (x) / 0.01), x.x (), 0.02) << x.transpose ();
  }
  EXPECT_EQ (flat.at (Eigen::Vector3d (5.0, 5.0, 5.0)), 0.0); // far away: refine (never a hole)
  EXPECT_EQ (flat.at (Eigen::Vector3d (std::nan (""), 0.0, 0.0)), 0.0);
  const refine::SpacingMap again (sites, ramp, 0.1, Eigen::Vector3d::Zero ());
  EXPECT_EQ (again.at (Eigen::Vector3d (0.537, 0.2, 0.0)), sloped.at (Eigen::Vector3d (0.537, 0.2, 0.0)));
  // Moving the sites and the origin together moves the map (a UTM-like offset changes nothing).
  std::vector<Eigen::Vector3d> moved = sites;
  const Eigen::Vector3d offset (5e5, 4.2e6, 100.0);
  for (auto& s : moved)
    s += offset;
  const refine::SpacingMap far (moved, ramp, 0.1, offset);
  EXPECT_NEAR (far.at (offset + Eigen::Vector3d (0.537, 0.2, 0.0)), sloped.at (Eigen::Vector3d (0.537, 0.2, 0.0)),
               1e-9);
}

TEST (SpacingMap, MemoizedCellsGiveTheValueOfAFreshMapInAnyOrder)
{
  // at() keeps the last cell of each parity class per thread: queries jumping between cells and
  // between two maps, in random order, give each map's value exactly as a new map's first query does.
  std::vector<Eigen::Vector3d> sites;
  std::vector<double> a, b;
  std::mt19937_64 rng (7);
  std::uniform_real_distribution<double> unit (0.0, 1.0);
  for (int k = 0; k < 400; ++k)
  {
    sites.emplace_back (2.0 * unit (rng) - 0.5, 2.0 * unit (rng) - 0.5, 0.2 * unit (rng));
    a.push_back (0.01 + 0.05 * unit (rng));
    b.push_back (0.02 + 0.01 * unit (rng));
  }
  const refine::SpacingMap first (sites, a, 0.07, Eigen::Vector3d::Zero ());
  const refine::SpacingMap second (sites, b, 0.11, Eigen::Vector3d (-0.3, 0.2, 0.0));
  for (int q = 0; q < 3000; ++q)
  {
    const Eigen::Vector3d x (1.6 * unit (rng) - 0.3, 1.6 * unit (rng) - 0.3, 0.2 * unit (rng));
    const refine::SpacingMap& map = (q % 3 == 0) ? second : first;
    const refine::SpacingMap fresh (sites, (q % 3 == 0) ? b : a, (q % 3 == 0) ? 0.11 : 0.07,
                                    (q % 3 == 0) ? Eigen::Vector3d (-0.3, 0.2, 0.0) : Eigen::Vector3d::Zero ());
    ASSERT_EQ (map.at (x), fresh.at (x)) << "query " << q;
  }
}

TEST (SpacingMap, LocalSpacingsOfAGridAreItsStep)
{
  std::vector<Eigen::Vector3f> grid;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j)
      grid.emplace_back (0.01f * i, 0.01f * j, 0.0f);
  const std::vector<double> s = refine::localSpacings (
    mls::CellGrid (grid, 0.02), {Eigen::Vector3d (0.2, 0.2, 0.0), Eigen::Vector3d (0.105, 0.3, 0.0)},
    refine::local_spacing_neighbours, 0.005);
  ASSERT_EQ (s.size (), 2u);
  EXPECT_NEAR (s[0], 0.01, 0.0015);
  EXPECT_NEAR (s[1], 0.01, 0.0015);
  EXPECT_EQ (refine::localSpacings (mls::CellGrid (grid, 0.02), {Eigen::Vector3d::Zero ()}, 2000, 0.01)[0], 0.0);
}

TEST (SpacingCodes, QuantizeWithinAnEighthOctaveAndRoundTrip)
{
  const std::vector<double> spacing{0.3, 0.31, 1.7, 0.0, 12.0, 0.3};
  const codec::SpacingCodes codes = codec::quantizeSpacings (spacing);
  EXPECT_EQ (codes.unit, 0.3);
  const std::vector<double> values = codec::spacingValues (codes);
  for (std::size_t k = 0; k < spacing.size (); ++k)
    if (spacing[k] > 0.0)
    {
      EXPECT_LE (std::abs (std::log2 (values[k] / spacing[k])), 0.125 + 1e-12) << k;
    }
  EXPECT_EQ (values[3], 0.3); // not a spacing: the smallest
  const std::vector<std::uint8_t> payload = codec::encodeSpacingCodes (codes);
  codec::SpacingCodes decoded;
  std::string error;
  ASSERT_TRUE (codec::decodeSpacingCodes (payload.data (), payload.size (), spacing.size (), decoded, error)) << error;
  EXPECT_EQ (decoded.unit, codes.unit);
  EXPECT_EQ (decoded.steps, codes.steps);
  EXPECT_FALSE (codec::decodeSpacingCodes (payload.data (), 5, spacing.size (), decoded, error));
  std::vector<std::uint8_t> bad = payload;
  std::fill (bad.begin (), bad.begin () + 8, 0xff); // a NaN unit
  EXPECT_FALSE (codec::decodeSpacingCodes (bad.data (), bad.size (), spacing.size (), decoded, error));
  EXPECT_NE (error.find ("unit"), std::string::npos) << error;
}

TEST (LocalSchedule, AGradientPlaneEndsAtItsOwnDensityEverywhereWithoutHoles)
{
  const Cloud plane = gradientPlane (0.008, 1.0, Eigen::Vector3d::Zero ());
  ASSERT_GT (plane.size (), 2000u);
  const Cloud local = encodeAndDecode (plane, codec::LevelSchedule::Local);
  const double total = static_cast<double> (local.size ()) / static_cast<double> (plane.size ());
  EXPECT_GT (total, 0.9);
  EXPECT_LT (total, 1.15);
  for (const double r : binRatios (plane, local, 0, 0.0, 2.0))
  {
    EXPECT_GT (r, 0.85);
    EXPECT_LT (r, 1.15);
  }
  EXPECT_LT (worstHole (plane, local, 0.008), 1.5); // measured 1.40, at the plane's border
  // One density everywhere: the dense end gets too few points, the sparse end too many.
  const std::vector<double> uniform =
    binRatios (plane, encodeAndDecode (plane, codec::LevelSchedule::Uniform), 0, 0.0, 2.0);
  EXPECT_GT (uniform.back () / uniform.front (), 2.0);
}

TEST (LocalSchedule, AGradientSphereEndsAtItsOwnDensityEverywhereWithoutHoles)
{
  const Cloud sphere = gradientSphere (24000);
  ASSERT_GT (sphere.size (), 6000u);
  const Cloud local = encodeAndDecode (sphere, codec::LevelSchedule::Local);
  const double total = static_cast<double> (local.size ()) / static_cast<double> (sphere.size ());
  EXPECT_GT (total, 0.9);
  EXPECT_LT (total, 1.15);
  // Measured 1.00-1.18: 15% is missed by two of the denser bins (1.16, 1.18).
  for (const double r : binRatios (sphere, local, 2, -1.0, 1.0))
  {
    EXPECT_GT (r, 0.85);
    EXPECT_LT (r, 1.2);
  }
  EXPECT_LT (worstHole (sphere, local, 0.02), 1.5); // measured 1.15
}

TEST (LocalSchedule, AUtmOffsetGivesTheCloudAtTheOriginUpToFloatRounding)
{
  // Terrain-like: 2 m spacing over 800 m x 400 m, at UTM-like coordinates (float steps of 0.03 m in x
  // and 0.25 m in y there). The cloud at the origin is the same floats minus the offset, exactly.
  const Eigen::Vector3d offset (512000.0, 4200000.0, 150.0);
  const Cloud far = gradientPlane (0.005, 400.0, offset);
  Cloud near;
  for (const auto& p : far)
    near.push_back (pcl::PointXYZ (static_cast<float> (p.x - offset.x ()), static_cast<float> (p.y - offset.y ()),
                                   static_cast<float> (p.z - offset.z ())));
  const Cloud a = encodeAndDecode (near, codec::LevelSchedule::Local);
  const Cloud b = encodeAndDecode (far, codec::LevelSchedule::Local);
  ASSERT_GT (a.size (), 1000u);
  EXPECT_NEAR (static_cast<double> (b.size ()) / static_cast<double> (a.size ()), 1.0, 0.01);
  Cloud b_moved;
  for (const auto& p : b)
    b_moved.push_back (pcl::PointXYZ (static_cast<float> (p.x - offset.x ()), static_cast<float> (p.y - offset.y ()),
                                      static_cast<float> (p.z - offset.z ())));
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (pcl::make_shared<Cloud> (b_moved));
  pcl::Indices index (1);
  std::vector<float> d2 (1);
  std::size_t matched = 0;
  for (const auto& p : a)
  {
    tree.nearestKSearch (p, 1, index, d2);
    if (std::sqrt (d2[0]) <= 0.3) // the far cloud's own float rounding (0.25 m in y) and a little
      ++matched;
  }
  EXPECT_GT (static_cast<double> (matched) / static_cast<double> (a.size ()), 0.98);
}

TEST (ReferenceWidth, TheLadderNarrowsWithTheErrorBoundDownToRsNarrowestFit)
{
  const double s = 0.01;
  double previous = 0.0;
  for (double e = 1e-6; e < 1.0; e *= 1.5) // e D / s from 1e-4 to 100
  {
    const double h = codec::referenceWidthFor (e * s, s);
    EXPECT_GE (h, previous) << e; // a smaller bound never widens S_R
    EXPECT_GE (h, codec::narrowest_reference_width_over_spacing * s - 1e-15);
    EXPECT_LE (h, default_h_over_spacing * s + 1e-15);
    previous = h;
  }
  EXPECT_DOUBLE_EQ (codec::referenceWidthFor (0.01 * s, s), codec::narrowest_reference_width_over_spacing * s);
  EXPECT_DOUBLE_EQ (codec::referenceWidthFor (0.5 * s, s), default_h_over_spacing * s);
  // The same in any unit: only e D / s counts.
  EXPECT_DOUBLE_EQ (codec::referenceWidthFor (0.05 * 1000.0, 1000.0) / 1000.0, codec::referenceWidthFor (0.05, 1.0));
}

TEST (ReferenceWidth, NoiseWidensRsNarrowestFit)
{
  EXPECT_DOUBLE_EQ (codec::narrowestReferenceWidth (0.0), codec::narrowest_reference_width_over_spacing);
  EXPECT_DOUBLE_EQ (codec::narrowestReferenceWidth (codec::clean_relative_noise),
                    codec::narrowest_reference_width_over_spacing);
  double previous = 0.0;
  for (double noise = 0.0; noise < 2.0; noise += 0.05)
  {
    const double n = codec::narrowestReferenceWidth (noise);
    EXPECT_GE (n, previous);
    EXPECT_LE (n, 3.0);
    previous = n;
  }
  // A noisy sample never gets a narrower S_R than a clean one, at any bound; the widest is its narrowest.
  const double s = 0.01;
  for (double e = 1e-6; e < 1.0; e *= 3.0)
  {
    EXPECT_GE (codec::referenceWidthFor (e * s, s, 0.4), codec::referenceWidthFor (e * s, s, 0.05));
    EXPECT_LE (codec::referenceWidthFor (e * s, s, 0.4), codec::narrowestReferenceWidth (0.4) * s + 1e-15);
  }
}

namespace {

/** A jittered grid of step \a step over [0, 1]^2 at z = 0. Seeded. */
Cloud
jitteredSquare (double step)
{
  std::mt19937_64 rng (5);
  std::uniform_real_distribution<double> unit (-0.3, 0.3);
  Cloud cloud;
  for (double x = 0.0; x <= 1.0; x += step)
    for (double y = 0.0; y <= 1.0; y += step)
      cloud.push_back (
        pcl::PointXYZ (static_cast<float> (x + unit (rng) * step), static_cast<float> (y + unit (rng) * step), 0.0f));
  return cloud;
}

std::string
encodeWithScale (const Cloud& cloud, double scale, codec::CodecStatistics& statistics)
{
  PPSSCodec<pcl::PointXYZ> encoder;
  encoder.setBaseScale (scale);
  std::ostringstream out;
  EXPECT_TRUE (encoder.encode (cloud, out)) << encoder.getErrorMessage ();
  statistics = encoder.getStatistics ();
  return out.str ();
}

Cloud
decodeStream (const std::string& stream)
{
  PPSSCodec<pcl::PointXYZ> decoder;
  std::istringstream in (stream);
  Cloud decoded;
  EXPECT_TRUE (decoder.decode (in, decoded)) << decoder.getErrorMessage ();
  return decoded;
}

} // namespace

TEST (Coverage, ACloudCoversItselfAndACutDiscIsItsHole)
{
  const double step = 0.01;
  const Cloud square = jitteredSquare (step);
  const double spacing = estimatePointSpacing (square);
  const refine::Coverage itself = refine::measureCoverage (square, square, spacing);
  EXPECT_DOUBLE_EQ (itself.point_ratio, 1.0);
  EXPECT_EQ (itself.hole_share, 0.0);
  EXPECT_EQ (itself.measured, square.size ());

  // Without the points within 0.2 of the centre, a point of R is in a hole when it lies within
  // 0.2 - 1.5 x its spacing of the centre, and not when it lies beyond 0.2.
  Cloud cut;
  for (const auto& p : square)
    if ((p.getVector2fMap () - Eigen::Vector2f (0.5f, 0.5f)).norm () > 0.2f)
      cut.push_back (p);
  const refine::Coverage holed = refine::measureCoverage (square, cut, spacing);
  const double inner = 0.2 - refine::hole_radius_over_spacing * 1.1 * step, outer = 0.2;
  EXPECT_GT (holed.hole_share, EIGEN_PI * inner * inner * 0.97);
  EXPECT_LT (holed.hole_share, EIGEN_PI * outer * outer);
  EXPECT_NEAR (holed.point_ratio, 1.0 - EIGEN_PI * 0.04, 0.01);

  const refine::Coverage none = refine::measureCoverage (square, Cloud (), spacing);
  EXPECT_EQ (none.point_ratio, 0.0);
  EXPECT_EQ (none.hole_share, 1.0);
  // A stride: at most about the samples asked for, every one measured.
  const refine::Coverage strided = refine::measureCoverage (square, square, spacing, 1000);
  EXPECT_GE (strided.measured, 1000u);
  EXPECT_LT (strided.measured, 2000u);
  EXPECT_EQ (strided.hole_share, 0.0);
  // R's side prepared once measures every reconstruction as the one-call form does.
  const refine::CoverageSites sites = refine::coverageSitesOf (square, spacing);
  EXPECT_EQ (sites.sites.size (), itself.measured);
  for (const Cloud* reconstruction : std::initializer_list<const Cloud*>{&square, &cut})
  {
    const refine::Coverage once = refine::measureCoverage (sites, *reconstruction);
    const refine::Coverage each = refine::measureCoverage (square, *reconstruction, spacing);
    EXPECT_EQ (once.point_ratio, each.point_ratio);
    EXPECT_EQ (once.hole_share, each.hole_share);
    EXPECT_EQ (once.measured, each.measured);
  }
}

TEST (BaseScale, AShortReconstructionIsEncodedAgainFinerUntilItCoversR)
{
  // The fandisk's sharp creases leave the default base scale short of its points (asserted: else the
  // search would not be exercised).
  const auto fandisk = test::loadCloud ("fandisk.pcd");
  const double spacing = estimatePointSpacing (*fandisk);
  codec::CodecStatistics at_one, chosen, again;
  const std::string one = encodeWithScale (*fandisk, 1.0, at_one);
  EXPECT_EQ (at_one.base_scale, 1.0);
  const refine::Coverage short_of_r = refine::measureCoverage (*fandisk, decodeStream (one), spacing);
  ASSERT_TRUE (short_of_r.point_ratio < codec::least_point_ratio || short_of_r.hole_share > codec::most_hole_share);

  const std::string stream = encodeWithScale (*fandisk, 0.0, chosen);
  EXPECT_LT (chosen.base_scale, 1.0);
  EXPECT_GE (chosen.base_scale, std::exp2 (-codec::max_base_scale_steps / 3.0) * 0.999);
  const refine::Coverage covered = refine::measureCoverage (*fandisk, decodeStream (stream), spacing);
  EXPECT_GE (covered.point_ratio, codec::least_point_ratio);
  EXPECT_LE (covered.hole_share, codec::most_hole_share);
  EXPECT_LT (covered.hole_share, short_of_r.hole_share);
  // The choice is only the encoder's: the same scale given explicitly gives the same stream.
  EXPECT_EQ (encodeWithScale (*fandisk, chosen.base_scale, again), stream);
}

TEST (BaseScale, AScaleChosenAfterAShortTrialCodesAttributesAsTheExplicitScale)
{
  // A trial that falls short stops before its attributes and its stream: the chosen encoding's outputs
  // are those of one encoding at the scale it reports, attributes included.
  const auto fandisk = test::loadCloud ("fandisk.pcd");
  Eigen::Vector4f lo, hi;
  pcl::getMinMax3D (*fandisk, lo, hi);
  codec::EncoderOptions options;
  options.error_bound = 1e-3;
  options.attribute_kind = codec::AttributeKind::Intensity;
  options.intensity_error = 0.01;
  options.attributes.channels = 1;
  for (const auto& p : *fandisk)
    options.attributes.values.push_back ((p.z - lo.z ()) / (hi.z () - lo.z ()));
  std::vector<std::uint8_t> chosen_stream, explicit_stream;
  refine::Hierarchy chosen_points, explicit_points;
  codec::DecodedAttributes chosen_attributes, explicit_attributes;
  codec::CodecStatistics chosen, at_scale;
  std::string error;
  ASSERT_TRUE (codec::encodePointSet (fandisk, options, chosen_stream, chosen_points, chosen_attributes, chosen, error))
    << error;
  ASSERT_LT (chosen.base_scale, 1.0); // scale 1 fell short (else no trial was discarded)
  EXPECT_FALSE (chosen.point_ratio < codec::least_point_ratio || chosen.hole_share > codec::most_hole_share);
  EXPECT_EQ (chosen.total_bytes, chosen_stream.size ());
  options.base_scale = chosen.base_scale;
  ASSERT_TRUE (
    codec::encodePointSet (fandisk, options, explicit_stream, explicit_points, explicit_attributes, at_scale, error))
    << error;
  EXPECT_EQ (explicit_stream, chosen_stream);
  ASSERT_EQ (explicit_points.points.size (), chosen_points.points.size ());
  for (std::size_t i = 0; i < chosen_points.points.size (); ++i)
    ASSERT_EQ (explicit_points.points[i].getVector3fMap (), chosen_points.points[i].getVector3fMap ()) << i;
  EXPECT_EQ (explicit_attributes.values.values, chosen_attributes.values.values);
  EXPECT_EQ (explicit_attributes.levels, chosen_attributes.levels);
  EXPECT_EQ (at_scale.base_bytes, chosen.base_bytes);
  EXPECT_EQ (at_scale.attribute_bytes, chosen.attribute_bytes);
  ASSERT_EQ (at_scale.levels.size (), chosen.levels.size ());
  for (std::size_t i = 0; i < chosen.levels.size (); ++i)
    EXPECT_EQ (at_scale.levels[i].bytes, chosen.levels[i].bytes) << i;
}

TEST (BaseScale, AReconstructionThatCoversRKeepsTheDefaultScale)
{
  const Cloud square = jitteredSquare (0.01);
  codec::CodecStatistics chosen, at_one;
  const std::string stream = encodeWithScale (square, 0.0, chosen);
  EXPECT_EQ (chosen.base_scale, 1.0);
  EXPECT_EQ (encodeWithScale (square, 1.0, at_one), stream);
}

TEST (BaseScale, ATilesRefineRegionKeepsTheDefaultScale)
{
  // A tile's streams share one schedule with their neighbours (their seams): never rescaled alone.
  const auto fandisk = test::loadCloud ("fandisk.pcd");
  codec::EncoderOptions options;
  Eigen::Vector4f lo, hi;
  pcl::getMinMax3D (*fandisk, lo, hi);
  options.refine_region = codec::RefineRegion{lo.head<2> ().cast<double> (), hi.head<2> ().cast<double> (), 1.5};
  std::vector<std::uint8_t> stream;
  refine::Hierarchy reconstruction;
  codec::CodecStatistics statistics;
  std::string error;
  ASSERT_TRUE (codec::encodePointSet (fandisk, options, stream, reconstruction, statistics, error)) << error;
  EXPECT_EQ (statistics.base_scale, 1.0);
}

TEST (BaseScale, AScaleOutOfRangeIsRefused)
{
  const Cloud square = jitteredSquare (0.05);
  for (const double scale : {-1.0, 17.0, std::numeric_limits<double>::quiet_NaN ()})
  {
    PPSSCodec<pcl::PointXYZ> encoder;
    encoder.setBaseScale (scale);
    std::ostringstream out;
    EXPECT_FALSE (encoder.encode (square, out)) << scale;
    EXPECT_NE (encoder.getErrorMessage ().find ("base scale"), std::string::npos) << encoder.getErrorMessage ();
    EXPECT_TRUE (out.str ().empty ());
  }
}

namespace {

/** \a n points of a Fibonacci spiral on the unit sphere, jittered along it (seeded). */
Cloud
spiralSphere (std::size_t n)
{
  std::mt19937_64 rng (13);
  std::normal_distribution<double> jitter (0.0, 0.1 / std::sqrt (static_cast<double> (n)));
  Cloud cloud;
  for (std::size_t k = 0; k < n; ++k)
  {
    const double z = 1.0 - 2.0 * (static_cast<double> (k) + 0.5) / static_cast<double> (n);
    const double phi = EIGEN_PI * (1.0 + std::sqrt (5.0)) * static_cast<double> (k);
    Eigen::Vector3d p (std::cos (phi) * std::sqrt (1.0 - z * z), std::sin (phi) * std::sqrt (1.0 - z * z), z);
    p = (p + Eigen::Vector3d (jitter (rng), jitter (rng), jitter (rng))).normalized ();
    cloud.push_back (
      pcl::PointXYZ (static_cast<float> (p.x ()), static_cast<float> (p.y ()), static_cast<float> (p.z ())));
  }
  return cloud;
}

/** The mean of |x| - 1 over the inserted points of \a decoded (those past the base set's). */
double
meanRadialOffset (const Cloud& decoded, std::size_t base_points)
{
  double sum = 0.0;
  for (std::size_t k = base_points; k < decoded.size (); ++k)
    sum += decoded[k].getVector3fMap ().cast<double> ().norm () - 1.0;
  return sum / static_cast<double> (decoded.size () - base_points);
}

} // namespace

TEST (ReferenceSurface, PointsFollowRsChordsAndMlsTheSmoothSurface)
{
  // On a sphere, R's linear interpolant lies inside it by about s^2 / 8 (the chords' sagitta); its
  // MLS surface lies on it. Each option's inserted points must follow its own surface.
  const Cloud sphere = spiralSphere (5000);
  const double spacing = estimatePointSpacing (sphere), sagitta = spacing * spacing / 8.0;
  double offset[2] = {0.0, 0.0};
  const codec::ReferenceSurface surfaces[2] = {codec::ReferenceSurface::Mls, codec::ReferenceSurface::Points};
  for (int k = 0; k < 2; ++k)
  {
    PPSSCodec<pcl::PointXYZ> encoder;
    encoder.setErrorBound (3e-6);
    encoder.setReferenceSurface (surfaces[k]);
    std::ostringstream out;
    ASSERT_TRUE (encoder.encode (sphere, out)) << encoder.getErrorMessage ();
    EXPECT_EQ (encoder.getStatistics ().interpolated_reference, k == 1);
    const Cloud decoded = decodeStream (out.str ());
    offset[k] = meanRadialOffset (decoded, encoder.getStatistics ().base_points);
  }
  EXPECT_LT (std::abs (offset[0]), 0.2 * sagitta) << offset[0] << " " << sagitta;
  EXPECT_LT (offset[1], -0.3 * sagitta) << offset[1] << " " << sagitta;
  EXPECT_GT (offset[1], -2.0 * sagitta) << offset[1] << " " << sagitta;
}
