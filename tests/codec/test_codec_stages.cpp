// SPDX-License-Identifier: BSD-3-Clause
// PPSSCodec's decode-side stages: filtering the decoded levels gives what filtering the encoder's
// reconstruction gives, bit for bit; adaptive levels beyond the coded ones leave those untouched and
// go only where the target spacing asks.
#include <pcl_ppss/ppss_codec.h>
#include <pcl_ppss/refine/band_filter.h>

#include "test_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <sstream>

using namespace pcl_ppss;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

struct EncodedBunny
{
  std::string stream;
  refine::Hierarchy reconstruction;
};

const EncodedBunny&
encodedBunny ()
{
  static const EncodedBunny encoded = [] {
    EncodedBunny e;
    const auto bunny = test::loadCloud ("bunny.pcd");
    PPSSCodec<pcl::PointXYZ> codec;
    std::ostringstream out;
    EXPECT_TRUE (codec.encode (*bunny, out)) << codec.getErrorMessage ();
    e.stream = out.str ();
    e.reconstruction = codec.getHierarchy ();
    return e;
  }();
  return encoded;
}

bool
decodeWith (PPSSCodec<pcl::PointXYZ>& codec, Cloud& out)
{
  std::istringstream in (encodedBunny ().stream);
  return codec.decode (in, out);
}

} // namespace

TEST (PPSSCodecStages, DecodedGainsEqualFilteringTheEncodersReconstruction)
{
  PCL_PPSS_REQUIRE_DATA ();
  const std::vector<double> gains = {1.0, 2.0, 0.5};
  PPSSCodec<pcl::PointXYZ> decoder;
  decoder.setLevelGains (gains);
  Cloud filtered;
  ASSERT_TRUE (decodeWith (decoder, filtered)) << decoder.getErrorMessage ();
  refine::BandFilterOptions options;
  options.gains = gains; // the codec's fits: degree 2, cutoff 3 (the defaults), its plane rounds
  options.mls.max_rounds = codec::EncoderOptions ().max_rounds;
  refine::Hierarchy expected;
  std::string error;
  ASSERT_TRUE (refine::filterHierarchy (encodedBunny ().reconstruction, options, expected, error)) << error;
  const refine::Hierarchy& got = decoder.getHierarchy ();
  ASSERT_EQ (got.points.size (), expected.points.size ());
  EXPECT_EQ (std::memcmp (got.points.data (), expected.points.data (), got.points.size () * sizeof (pcl::PointXYZ)), 0);
  EXPECT_EQ (got.displacements, expected.displacements);
  // And the filter did something: the last two levels moved.
  const auto& plain = encodedBunny ().reconstruction;
  EXPECT_NE (std::memcmp (got.points.data () + plain.level_offsets[2], plain.points.data () + plain.level_offsets[2],
                          (plain.points.size () - plain.level_offsets[2]) * sizeof (pcl::PointXYZ)),
             0);
}

TEST (PPSSCodecStages, AdaptiveLevelsKeepTheCodedOnesAndGoOnlyWhereAsked)
{
  PCL_PPSS_REQUIRE_DATA ();
  const auto& plain = encodedBunny ().reconstruction;
  // An eye in front of the bunny's head (its ears are the top of the cloud, +y).
  Eigen::Vector3d top (0.0, -1e9, 0.0);
  for (const auto& p : plain.points)
    if (p.y > top.y ())
      top = Eigen::Vector3d (p.x, p.y, p.z);
  const Eigen::Vector3d eye = top + Eigen::Vector3d (0.0, 0.02, 0.04);
  const double angle = 0.005;
  PPSSCodec<pcl::PointXYZ> decoder;
  decoder.setAdaptiveRefinement (2, refine::viewDistanceSpacing (eye, angle));
  Cloud out;
  ASSERT_TRUE (decodeWith (decoder, out)) << decoder.getErrorMessage ();
  const refine::Hierarchy& got = decoder.getHierarchy ();
  ASSERT_EQ (got.levelCount (), plain.levelCount () + 2);
  ASSERT_GT (got.points.size (), plain.points.size ());
  EXPECT_EQ (std::memcmp (got.points.data (), plain.points.data (), plain.points.size () * sizeof (pcl::PointXYZ)), 0);
  const std::size_t coded = plain.statistics.size ();
  EXPECT_EQ (decoder.getStatistics ().levels.size (), coded); // coded levels, as without adaptive ones
  const double rho = got.statistics[coded].parameters.rho;    // the first adaptive step's interval
  EXPECT_DOUBLE_EQ (rho, 0.5 * plain.statistics.back ().parameters.rho);
  for (std::size_t i = plain.points.size (); i < got.points.size (); ++i)
  {
    const Eigen::Vector3d x (got.points[i].x, got.points[i].y, got.points[i].z);
    ASSERT_LT (angle * (x - eye).norm (), 2.0 * rho) << i;
  }
  ASSERT_EQ (out.size (), got.points.size ());
}
