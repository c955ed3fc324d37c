// SPDX-License-Identifier: BSD-3-Clause
#include "analytic_surfaces.h"

#include <pcl_ppss/mls/cell_grid.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

using namespace pcl_ppss;

namespace {

std::vector<Eigen::Vector3f>
randomPoints (std::size_t n, std::uint64_t seed)
{
  std::mt19937_64 rng (seed);
  std::vector<Eigen::Vector3f> points;
  for (std::size_t i = 0; i < n; ++i)
    points.emplace_back (static_cast<float> (test::symmetricUnit (rng)), static_cast<float> (test::symmetricUnit (rng)),
                         static_cast<float> (0.1 * test::symmetricUnit (rng)));
  return points;
}

std::vector<std::uint32_t>
bruteForce (const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3d& x, double radius)
{
  std::vector<std::uint32_t> out;
  for (std::uint32_t i = 0; i < points.size (); ++i)
    if ((points[i].cast<double> () - x).squaredNorm () <= radius * radius)
      out.push_back (i);
  return out;
}

} // namespace

TEST (CellGrid, FindsExactlyThePointsWithinTheRadiusForAnyRadius)
{
  const auto points = randomPoints (3000, 1);
  const mls::CellGrid grid (points, 0.1);
  std::mt19937_64 rng (2);
  std::vector<std::uint32_t> found;
  for (int q = 0; q < 300; ++q)
  {
    const Eigen::Vector3d x (1.2 * test::symmetricUnit (rng), 1.2 * test::symmetricUnit (rng),
                             0.2 * test::symmetricUnit (rng));
    const double radius = q % 3 == 0 ? 0.05 : (q % 3 == 1 ? 0.1 : 0.35); // below, at and above the cell size
    grid.gatherIndices (x, radius, found);
    std::vector<std::uint32_t> sorted = found;
    std::sort (sorted.begin (), sorted.end ());
    EXPECT_EQ (sorted, bruteForce (points, x, radius)) << "query " << q;
    mls::Neighbourhood nb;
    EXPECT_EQ (grid.gather (x, radius, nb), found.size ());
    for (std::size_t i = 0; i < found.size (); ++i)
      EXPECT_EQ (nb.positions[i], points[found[i]].cast<double> ());
  }
}

TEST (CellGrid, OrderIsInputOrderWithinACellAndRepeatable)
{
  // Points in one cell come back in input order; a grid built again answers identically.
  std::vector<Eigen::Vector3f> points = {{0.01f, 0.01f, 0.01f}, {0.02f, 0.0f, 0.0f}, {0.0f, 0.03f, 0.0f}};
  const mls::CellGrid grid (points, 1.0);
  std::vector<std::uint32_t> found;
  grid.gatherIndices (Eigen::Vector3d (0.01, 0.01, 0.0), 0.5, found);
  EXPECT_EQ (found, (std::vector<std::uint32_t>{0, 1, 2}));
  const auto many = randomPoints (2000, 4);
  const mls::CellGrid a (many, 0.07), b (many, 0.07);
  std::vector<std::uint32_t> fa, fb;
  for (int q = 0; q < 50; ++q)
  {
    const Eigen::Vector3d x = many[static_cast<std::size_t> (q * 37)].cast<double> ();
    a.gatherIndices (x, 0.1, fa);
    b.gatherIndices (x, 0.1, fb);
    EXPECT_EQ (fa, fb);
  }
}

TEST (CellGrid, BoundaryPointsAndDegenerateInputs)
{
  // A point exactly at the radius is in (<=), as in the brute force; empty grids and bad queries find nothing.
  const std::vector<Eigen::Vector3f> points = {{0.0f, 0.0f, 0.0f}, {0.5f, 0.0f, 0.0f}};
  const mls::CellGrid grid (points, 0.25);
  std::vector<std::uint32_t> found;
  grid.gatherIndices (Eigen::Vector3d::Zero (), 0.5, found);
  EXPECT_EQ (found.size (), 2u);
  grid.gatherIndices (Eigen::Vector3d (std::nan (""), 0.0, 0.0), 1.0, found);
  EXPECT_TRUE (found.empty ());
  grid.gatherIndices (Eigen::Vector3d (100.0, 100.0, 100.0), 1.0, found);
  EXPECT_TRUE (found.empty ());
  const mls::CellGrid empty (std::vector<Eigen::Vector3f>{}, 0.1);
  empty.gatherIndices (Eigen::Vector3d::Zero (), 1.0, found);
  EXPECT_TRUE (found.empty ());
  EXPECT_EQ (empty.size (), 0u);
}

