// SPDX-License-Identifier: BSD-3-Clause
#include "analytic_surfaces.h"

#include <pcl_ppss/mls/local_frame.h>

#include <gtest/gtest.h>

using pcl_ppss::mls::LocalFrame;
using pcl_ppss::mls::makeLocalFrame;

namespace {

void
expectOrthonormalRightHanded (const LocalFrame& f, const Eigen::Vector3d& n)
{
  EXPECT_NEAR (f.e1.norm (), 1.0, 1e-14);
  EXPECT_NEAR (f.e2.norm (), 1.0, 1e-14);
  EXPECT_NEAR (f.e1.dot (f.e2), 0.0, 1e-14);
  EXPECT_NEAR (f.e1.dot (n), 0.0, 1e-14);
  EXPECT_NEAR (f.e2.dot (n), 0.0, 1e-14);
  EXPECT_LT ((f.e1.cross (f.e2) - n).norm (), 1e-14);
  EXPECT_EQ (f.n, n);
}

} // namespace

TEST (LocalFrame, OrthonormalAndRightHandedForRandomNormals)
{
  std::mt19937_64 rng (7);
  for (int i = 0; i < 10000; ++i)
  {
    Eigen::Vector3d n (pcl_ppss::test::symmetricUnit (rng), pcl_ppss::test::symmetricUnit (rng),
                       pcl_ppss::test::symmetricUnit (rng));
    if (n.norm () < 1e-3)
      continue;
    n.normalize ();
    expectOrthonormalRightHanded (makeLocalFrame (n), n);
  }
}

TEST (LocalFrame, AxesAndSignedZeroAreHandled)
{
  for (const Eigen::Vector3d& n : {Eigen::Vector3d (0, 0, 1), Eigen::Vector3d (0, 0, -1), Eigen::Vector3d (1, 0, 0),
                                   Eigen::Vector3d (0, 1, 0), Eigen::Vector3d (-1, 0, 0), Eigen::Vector3d (0, -1, 0)})
    expectOrthonormalRightHanded (makeLocalFrame (n), n);
  // +0 and -0 in z are the same normal: the same frame, bit for bit.
  const LocalFrame a = makeLocalFrame (Eigen::Vector3d (0.6, 0.8, 0.0));
  const LocalFrame b = makeLocalFrame (Eigen::Vector3d (0.6, 0.8, -0.0));
  EXPECT_EQ (a.e1, b.e1);
  EXPECT_EQ (a.e2, b.e2);
}

TEST (LocalFrame, IsAFunctionOfTheNormal)
{
  // The encoder and decoder rely on it: the same n gives the same bits, and nearby normals in the
  // same hemisphere give nearby frames (continuity away from n.z = 0).
  const Eigen::Vector3d n = Eigen::Vector3d (0.3, -0.4, 0.8).normalized ();
  const LocalFrame f = makeLocalFrame (n);
  EXPECT_EQ (f.e1, makeLocalFrame (n).e1);
  const Eigen::Vector3d m = (n + Eigen::Vector3d (1e-6, 0, 0)).normalized ();
  EXPECT_LT ((makeLocalFrame (m).e1 - f.e1).norm (), 1e-5);
  EXPECT_LT ((makeLocalFrame (m).e2 - f.e2).norm (), 1e-5);
}

TEST (LocalFrame, LocalAndWorldCoordinatesAreInverse)
{
  const LocalFrame f = makeLocalFrame (Eigen::Vector3d (-0.2, 0.5, -0.7).normalized ());
  const Eigen::Vector3d v (0.3, -1.2, 2.5);
  EXPECT_LT ((f.toWorld (f.toLocal (v)) - v).norm (), 1e-14);
}
