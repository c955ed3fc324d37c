// SPDX-License-Identifier: BSD-3-Clause
// The encoder's search for a base scale, and where it stops (DESIGN.md 5.1).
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

TEST (BaseScaleSearch, AFinerScaleThatPaysIsFollowedByTheNext)
{
  // A density gradient (a tenth of the points at one end, scripts/make_uneven_clouds.py's kind): each
  // finer scale mends most of what the one before left short, and the grid merges nothing, so the
  // search goes on to its last step. The premise is asserted from explicit encodings.
  const Cloud uneven = fandiskGradient ();
  const double e = 1e-4, first = std::exp2 (-1.0 / 3.0), second = first * first; // as the encoder steps
  codec::CodecStatistics at_one, at_first, at_second, chosen;
  const double short_one = shortfallOfStream (uneven, encodeAt (uneven, e, 1.0, at_one));
  const double short_first = shortfallOfStream (uneven, encodeAt (uneven, e, first, at_first));
  const std::string second_stream = encodeAt (uneven, e, second, at_second);
  ASSERT_GT (short_one, 0.0);
  ASSERT_GT (short_first, 0.0);
  ASSERT_LT (short_first, short_one);

  const std::string stream = encodeAt (uneven, e, 0.0, chosen);
  EXPECT_EQ (chosen.base_scale, second);
  EXPECT_TRUE (stream == second_stream);
}