TEST (CellGrid, SparseBoxesUseTheHashAndAnswerTheSame)
{
  // Two clusters 500 units apart: far more cells than 16 per point, so the grid hashes its occupied
  // cells instead of storing the box densely; the answers (and their order) are those of a dense grid.
  auto points = randomPoints (1500, 6);
  const std::size_t half = points.size () / 2;
  for (std::size_t i = half; i < points.size (); ++i)
    points[i] += Eigen::Vector3f (500.0f, 0.0f, 0.0f);
  const mls::CellGrid grid (points, 0.1);
  std::mt19937_64 rng (8);
  std::vector<std::uint32_t> found;
  for (int q = 0; q < 200; ++q)
  {
    const Eigen::Vector3d x = points[static_cast<std::size_t> (q * 7)].cast<double> () +
                              0.05 * Eigen::Vector3d (test::symmetricUnit (rng), test::symmetricUnit (rng), 0.0);
    grid.gatherIndices (x, 0.12, found);
    std::vector<std::uint32_t> sorted = found;
    std::sort (sorted.begin (), sorted.end ());
    EXPECT_EQ (sorted, bruteForce (points, x, 0.12)) << "query " << q;
  }
  // The same cluster alone (dense) gives the same order for the same queries.
  const std::vector<Eigen::Vector3f> first (points.begin (), points.begin () + static_cast<std::ptrdiff_t> (half));
  const mls::CellGrid dense (first, 0.1);
  std::vector<std::uint32_t> from_dense;
  for (int q = 0; q < 50; ++q)
  {
    const Eigen::Vector3d x = first[static_cast<std::size_t> (q * 11)].cast<double> ();
    grid.gatherIndices (x, 0.1, found);
    dense.gatherIndices (x, 0.1, from_dense);
    EXPECT_EQ (found, from_dense) << "query " << q;
  }
}

TEST (CellGrid, NonFinitePointsAreNeverFoundAndDoNotDisturbTheOthers)
{
  auto points = randomPoints (500, 10);
  const auto clean = points;
  points.insert (points.begin () + 100, Eigen::Vector3f (std::nanf (""), 0.0f, 0.0f));
  points.push_back (Eigen::Vector3f (std::numeric_limits<float>::infinity (), 0.0f, 0.0f));
  const mls::CellGrid grid (points, 0.1), reference (clean, 0.1);
  std::vector<std::uint32_t> found, expected;
  for (int q = 0; q < 40; ++q)
  {
    const Eigen::Vector3d x = clean[static_cast<std::size_t> (q * 11)].cast<double> ();
    grid.gatherIndices (x, 0.15, found);
    reference.gatherIndices (x, 0.15, expected);
    for (auto& i : expected)
      i += i >= 100 ? 1 : 0; // the NaN point sits at index 100 of the grid's input
    std::sort (found.begin (), found.end ());
    std::sort (expected.begin (), expected.end ());
    EXPECT_EQ (found, expected) << "query " << q;
  }
  const std::vector<Eigen::Vector3f> only_nan = {Eigen::Vector3f (std::nanf (""), 0.0f, 0.0f)};
  const mls::CellGrid nan_grid (only_nan, 0.1);
  nan_grid.gatherIndices (Eigen::Vector3d::Zero (), 1.0, found);
  EXPECT_TRUE (found.empty ());
}

TEST (CellGrid, AQueryFarWiderThanTheCellsWalksTheOccupiedCellsInTheSameOrder)
{
  // A sparse hashed grid (two clusters far apart) queried with radii of 1e3 to 1e6 cells: the answer
  // is every point within the radius, in the grid's order (the order of a narrower query over the
  // same points), and it comes at once (a walk over the query box's 10^18 cells would not).
  std::vector<Eigen::Vector3f> points;
  std::mt19937 rng (4);
  std::uniform_real_distribution<float> u (0.0f, 1.0f);
  for (int k = 0; k < 200; ++k)
    points.emplace_back (u (rng), u (rng), u (rng));
  for (int k = 0; k < 200; ++k)
    points.emplace_back (500.0f + u (rng), 500.0f + u (rng), 500.0f + u (rng));
  const mls::CellGrid grid (points, 0.01);
  std::vector<std::uint32_t> wide, narrow;
  for (const double radius : {10.0, 1e3, 1e4})
  {
    grid.gatherIndices (Eigen::Vector3d (0.5, 0.5, 0.5), radius, wide);
    ASSERT_EQ (wide.size (), radius >= 1e3 ? 400u : 200u) << radius;
  }
  // A narrow query (7^3 cells: the box walk) lists its points in the order the wide one (the
  // occupied-cell walk) lists them.
  const Eigen::Vector3d centre = points[7].cast<double> ();
  grid.gatherIndices (centre, 0.03, narrow);
  ASSERT_FALSE (narrow.empty ());
  grid.gatherIndices (centre, 1e4, wide);
  std::vector<std::uint32_t> within;
  for (const auto i : wide)
    if ((points[i].cast<double> () - centre).squaredNorm () <= 0.03 * 0.03)
      within.push_back (i);
  EXPECT_EQ (within, narrow);
}
