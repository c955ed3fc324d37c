// SPDX-License-Identifier: BSD-3-Clause
// The MPEG-style attribute PSNR (eval/attribute_psnr.h) against values worked out by hand.
#include <pcl_ppss/eval/attribute_psnr.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace pcl_ppss;

namespace {

/** A 20 x 20 grid, spacing 1, with a colour that varies along x and y. */
void
gridWithColour (std::vector<Eigen::Vector3d>& positions, std::vector<Eigen::Vector3f>& rgb)
{
  for (int j = 0; j < 20; ++j)
    for (int i = 0; i < 20; ++i)
    {
      positions.emplace_back (i, j, 0.0);
      rgb.emplace_back (10.0f * i, 5.0f * j, 200.0f - 3.0f * i);
    }
}

} // namespace

TEST (AttributePsnr, IdenticalCloudsHaveInfinitePsnr)
{
  std::vector<Eigen::Vector3d> xyz;
  std::vector<Eigen::Vector3f> rgb;
  gridWithColour (xyz, rgb);
  const auto p = eval::attributePsnr (eval::lumaAndRgb (xyz, rgb), eval::lumaAndRgb (xyz, rgb), 255.0);
  ASSERT_EQ (p.symmetric.size (), 4u);
  for (double v : p.symmetric)
    EXPECT_EQ (v, std::numeric_limits<double>::infinity ());
}

TEST (AttributePsnr, AnOffsetInRedGivesTheWorkedOutPsnr)
{
  std::vector<Eigen::Vector3d> xyz;
  std::vector<Eigen::Vector3f> rgb;
  gridWithColour (xyz, rgb);
  auto shifted = rgb;
  for (auto& c : shifted)
    c.x () += 4.0f;
  // Positions moved by 0.1: every nearest neighbour is still the point itself.
  auto moved = xyz;
  for (auto& p : moved)
    p.z () += 0.1;
  const auto p = eval::attributePsnr (eval::lumaAndRgb (moved, shifted), eval::lumaAndRgb (xyz, rgb), 255.0);
  ASSERT_EQ (p.symmetric.size (), 4u);
  EXPECT_NEAR (p.symmetric[1], 10.0 * std::log10 (255.0 * 255.0 / 16.0), 1e-9);                       // R
  EXPECT_EQ (p.symmetric[2], std::numeric_limits<double>::infinity ());                               // G
  EXPECT_EQ (p.symmetric[3], std::numeric_limits<double>::infinity ());                               // B
  EXPECT_NEAR (p.symmetric[0], 10.0 * std::log10 (255.0 * 255.0 / std::pow (0.2126 * 4.0, 2)), 1e-6); // Y
}

TEST (AttributePsnr, SymmetricIsTheWorseDirection)
{
  // The test cloud is every other column of the reference, with exact colours: from the test, every
  // nearest neighbour matches (infinite); from the reference, the missing columns see a neighbour one
  // column away (10 levels of red off): a finite PSNR, the symmetric one.
  std::vector<Eigen::Vector3d> xyz, half_xyz;
  std::vector<Eigen::Vector3f> rgb, half_rgb;
  gridWithColour (xyz, rgb);
  for (std::size_t k = 0; k < xyz.size (); ++k)
    if (static_cast<int> (xyz[k].x ()) % 2 == 0)
    {
      half_xyz.push_back (xyz[k]);
      half_rgb.push_back (rgb[k]);
    }
  const auto p = eval::attributePsnr (eval::lumaAndRgb (half_xyz, half_rgb), eval::lumaAndRgb (xyz, rgb), 255.0);
  ASSERT_EQ (p.symmetric.size (), 4u);
  EXPECT_EQ (p.test_to_reference[1], std::numeric_limits<double>::infinity ());
  EXPECT_TRUE (std::isfinite (p.reference_to_test[1]));
  EXPECT_EQ (p.symmetric[1], p.reference_to_test[1]);
  // Half the reference points are off by 10 in red (MSE 50): 10 log10 (255^2 / 50).
  EXPECT_NEAR (p.symmetric[1], 10.0 * std::log10 (255.0 * 255.0 / 50.0), 1e-9);
}

TEST (AttributePsnr, MismatchedInputGivesNoResult)
{
  std::vector<Eigen::Vector3d> xyz;
  std::vector<Eigen::Vector3f> rgb;
  gridWithColour (xyz, rgb);
  const auto good = eval::lumaAndRgb (xyz, rgb);
  rgb.pop_back ();
  EXPECT_TRUE (eval::attributePsnr (eval::lumaAndRgb (xyz, rgb), good, 255.0).symmetric.empty ());
  EXPECT_TRUE (eval::attributePsnr (eval::AttributedPoints (), good, 255.0).symmetric.empty ());
  EXPECT_TRUE (eval::attributePsnr (good, good, 0.0).symmetric.empty ());
  eval::AttributedPoints one_channel;
  one_channel.positions = xyz;
  one_channel.channels = 1;
  one_channel.values.assign (xyz.size (), 1.0);
  EXPECT_TRUE (eval::attributePsnr (one_channel, good, 255.0).symmetric.empty ());
}
