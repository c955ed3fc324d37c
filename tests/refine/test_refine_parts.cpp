// SPDX-License-Identifier: BSD-3-Clause
// The pure parts of the refinement operator: the convex-hull criterion, the grid hash of the
// acceptance pass, candidate generation and the level schedule.
#include "mls/analytic_surfaces.h"

#include <pcl_ppss/mls/mls_projection.h>
#include <pcl_ppss/refine/candidates.h>
#include <pcl_ppss/refine/detail/convex_hull.h>
#include <pcl_ppss/refine/detail/grid_hash.h>
#include <pcl_ppss/refine/level_schedule.h>
#include <pcl_ppss/refine/spacing_map.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

using namespace pcl_ppss;

namespace {

double
cross (const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b)
{
  return (a - o).x () * (b - o).y () - (a - o).y () * (b - o).x ();
}

/** Independent reference: Andrew's monotone chain, then "strictly left of every edge". */
bool
insideByMonotoneChain (const Eigen::Vector2d& p, std::vector<Eigen::Vector2d> pts)
{
  std::sort (pts.begin (), pts.end (), [] (const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x () < b.x () || (a.x () == b.x () && a.y () < b.y ());
  });
  pts.erase (std::unique (pts.begin (), pts.end ()), pts.end ());
  if (pts.size () < 3)
    return false;
  std::vector<Eigen::Vector2d> hull (2 * pts.size ());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size (); ++i)
  {
    while (k >= 2 && cross (hull[k - 2], hull[k - 1], pts[i]) <= 0)
      --k;
    hull[k++] = pts[i];
  }
  for (std::size_t i = pts.size () - 1, t = k + 1; i-- > 0;)
  {
    while (k >= t && cross (hull[k - 2], hull[k - 1], pts[i]) <= 0)
      --k;
    hull[k++] = pts[i];
  }
  hull.resize (k - 1);
  if (hull.size () < 3)
    return false;
  for (std::size_t i = 0; i < hull.size (); ++i)
    if (!(cross (hull[i], hull[(i + 1) % hull.size ()], p) > 0))
      return false;
  return true;
}

} // namespace

TEST (ConvexHull, SquareInsideOutsideAndBoundary)
{
  const std::vector<Eigen::Vector2d> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_TRUE (refine::detail::insideConvexHull ({0.5, 0.5}, square));
  EXPECT_TRUE (refine::detail::insideConvexHull ({0.01, 0.99}, square));
  EXPECT_FALSE (refine::detail::insideConvexHull ({1.5, 0.5}, square));
  EXPECT_FALSE (refine::detail::insideConvexHull ({-0.01, 0.5}, square));
  EXPECT_FALSE (refine::detail::insideConvexHull ({0.5, 0.0}, square)) << "on an edge is not strictly inside";
  EXPECT_FALSE (refine::detail::insideConvexHull ({1.0, 1.0}, square)) << "a vertex is not strictly inside";
}

TEST (ConvexHull, DegenerateSetsAreNeverInside)
{
  EXPECT_FALSE (refine::detail::insideConvexHull ({0, 0}, {}));
  EXPECT_FALSE (refine::detail::insideConvexHull ({0, 0}, {{-1, 0}, {1, 0}}));
  EXPECT_FALSE (refine::detail::insideConvexHull ({0, 0}, {{-1, 0}, {1, 0}, {2, 0}, {-3, 0}})) << "collinear";
  EXPECT_FALSE (refine::detail::insideConvexHull ({0, 0}, {{0, 0}, {0, 0}, {0, 0}})) << "coincident with the query";
}

TEST (ConvexHull, AgreesWithMonotoneChainOnRandomSets)
{
  std::mt19937_64 rng (7);
  std::uniform_real_distribution<double> u (-1.0, 1.0);
  int inside = 0, outside = 0;
  for (int trial = 0; trial < 3000; ++trial)
  {
    std::vector<Eigen::Vector2d> pts (3 + trial % 20);
    for (auto& p : pts)
      p = {u (rng), u (rng)};
    const Eigen::Vector2d q (u (rng) * 1.2, u (rng) * 1.2);
    const bool expected = insideByMonotoneChain (q, pts);
    ASSERT_EQ (refine::detail::insideConvexHull (q, pts), expected) << "trial " << trial;
    (expected ? inside : outside)++;
  }
  EXPECT_GT (inside, 300);
  EXPECT_GT (outside, 300);
}

TEST (ConvexHull, InvariantUnderRigidMotion)
{
  std::mt19937_64 rng (11);
  std::uniform_real_distribution<double> u (-1.0, 1.0);
  Eigen::Matrix2d rotation;
  const double a = 0.7;
  rotation << std::cos (a), -std::sin (a), std::sin (a), std::cos (a);
  const Eigen::Vector2d shift (3.0, -2.0);
  for (int trial = 0; trial < 500; ++trial)
  {
    std::vector<Eigen::Vector2d> pts (8), moved (8);
    for (std::size_t i = 0; i < pts.size (); ++i)
    {
      pts[i] = {u (rng), u (rng)};
      moved[i] = rotation * pts[i] + shift;
    }
    const Eigen::Vector2d q (u (rng), u (rng));
    // Far from the boundary the answer cannot depend on rounding.
    EXPECT_EQ (refine::detail::insideConvexHull (q, pts),
               refine::detail::insideConvexHull (rotation * q + shift, moved));
  }
}

