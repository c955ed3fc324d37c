// SPDX-License-Identifier: BSD-3-Clause
// Attributes as fields on the MLS surface (refine/level_attributes.h): an inserted point's value is
// the theta-weighted mean of P_i's values around it, never a copy of its parent's.
#include <pcl_ppss/refine/hierarchy_builder.h>
#include <pcl_ppss/refine/level_attributes.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

using namespace pcl_ppss;

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

/** A jittered 41 x 41 grid on the plane z = 0.1 x, spacing 0.05, refined by two steps. */
const refine::Hierarchy&
rampHierarchy ()
{
  static const refine::Hierarchy hierarchy = [] {
    std::mt19937_64 rng (11);
    std::uniform_real_distribution<double> jitter (-0.01, 0.01);
    auto base = pcl::make_shared<Cloud> ();
    for (int j = 0; j <= 40; ++j)
      for (int i = 0; i <= 40; ++i)
      {
        const double x = -1.0 + 0.05 * i + jitter (rng);
        base->push_back (pcl::PointXYZ (static_cast<float> (x), static_cast<float> (-1.0 + 0.05 * j + jitter (rng)),
                                        static_cast<float> (0.1 * x)));
      }
    refine::BuildOptions options;
    options.schedule = {{0.025, 0.1}, {0.0125, 0.05}};
    refine::Hierarchy out;
    std::string error;
    EXPECT_TRUE (refine::buildHierarchy (base, std::vector<Eigen::Vector3f> (base->size (), Eigen::Vector3f::Zero ()),
                                         nullptr, options, out, error))
      << error;
    return out;
  }();
  return hierarchy;
}

/** A colour ramp over x: r = 100 + 50 x, g = 30 (constant), b = 200 - 40 x. */
Eigen::Vector3d
ramp (const pcl::PointXYZ& p)
{
  return {100.0 + 50.0 * p.x, 30.0, 200.0 - 40.0 * p.x};
}

refine::AttributeTable
baseRamp (const refine::Hierarchy& h)
{
  refine::AttributeTable base;
  base.channels = 3;
  for (std::size_t k = 0; k < h.level_offsets[1]; ++k)
  {
    const Eigen::Vector3d c = ramp (h.points[k]);
    base.values.insert (base.values.end (), {float (c[0]), float (c[1]), float (c[2])});
  }
  return base;
}

/** Largest |value - ramp| over the inserted points away from the border (|x|, |y| < 0.7: the support of the first step, 0.245, stays inside). */
double
worstInteriorRampError (const refine::Hierarchy& h, const refine::AttributeTable& table)
{
  double worst = 0.0;
  for (std::size_t k = h.level_offsets[1]; k < h.points.size (); ++k)
  {
    const pcl::PointXYZ& p = h.points[k];
    if (std::abs (p.x) > 0.7f || std::abs (p.y) > 0.7f)
      continue;
    const Eigen::Vector3d c = ramp (p);
    for (int ch = 0; ch < 3; ++ch)
      worst = std::max (worst, std::abs (double (table.row (k)[ch]) - c[ch]));
  }
  return worst;
}

} // namespace

TEST (LevelAttributes, ColourRampStaysARampThroughRefinement)
{
  const refine::Hierarchy& h = rampHierarchy ();
  ASSERT_EQ (h.levelCount (), 3);
  ASSERT_GT (h.points.size (), 3 * h.level_offsets[1]);
  refine::AttributeTable out;
  std::string error;
  ASSERT_TRUE (refine::interpolateLevelAttributes (h, baseRamp (h), mls::MLSParameters (), 2, out, error)) << error;
  ASSERT_EQ (out.size (), h.points.size ());
  // A weighted mean of a linear field is the field at the neighbours' weighted centroid, which the
  // jitter moves off the point by a few thousandths: half an 8-bit level at most on this 50-per-unit
  // ramp (a parent's copy is off by up to 50 h_i, see below).
  EXPECT_LT (worstInteriorRampError (h, out), 0.5);
  // The constant channel stays exactly constant (a weighted mean of equal values).
  for (std::size_t k = 0; k < out.size (); ++k)
    ASSERT_FLOAT_EQ (out.row (k)[1], 30.0f) << k;
}

TEST (LevelAttributes, CopyingTheParentFailsTheRampTest)
{
  // The rule the interpolation replaces: an inserted point takes its parent's values. Its parent is
  // up to h_i away, so the ramp breaks into blocks, by more than the bound above.
  const refine::Hierarchy& h = rampHierarchy ();
  refine::AttributeTable copied = baseRamp (h);
  copied.values.resize (3 * h.points.size ());
  for (std::size_t k = h.level_offsets[1]; k < h.points.size (); ++k)
    std::copy_n (copied.row (static_cast<std::size_t> (h.parents[k])), 3, copied.row (k));
  EXPECT_GT (worstInteriorRampError (h, copied), 1.0);
}

