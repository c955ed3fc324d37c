// SPDX-License-Identifier: BSD-3-Clause
// Colour bounds chosen per cloud (EncoderOptions::color_loss): the coarsest pair of the ladder whose
// luma PSNR, measured independently with eval::attributePsnr, is within the loss of the ceiling (the
// input's colours moved onto the decoded points by nearest neighbour); given bounds kept; bad losses
// refused.
#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/eval/attribute_psnr.h>
#include <pcl_ppss/ppss_codec.h>

#include <pcl/kdtree/kdtree_flann.h>

#include <gtest/gtest.h>

#include <cmath>
#include <iterator>
#include <random>

using namespace pcl_ppss;

namespace {

/** 6000 points on the unit sphere with a colour ramp over its height and around it, plus uniform noise
 * of +-\a noise levels per channel (seeded). */
struct ColouredSphere
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  refine::AttributeTable rgb;

  explicit ColouredSphere (double noise)
  {
    rgb.channels = 3;
    std::mt19937 rng (11);
    std::uniform_real_distribution<double> jitter (-noise, noise);
    const double golden = M_PI * (3.0 - std::sqrt (5.0));
    const int n = 6000;
    for (int k = 0; k < n; ++k)
    {
      const double z = 1.0 - 2.0 * (k + 0.5) / n, r = std::sqrt (1.0 - z * z), phi = golden * k;
      cloud->push_back (pcl::PointXYZ (static_cast<float> (r * std::cos (phi)), static_cast<float> (r * std::sin (phi)),
                                       static_cast<float> (z)));
      for (const double c : {40.0 + 80.0 * (z + 1.0), 120.0 + 90.0 * std::cos (phi), 60.0 + 50.0 * (1.0 - z)})
        rgb.values.push_back (static_cast<float> (std::clamp (std::round (c + jitter (rng)), 0.0, 255.0)));
    }
  }
};

codec::EncoderOptions
colourOptions (const ColouredSphere& s, double loss, int luma = 0, int chroma = 0)
{
  codec::EncoderOptions options;
  options.error_bound = 1e-3;
  options.threads = 2;
  options.attribute_kind = codec::AttributeKind::Color;
  options.attributes = s.rgb;
  options.color_loss = loss;
  options.color_error = luma;
  options.chroma_error = chroma;
  return options;
}

eval::AttributedPoints
lumaOf (const pcl::PointCloud<pcl::PointXYZ>& points, const refine::AttributeTable& rgb)
{
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3f> colours;
  for (std::size_t i = 0; i < points.size (); ++i)
  {
    positions.push_back (points[i].getVector3fMap ().cast<double> ());
    colours.emplace_back (rgb.row (i)[0], rgb.row (i)[1], rgb.row (i)[2]);
  }
  return eval::lumaAndRgb (positions, colours);
}

/** A stream's luma PSNR below its ceiling (dB), and the bounds its header holds. */
double
lossOf (const ColouredSphere& s, const std::vector<std::uint8_t>& stream, int& luma, int& chroma)
{
  refine::Hierarchy decoded;
  codec::DecodedAttributes attributes;
  codec::CodecStatistics statistics;
  std::string error;
  EXPECT_TRUE (codec::decodePointSet (stream.data (), stream.size (), codec::DecoderOptions (), decoded, attributes,
                                      statistics, error))
    << error;
  codec::StreamHeader header;
  EXPECT_TRUE (codec::describeStream (stream.data (), stream.size (), header, statistics, error)) << error;
  luma = header.luma_error;
  chroma = header.chroma_error;
  // The ceiling: the input's colours at the decoded points, by nearest neighbour.
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (s.cloud);
  refine::AttributeTable nearest;
  nearest.channels = 3;
  pcl::Indices index (1);
  std::vector<float> d2 (1);
  for (const auto& p : decoded.points)
  {
    tree.nearestKSearch (p, 1, index, d2);
    const float* row = s.rgb.row (static_cast<std::size_t> (index[0]));
    nearest.values.insert (nearest.values.end (), row, row + 3);
  }
  const eval::AttributedPoints input = lumaOf (*s.cloud, s.rgb);
  const double psnr = eval::attributePsnr (lumaOf (decoded.points, attributes.values), input, 255.0).symmetric[0];
  const double ceiling = eval::attributePsnr (lumaOf (decoded.points, nearest), input, 255.0).symmetric[0];
  return ceiling - psnr;
}

std::vector<std::uint8_t>
encodeOrFail (const ColouredSphere& s, const codec::EncoderOptions& options)
{
  std::vector<std::uint8_t> stream;
  refine::Hierarchy reconstruction;
  codec::DecodedAttributes attributes;
  codec::CodecStatistics statistics;
  std::string error;
  EXPECT_TRUE (codec::encodePointSet (s.cloud, options, stream, reconstruction, attributes, statistics, error))
    << error;
  return stream;
}

