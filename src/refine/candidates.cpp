// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/refine/candidates.h>

#include <cmath>

namespace pcl_ppss {
namespace refine {

void
generateCandidates (const mls::MLSResult& projection, double rho, double extent, std::vector<Candidate>& out)
{
  out.clear ();
  if (!(rho > 0.0) || !(extent >= 0.0) || !projection.valid ())
    return;
  const mls::LocalFrame& frame = projection.plane.frame;
  const Eigen::Vector3d& q = projection.plane.q;
  const mls::LocalPolynomial& g = projection.polynomial;
  const double inverse_scale = 1.0 / g.scale;
  const auto steps = static_cast<long> (std::floor (extent / rho));
  const double extent2 = extent * extent;
  for (long b = -steps; b <= steps; ++b)
    for (long a = -steps; a <= steps; ++a)
    {
      const double u = static_cast<double> (a) * rho;
      const double v = static_cast<double> (b) * rho;
      if (u * u + v * v > extent2)
        continue;
      Candidate c;
      c.uv = {u, v};
      const double height = g.scale * g.evaluate (u * inverse_scale, v * inverse_scale);
      c.position = q + u * frame.e1 + v * frame.e2 + height * frame.n;
      out.push_back (c);
    }
}

} // namespace refine
} // namespace pcl_ppss
