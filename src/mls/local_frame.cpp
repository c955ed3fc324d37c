// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/mls/local_frame.h>

#include <cmath>

pcl_ppss::mls::LocalFrame
pcl_ppss::mls::makeLocalFrame (const Eigen::Vector3d& n)
{
  // Duff et al. 2017, Listing 3: a branchless basis; sign = +1 for n.z >= 0 (copysign keeps -0 apart,
  // so it is replaced by an explicit comparison to make n.z = -0.0 and +0.0 give the same frame).
  const double sign = n.z () >= 0.0 ? 1.0 : -1.0;
  const double a = -1.0 / (sign + n.z ());
  const double b = n.x () * n.y () * a;
  LocalFrame frame;
  frame.n = n;
  frame.e1 = Eigen::Vector3d (1.0 + sign * n.x () * n.x () * a, sign * b, -sign * n.x ());
  frame.e2 = Eigen::Vector3d (b, sign + n.y () * n.y () * a, -n.y ());
  return frame;
}