TEST (PointGridHash, AgreesWithBruteForce)
{
  std::mt19937_64 rng (3);
  std::uniform_real_distribution<double> u (-2.0, 2.0);
  const double cell = 0.3;
  refine::detail::PointGridHash grid (cell);
  std::vector<Eigen::Vector3d> stored;
  for (int i = 0; i < 400; ++i)
  {
    stored.emplace_back (u (rng), u (rng), u (rng));
    grid.insert (stored.back ());
  }
  EXPECT_EQ (grid.size (), stored.size ());
  int hits = 0;
  for (int i = 0; i < 4000; ++i)
  {
    const Eigen::Vector3d x (u (rng), u (rng), u (rng));
    const double radius = (i % 2 == 0) ? cell : 0.5 * cell;
    bool expected = false;
    for (const auto& p : stored)
      expected = expected || (p - x).squaredNorm () < radius * radius;
    ASSERT_EQ (grid.anyCloserThan (x, radius), expected) << i;
    hits += expected ? 1 : 0;
  }
  EXPECT_GT (hits, 100);
  EXPECT_LT (hits, 3900);
}

TEST (PointGridHash, StrictDistanceAndEmpty)
{
  refine::detail::PointGridHash grid (1.0);
  EXPECT_FALSE (grid.anyCloserThan ({0, 0, 0}, 1.0));
  grid.insert ({0.5, 0, 0});
  EXPECT_FALSE (grid.anyCloserThan ({1.5, 0, 0}, 1.0)) << "exactly rho away is not closer than rho";
  EXPECT_TRUE (grid.anyCloserThan ({1.49, 0, 0}, 1.0));
  EXPECT_TRUE (grid.anyCloserThan ({-0.49, 0, 0}, 1.0)) << "across a cell boundary at the origin";
}

TEST (PointGridHash, NegativeCellsAndCellsThatShareAKey)
{
  refine::detail::PointGridHash grid (1.0); // cells of 2: cell keys wrap every 2^22 units
  grid.insert ({-0.3, -0.2, -5.1});
  EXPECT_TRUE (grid.anyCloserThan ({0.6, -0.2, -5.1}, 1.0)) << "x cells -1 and 0";
  EXPECT_FALSE (grid.anyCloserThan ({0.71, -0.2, -5.1}, 1.0));
  EXPECT_TRUE (grid.anyCloserThan ({0.3, 0.4, -5.1}, 1.0)) << "x and y cells 0 against -1";
  EXPECT_FALSE (grid.anyCloserThan ({0.3, 0.6, -5.1}, 1.0));
  // A point 2^21 cells away shares the key of the cell at the origin: it lengthens that cell's chain
  // but is never near a query there.
  const double far = std::ldexp (1.0, 22);
  grid.insert ({far + 0.5, 0.5, 0.5});
  EXPECT_FALSE (grid.anyCloserThan ({0.5, 0.5, 0.5}, 1.0));
  EXPECT_TRUE (grid.anyCloserThan ({far + 0.2, 0.5, 0.5}, 1.0));
  grid.insert ({0.5, 0.5, 0.5});
  EXPECT_TRUE (grid.anyCloserThan ({0.6, 0.5, 0.5}, 1.0));
  EXPECT_EQ (grid.size (), 3u);
}

TEST (FlatSpacing, HandValuesInLongDouble)
{
  // sqrt(pi r^2 / k) in long double, rounded once: sqrt(pi) is 0x1.c5bf891b4ef6bp+0, where the double
  // sqrt (M_PI) is 0x1.c5bf891b4ef6ap+0. The decoder's acceptance spacings and the coded local
  // schedules were made with these bits.
  EXPECT_EQ (refine::flatSpacing (1.0, 1), 0x1.c5bf891b4ef6bp+0);
  EXPECT_NE (refine::flatSpacing (1.0, 1), std::sqrt (M_PI));
  EXPECT_EQ (refine::flatSpacing (4.0, 4), refine::flatSpacing (1.0, 1));
  EXPECT_DOUBLE_EQ (refine::flatSpacing (0.25, 8), 0.31332853432887503);
  EXPECT_EQ (refine::flatSpacing (0.018, 16), 0x1.e7037f1cbfec6p-5); // in double: ...ec5p-5
  EXPECT_EQ (refine::flatSpacing (9.0, 3), 0x1.88f51bd3a1593p+1);    // sqrt (3 pi)
  // From the radius, (pi r) r: not the same bits as from r^2 rounded to double.
  EXPECT_EQ (refine::flatSpacingOfRadius (0.017, 3), 0x1.1d066fa9342dap-6);
  EXPECT_EQ (refine::flatSpacing (0.017 * 0.017, 3), 0x1.1d066fa9342d9p-6);
  EXPECT_DOUBLE_EQ (refine::flatSpacingOfRadius (2.0, 4), std::sqrt (M_PI));
}