TEST (LevelAttributes, SameValuesForAnyThreadCount)
{
  const refine::Hierarchy& h = rampHierarchy ();
  refine::AttributeTable one, two;
  std::string error;
  ASSERT_TRUE (refine::interpolateLevelAttributes (h, baseRamp (h), mls::MLSParameters (), 1, one, error)) << error;
  ASSERT_TRUE (refine::interpolateLevelAttributes (h, baseRamp (h), mls::MLSParameters (), 2, two, error)) << error;
  ASSERT_EQ (one.values.size (), two.values.size ());
  EXPECT_EQ (std::memcmp (one.values.data (), two.values.data (), one.values.size () * sizeof (float)), 0);
}

TEST (LevelAttributes, RefusesATableThatDoesNotFitTheBaseSet)
{
  const refine::Hierarchy& h = rampHierarchy ();
  refine::AttributeTable base = baseRamp (h);
  base.values.pop_back ();
  base.values.pop_back ();
  base.values.pop_back ();
  refine::AttributeTable out;
  std::string error;
  EXPECT_FALSE (refine::interpolateLevelAttributes (h, base, mls::MLSParameters (), 0, out, error));
  EXPECT_NE (error.find ("rows for"), std::string::npos) << error;
  base.channels = 0;
  EXPECT_FALSE (refine::interpolateLevelAttributes (h, base, mls::MLSParameters (), 0, out, error));
  EXPECT_NE (error.find ("no channel"), std::string::npos) << error;
  EXPECT_FALSE (
    refine::interpolateLevelAttributes (refine::Hierarchy (), baseRamp (h), mls::MLSParameters (), 0, out, error));
}

TEST (LevelAttributes, LevelByLevelPredictionIsTheWholeInterpolation)
{
  // What a codec does (predict a level, then keep the rows it decodes) with the decoded rows equal to
  // the predicted ones must be interpolateLevelAttributes itself.
  const refine::Hierarchy& h = rampHierarchy ();
  refine::AttributeTable whole, stepped;
  std::string error;
  ASSERT_TRUE (refine::interpolateLevelAttributes (h, baseRamp (h), mls::MLSParameters (), 0, whole, error)) << error;
  stepped = baseRamp (h);
  stepped.values.resize (3 * h.points.size (), -1.0f);
  for (std::size_t step = 0; step < h.statistics.size (); ++step)
    refine::predictLevelAttributes (h, step, mls::MLSParameters (), 1, stepped);
  ASSERT_EQ (whole.values.size (), stepped.values.size ());
  EXPECT_EQ (std::memcmp (whole.values.data (), stepped.values.data (), whole.values.size () * sizeof (float)), 0);
}

namespace {

TEST (LevelAttributes, TheSpreadIsTheNeighboursDeviationFromThePrediction)
{
  // g is constant: no spread. r and b vary along x: a spread of about the ramp's change over the
  // support (h of the step times the slope), more in b's units than in r's per unit of slope.
  const refine::Hierarchy& h = rampHierarchy ();
  refine::AttributeTable table = baseRamp (h), spread, spread_one_thread, plain = baseRamp (h);
  table.values.resize (3 * h.points.size (), -1.0f);
  plain.values = table.values;
  refine::predictLevelAttributes (h, 0, mls::MLSParameters (), 2, table, &spread);
  refine::AttributeTable again = baseRamp (h);
  again.values.resize (3 * h.points.size (), -1.0f);
  refine::predictLevelAttributes (h, 0, mls::MLSParameters (), 1, again, &spread_one_thread);
  refine::predictLevelAttributes (h, 0, mls::MLSParameters (), 1, plain);
  EXPECT_EQ (table.values, plain.values) << "the spread must not change the prediction";
  EXPECT_EQ (table.values, again.values);
  EXPECT_EQ (spread.values, spread_one_thread.values) << "the spread must not depend on the thread count";
  const std::size_t rows = h.level_offsets[2] - h.level_offsets[1];
  ASSERT_EQ (spread.channels, 3u);
  ASSERT_EQ (spread.size (), rows);
  const double width = h.statistics[0].parameters.h;
  std::size_t spread_rows = 0;
  for (std::size_t i = 0; i < rows; ++i)
  {
    const float* d = spread.row (i);
    EXPECT_NEAR (d[1], 0.0f, 1e-4f) << i;
    ASSERT_GE (d[0], 0.0f);
    ASSERT_LE (d[0], 50.0 * 3.0 * width) << i; // |r(p) - r(x)| <= 50 |p.x - x.x| <= 50 x support
    spread_rows += d[0] > 0.0f ? 1 : 0;
    if (d[0] > 0.01f)
    {
      EXPECT_NEAR (d[2] / d[0], 40.0 / 50.0, 1e-3) << i; // the same weights: proportional to the slope
    }
  }
  EXPECT_GT (spread_rows, rows / 2);
}

} // namespace
