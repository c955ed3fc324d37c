// SPDX-License-Identifier: BSD-3-Clause
// Neighbourhoods that define no surface give a status, never garbage.
#include "analytic_surfaces.h"

#include <pcl_ppss/mls/mls_projection.h>

#include <gtest/gtest.h>

#include <limits>

using namespace pcl_ppss;
using mls::ProjectionStatus;

namespace {

mls::MLSParameters
degenerateParameters ()
{
  mls::MLSParameters p;
  p.h = 0.1;
  return p;
}

void
expectUntouched (const mls::MLSResult& result, const Eigen::Vector3d& r)
{
  EXPECT_FALSE (result.valid ());
  EXPECT_EQ (result.point, r);
  EXPECT_TRUE (result.geometry.normal.allFinite ());
}

} // namespace

TEST (Degenerate, EmptyAndTooSmallNeighbourhoods)
{
  const Eigen::Vector3d r (0.1, 0.2, 0.3);
  mls::Neighbourhood nb;
  auto result = mls::projectPoint (r, nb, degenerateParameters ());
  EXPECT_EQ (result.status, ProjectionStatus::TooFewNeighbours);
  expectUntouched (result, r);
  nb.positions = {Eigen::Vector3d (0.1, 0.2, 0.25), Eigen::Vector3d (0.12, 0.2, 0.3)};
  result = mls::projectPoint (r, nb, degenerateParameters ());
  EXPECT_EQ (result.status, ProjectionStatus::TooFewNeighbours);
  expectUntouched (result, r);
}

TEST (Degenerate, DuplicatesAreCoincident)
{
  const Eigen::Vector3d r (0.0, 0.0, 0.01);
  mls::Neighbourhood nb;
  nb.positions.assign (20, Eigen::Vector3d (0.01, 0.02, 0.0));
  const auto result = mls::projectPoint (r, nb, degenerateParameters ());
  EXPECT_EQ (result.status, ProjectionStatus::Degenerate);
  expectUntouched (result, r);
}

TEST (Degenerate, CollinearNeighboursDefineNoPlane)
{
  const Eigen::Vector3d r (0.0, 0.01, 0.0);
  mls::Neighbourhood nb;
  for (int i = -20; i <= 20; ++i)
    nb.positions.emplace_back (0.01 * i, 0.0, 0.0);
  const auto result = mls::projectPoint (r, nb, degenerateParameters ());
  EXPECT_EQ (result.status, ProjectionStatus::Degenerate);
  expectUntouched (result, r);
}

TEST (Degenerate, FewButPlanarNeighboursGiveAReducedDegree)
{
  const Eigen::Vector3d r (0.0, 0.0, 0.02);
  mls::Neighbourhood nb;
  nb.positions = {Eigen::Vector3d (0, 0, 0), Eigen::Vector3d (0.05, 0, 0), Eigen::Vector3d (0, 0.05, 0),
                  Eigen::Vector3d (-0.05, -0.04, 0), Eigen::Vector3d (0.03, -0.05, 0)};
  const auto result = mls::projectPoint (r, nb, degenerateParameters ());
  EXPECT_EQ (result.status, ProjectionStatus::ReducedDegree);
  EXPECT_TRUE (result.valid ());
  EXPECT_NEAR (result.point.z (), 0.0, 1e-12);
}

TEST (Degenerate, NonFiniteInputAndBadParameters)
{
  const auto nb = test::samplePlane (0.05, 0.3, 0.0, 1);
  const double nan = std::numeric_limits<double>::quiet_NaN ();
  const auto result = mls::projectPoint (Eigen::Vector3d (nan, 0, 0), nb, degenerateParameters ());
  EXPECT_EQ (result.status, ProjectionStatus::Degenerate);
  const auto inf_displacement =
    mls::projectPoint (Eigen::Vector3d::Zero (), nb, degenerateParameters (), std::numeric_limits<double>::infinity ());
  EXPECT_EQ (inf_displacement.status, ProjectionStatus::Degenerate);
  for (double h : {0.0, -1.0, nan})
  {
    auto p = degenerateParameters ();
    p.h = h;
    const Eigen::Vector3d r (0.01, 0.0, 0.01);
    expectUntouched (mls::projectPoint (r, nb, p), r);
  }
  auto bad_order = degenerateParameters ();
  bad_order.order = 7;
  EXPECT_FALSE (bad_order.valid ());
  EXPECT_FALSE (mls::projectPoint (Eigen::Vector3d::Zero (), nb, bad_order).valid ());
}

TEST (Degenerate, FarQueryStaysFinite)
{
  // Neighbours exist but the query is many h away: every weight underflows. No NaN comes out.
  const auto nb = test::samplePlane (0.05, 0.3, 0.0, 1);
  const Eigen::Vector3d r (0.0, 0.0, 100.0);
  const auto result = mls::projectPoint (r, nb, degenerateParameters ());
  EXPECT_FALSE (result.valid ());
  EXPECT_TRUE (result.point.allFinite ());
}