TEST (FlatSpacing, SpacingOfNeighboursIsTheKthDistancesAndIsolatedSitesTheBallsCount)
{
  mls::Neighbourhood neighbours;
  for (const double d : {4.0, 1.0, 3.0, 2.0})
    neighbours.positions.emplace_back (1.0 + d, 2.0, 3.0);
  std::vector<double> scratch;
  const Eigen::Vector3d x (1.0, 2.0, 3.0);
  EXPECT_EQ (refine::spacingOfNeighbours (neighbours, x, 3, scratch), refine::flatSpacing (9.0, 3));
  EXPECT_EQ (refine::spacingOfNeighbours (neighbours, x, 1, scratch), refine::flatSpacing (1.0, 1));
  EXPECT_EQ (refine::spacingOfNeighbours (neighbours, x, 5, scratch), 0.0) << "fewer than k points";
  // k = 16 and 3 points near the site (the other 20 far): its ball doubles 4 times (0.01 -> 0.16)
  // and holds 3 points.
  std::vector<Eigen::Vector3f> sample{{0.0f, 0.0f, 0.0f}, {0.001f, 0.0f, 0.0f}, {0.0f, 0.001f, 0.0f}};
  for (int i = 0; i < 20; ++i)
    sample.emplace_back (10.0f + 0.01f * static_cast<float> (i), 0.0f, 0.0f);
  const std::vector<double> s =
    refine::localSpacings (mls::CellGrid (sample, 0.02), {Eigen::Vector3d::Zero ()}, 16, 0.01);
  ASSERT_EQ (s.size (), 1u);
  EXPECT_EQ (s[0], refine::flatSpacingOfRadius (0.01 * 16.0, 3));
}

TEST (Candidates, GridOnAPlaneHasSpacingRhoWithinTheDisc)
{
  const auto samples = test::samplePlane (0.05, 1.0, 0.0, 1);
  mls::MLSParameters params;
  params.h = 0.1;
  const mls::MLSResult projection = mls::projectPoint ({0.01, -0.02, 0.03}, samples, params);
  ASSERT_TRUE (projection.valid ());
  std::vector<refine::Candidate> candidates;
  const double rho = 0.025, extent = 0.1;
  refine::generateCandidates (projection, rho, extent, candidates);
  // Lattice points of a disc of radius 4 (in units of rho): 49.
  EXPECT_EQ (candidates.size (), 49u);
  for (const auto& c : candidates)
  {
    EXPECT_LE (c.uv.norm (), extent + 1e-12);
    EXPECT_NEAR (std::remainder (c.uv.x (), rho), 0.0, 1e-12);
    EXPECT_NEAR (std::remainder (c.uv.y (), rho), 0.0, 1e-12);
    EXPECT_NEAR (c.position.z (), 0.0, 1e-9) << "lifted onto the plane z = 0";
    EXPECT_NEAR ((c.position - projection.plane.q).norm (), c.uv.norm (), 1e-9);
  }
}

TEST (Candidates, LiftedOntoTheSphere)
{
  const double radius = 1.0;
  const auto samples = test::sampleSphereCap (radius, 0.02, 0.5, 0.0, 2);
  mls::MLSParameters params;
  params.h = 0.05;
  const mls::MLSResult projection = mls::projectPoint ({0.0, 0.0, 1.01}, samples, params);
  ASSERT_TRUE (projection.valid ());
  std::vector<refine::Candidate> candidates;
  refine::generateCandidates (projection, 0.0125, 0.05, candidates);
  ASSERT_FALSE (candidates.empty ());
  double worst = 0.0;
  for (const auto& c : candidates)
    worst = std::max (worst, std::abs (c.position.norm () - radius));
  // A quadratic over a disc of radius h = 0.05 on a unit sphere: the quartic term is ~h^4 / 8.
  EXPECT_LT (worst, 1e-5);
}

TEST (Candidates, NothingFromAnInvalidProjection)
{
  mls::MLSResult invalid;
  std::vector<refine::Candidate> candidates (3);
  refine::generateCandidates (invalid, 0.1, 1.0, candidates);
  EXPECT_TRUE (candidates.empty ());
}

TEST (LevelSchedule, HalvingAndChecks)
{
  const auto schedule = refine::halvingSchedule (3, 0.4, 1.6);
  ASSERT_EQ (schedule.size (), 3u);
  EXPECT_DOUBLE_EQ (schedule[2].rho, 0.1);
  EXPECT_DOUBLE_EQ (schedule[2].h, 0.4);
  EXPECT_TRUE (refine::checkSchedule (schedule).empty ());
  EXPECT_FALSE (refine::checkSchedule ({{1.0, 1.0}}).empty ()) << "rho must be below h";
  EXPECT_FALSE (refine::checkSchedule ({{0.1, 1.0}, {-0.1, 1.0}}).empty ());
  EXPECT_FALSE (refine::checkSchedule ({{std::nan (""), 1.0}}).empty ());
}
