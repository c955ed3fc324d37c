// SPDX-License-Identifier: BSD-3-Clause
// The encoder's search for a base scale stops where a finer scale cannot pay (DESIGN.md 5.1).
#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/point_spacing.h>
#include <pcl_ppss/ppss_codec.h>
#include <pcl_ppss/refine/coverage.h>

#include "test_data.h"

#include <pcl/common/common.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

using namespace pcl_ppss;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

std::string
encodeAt (const Cloud& cloud, double error_bound, double scale, codec::CodecStatistics& statistics)
{
  PPSSCodec<pcl::PointXYZ> encoder;
  encoder.setErrorBound (error_bound);
  encoder.setBaseScale (scale);
  std::ostringstream out;
  EXPECT_TRUE (encoder.encode (cloud, out)) << encoder.getErrorMessage ();
  statistics = encoder.getStatistics ();
  return out.str ();
}

/** The shortfall the encoder measures (the point ratio below least_point_ratio plus the hole share over
 * most_hole_share), here from the decoded stream. */
double
shortfallOfStream (const Cloud& reference, const std::string& stream)
{
  PPSSCodec<pcl::PointXYZ> decoder;
  std::istringstream in (stream);
  Cloud decoded;
  EXPECT_TRUE (decoder.decode (in, decoded)) << decoder.getErrorMessage ();
  const refine::Coverage c = refine::measureCoverage (reference, decoded, estimatePointSpacing (reference));
  return std::max (0.0, codec::least_point_ratio - c.point_ratio) +
         std::max (0.0, c.hole_share - codec::most_hole_share);
}

/** A jittered grid of step 0.01 over [0, 1]^2 at z = 0, plus \a clusters tight balls of 120 points each
 * (radius 0.0005, a twentieth of the grid's step), as a scanner oversamples what is near it. Seeded. */
Cloud
squareWithDenseClusters (int clusters)
{
  std::mt19937_64 rng (17);
  std::uniform_real_distribution<double> unit (-0.3, 0.3), where (0.1, 0.9), ball (-1.0, 1.0);
  Cloud cloud;
  const double step = 0.01;
  for (double x = 0.0; x <= 1.0; x += step)
    for (double y = 0.0; y <= 1.0; y += step)
      cloud.push_back (
        pcl::PointXYZ (static_cast<float> (x + unit (rng) * step), static_cast<float> (y + unit (rng) * step), 0.0f));
  for (int c = 0; c < clusters; ++c)
  {
    const double cx = where (rng), cy = where (rng);
    for (int i = 0; i < 120; ++i)
      cloud.push_back (pcl::PointXYZ (static_cast<float> (cx + 0.0005 * ball (rng)),
                                      static_cast<float> (cy + 0.0005 * ball (rng)), 0.0f));
  }
  return cloud;
}

/** The fandisk with a density gradient along its box's longest axis: each point kept with probability
 * 10^(-t), t in [0, 1] along that axis. Seeded. */
Cloud
fandiskGradient ()
{
  const auto fandisk = test::loadCloud ("fandisk.pcd");
  Eigen::Vector4f lo, hi;
  pcl::getMinMax3D (*fandisk, lo, hi);
  int axis = 0;
  (hi - lo).head<3> ().maxCoeff (&axis);
  std::mt19937_64 rng (3);
  std::uniform_real_distribution<double> unit (0.0, 1.0);
  Cloud uneven;
  for (const auto& p : *fandisk)
  {
    const double t = (p.getVector3fMap ()[axis] - lo[axis]) / (hi[axis] - lo[axis]);
    if (unit (rng) < std::pow (10.0, -t))
      uneven.push_back (p);
  }
  return uneven;
}

} // namespace

TEST (BaseScaleSearch, ABaseGridThatMergesBasePointsKeepsScaleOne)
{
  // At a coarse bound the base grid (e D) is coarser than the base points' spacing and merges them; a
  // finer base set would only merge more. The premises are asserted: the grid merges (the sampler's
  // points do not depend on e, so a fine bound keeps them all) and scale 1 falls short.
  const auto fandisk = test::loadCloud ("fandisk.pcd");
  const double coarse = 5e-2;
  codec::CodecStatistics fine_one, coarse_one, chosen;
  encodeAt (*fandisk, 1e-4, 1.0, fine_one);
  const std::string at_one = encodeAt (*fandisk, coarse, 1.0, coarse_one);
  ASSERT_LT (static_cast<double> (coarse_one.base_points),
             codec::least_kept_base_share * static_cast<double> (fine_one.base_points));
  ASSERT_GT (shortfallOfStream (*fandisk, at_one), 0.0);

  const std::string stream = encodeAt (*fandisk, coarse, 0.0, chosen);
  EXPECT_EQ (chosen.base_scale, 1.0);
  EXPECT_TRUE (stream == at_one);
  // At a bound whose grid keeps every base point the same cloud is still searched (the rule is the grid's).
  codec::CodecStatistics searched;
  encodeAt (*fandisk, 1e-3, 0.0, searched);
  EXPECT_LT (searched.base_scale, 1.0);
}

TEST (BaseScaleSearch, AFinerScaleThatDoesNotPayEndsTheSearch)
{
  // Dense clusters hold a fifth of R's points at a twentieth of its spacing: no base scale reconstructs
  // them at their density, so the first finer scale leaves most of the shortfall and the search stops
  // there. The premise is asserted: scale 1 falls short, the first finer scale keeps more than
  // least_retry_gain of that shortfall.
  const Cloud cloud = squareWithDenseClusters (20);
  const double e = 1e-4, finer = std::exp2 (-1.0 / 3.0);
  codec::CodecStatistics at_one, at_finer, chosen;
  const double short_at_one = shortfallOfStream (cloud, encodeAt (cloud, e, 1.0, at_one));
  const std::string finer_stream = encodeAt (cloud, e, finer, at_finer);
  ASSERT_GT (short_at_one, 0.0);
  ASSERT_GT (shortfallOfStream (cloud, finer_stream), codec::least_retry_gain * short_at_one);

  const std::string stream = encodeAt (cloud, e, 0.0, chosen);
  EXPECT_EQ (chosen.base_scale, finer);
  EXPECT_TRUE (stream == finer_stream);
}

TEST (BaseScaleSearch, AFinerScaleThatPaysIsFollowedByTheNext)
{
  // A density gradient (a tenth of the points at one end, scripts/make_uneven_clouds.py's kind):
  // each finer scale mends most of what the one before left short, so the search goes on to its last
  // step. The premise is asserted from explicit encodings.
  const Cloud uneven = fandiskGradient ();
  const double e = 1e-4, first = std::exp2 (-1.0 / 3.0), second = first * first; // as the encoder steps
  codec::CodecStatistics at_one, at_first, at_second, chosen;
  const double short_one = shortfallOfStream (uneven, encodeAt (uneven, e, 1.0, at_one));
  const double short_first = shortfallOfStream (uneven, encodeAt (uneven, e, first, at_first));
  const std::string second_stream = encodeAt (uneven, e, second, at_second);
  ASSERT_GT (short_one, 0.0);
  ASSERT_GT (short_first, 0.0);
  ASSERT_LE (short_first, codec::least_retry_gain * short_one);

  const std::string stream = encodeAt (uneven, e, 0.0, chosen);
  EXPECT_EQ (chosen.base_scale, second);
  EXPECT_TRUE (stream == second_stream);
}