/** The ladder's rung of (luma, chroma), or -1. */
int
rungOf (int luma, int chroma)
{
  for (std::size_t r = 0; r < std::size (codec::color_bound_ladder); ++r)
    if (codec::color_bound_ladder[r][0] == luma && codec::color_bound_ladder[r][1] == chroma)
      return static_cast<int> (r);
  return -1;
}

} // namespace

TEST (ColorLoss, TheChosenBoundsAreTheCoarsestWithinTheLoss)
{
  // Noise of +-16 levels: a ceiling of a sensor's order, so the choice lands inside the ladder rather
  // than at either end (+-8 takes the finest pair, +-50 the coarsest).
  const ColouredSphere sphere (16.0);
  const double allowed = 0.9;
  int luma = -1, chroma = -1;
  const double loss = lossOf (sphere, encodeOrFail (sphere, colourOptions (sphere, allowed)), luma, chroma);
  const int rung = rungOf (luma, chroma);
  const int finest = static_cast<int> (std::size (codec::color_bound_ladder)) - 1;
  ASSERT_GE (rung, 1) << "(" << luma << ", " << chroma << "): a ramp is not at the coarsest bounds";
  ASSERT_LT (rung, finest) << "(" << luma << ", " << chroma << "): the test wants a choice inside the ladder";
  EXPECT_LE (loss, allowed + 1e-9) << "(" << luma << ", " << chroma << ")";
  // The next coarser pair, given explicitly, loses more than allowed.
  int coarser_luma = -1, coarser_chroma = -1;
  const auto& next = codec::color_bound_ladder[rung - 1];
  const double coarser =
    lossOf (sphere, encodeOrFail (sphere, colourOptions (sphere, 0.0, next[0], next[1])), coarser_luma, coarser_chroma);
  EXPECT_EQ (coarser_luma, next[0]);
  EXPECT_GT (coarser, allowed) << "(" << next[0] << ", " << next[1] << ")";
  // A tighter loss never chooses coarser bounds.
  int tight_luma = -1, tight_chroma = -1;
  const double tight = lossOf (sphere, encodeOrFail (sphere, colourOptions (sphere, 0.3)), tight_luma, tight_chroma);
  const int tight_rung = rungOf (tight_luma, tight_chroma);
  EXPECT_GE (tight_rung, rung);
  EXPECT_TRUE (tight <= 0.3 + 1e-9 || tight_rung == finest) << tight << " dB at rung " << tight_rung;
}

TEST (ColorLoss, ANoiseTextureTakesTheCoarsestBounds)
{
  // Colour noise of +-100 levels: the nearest input colour of a resampled point is noise, so every
  // pair of bounds stays at the ceiling and the coarsest is the right one.
  const ColouredSphere noisy (100.0);
  int luma = -1, chroma = -1;
  const double loss = lossOf (noisy, encodeOrFail (noisy, colourOptions (noisy, 0.9)), luma, chroma);
  EXPECT_EQ (rungOf (luma, chroma), 0) << "(" << luma << ", " << chroma << ")";
  EXPECT_LE (loss, 0.9);
}

TEST (ColorLoss, TheCodecChoosesByDefaultKeepsGivenBoundsAndRefusesBadLosses)
{
  const ColouredSphere sphere (0.0);
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  for (std::size_t i = 0; i < sphere.cloud->size (); ++i)
  {
    pcl::PointXYZRGB p;
    p.getVector3fMap () = (*sphere.cloud)[i].getVector3fMap ();
    p.r = static_cast<std::uint8_t> (sphere.rgb.row (i)[0]);
    p.g = static_cast<std::uint8_t> (sphere.rgb.row (i)[1]);
    p.b = static_cast<std::uint8_t> (sphere.rgb.row (i)[2]);
    cloud.push_back (p);
  }
  PPSSCodec<pcl::PointXYZRGB> codec;
  codec.setErrorBound (1e-3);
  EXPECT_EQ (codec.getColorLoss (), codec::default_color_loss);
  codec.setColorError (2, 4);
  EXPECT_EQ (codec.getColorLoss (), 0.0);
  std::vector<std::uint8_t> stream;
  ASSERT_TRUE (codec.encode (cloud, stream)) << codec.getErrorMessage ();
  int luma = -1, chroma = -1;
  lossOf (sphere, stream, luma, chroma);
  EXPECT_EQ (luma, 2);
  EXPECT_EQ (chroma, 4);
  for (const double bad : {-1.0, 21.0, std::nan ("")})
  {
    codec.setColorLoss (bad);
    EXPECT_FALSE (codec.encode (cloud, stream)) << bad;
    EXPECT_NE (codec.getErrorMessage ().find ("colour loss"), std::string::npos) << codec.getErrorMessage ();
  }
}
