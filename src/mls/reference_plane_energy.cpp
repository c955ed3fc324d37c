// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file reference_plane_energy.cpp
 * \brief Eq. (1) and its first and second derivatives in n and t over the scaled neighbours: the
 * Gaussian's closed form, and the compact kernel's for any theta(s), two neighbours at a time.
 */
#include <pcl_ppss/mls/detail/reference_plane_terms.h>
#include <pcl_ppss/mls/weight_kernel.h>

namespace pcl_ppss {
namespace mls {
namespace detail {
namespace {

/** \brief |d - t n|^2 = |d|^2 - 2 t <n, d> + t^2 for unit n: the weight's argument along the normal line. */
inline double
squaredDistanceToFoot (const Offset& o, double a, double t)
{
  return o.s - 2.0 * t * a + t * t;
}

/** \brief Frame coordinates (<b1, d>, <b2, d>, <n, d>) of two neighbours. */
inline void
frameLanes (const OffsetColumns& c, std::size_t i, const LocalFrame& f, Lanes& x, Lanes& y, Lanes& a)
{
  const Lanes dx = lanesAt (c.x, i), dy = lanesAt (c.y, i), dz = lanesAt (c.z, i);
  x = f.e1.x () * dx + f.e1.y () * dy + f.e1.z () * dz;
  y = f.e2.x () * dx + f.e2.y () * dy + f.e2.z () * dz;
  a = f.n.x () * dx + f.n.y () * dy + f.n.z () * dz;
}

} // namespace

/** \brief Eq. (1) in scaled units: sum u_i^2 w_i, u_i = <n, d_i> - t, w_i = exp(-|d_i - t n|^2). */
double
energyScaled (const Offsets& d, const Eigen::Vector3d& n, double t)
{
  double e = 0.0;
  for (const auto& o : d)
  {
    const double a = n.dot (o.d);
    const double u = a - t;
    e += u * u * gaussianWeight (squaredDistanceToFoot (o, a, t));
  }
  return e;
}

EnergyDerivatives
energyDerivatives (const Offsets& d, const LocalFrame& frame, double t)
{
  EnergyDerivatives out;
  for (const auto& o : d)
  {
    const double x = frame.e1.dot (o.d);
    const double y = frame.e2.dot (o.d);
    const double a = frame.n.dot (o.d);
    const double u = a - t;
    const double u2 = u * u;
    const double w = gaussianWeight (squaredDistanceToFoot (o, a, t));
    const double tu = t * u;
    out.e += u * u * w; // the same expression as energyScaled: both energies agree to the bit
    const double f_a = w * (2.0 * u + 2.0 * tu * u);
    const double f_aa = w * (2.0 + 8.0 * tu + 4.0 * tu * tu);
    const double f_at = w * (-2.0 + 6.0 * u2 - 4.0 * tu + 4.0 * tu * u2);
    out.grad[0] += f_a * x;
    out.grad[1] += f_a * y;
    out.grad[2] += w * (2.0 * u2 * u - 2.0 * u);
    out.radial += f_a * a;
    out.h11 += f_aa * x * x;
    out.h12 += f_aa * x * y;
    out.h22 += f_aa * y * y;
    out.h1t += f_at * x;
    out.h2t += f_at * y;
    out.htt += w * (2.0 - 10.0 * u2 + 4.0 * u2 * u2);
  }
  return out;
}

/** \brief Eq. (1) in scaled units for the compact kernel. */
double
energyScaled (const OffsetColumns& c, const Eigen::Vector3d& n, double t)
{
  Lanes e = Lanes::Zero ();
  for (std::size_t i = 0; i < c.size (); i += 2)
  {
    const Lanes a = n.x () * lanesAt (c.x, i) + n.y () * lanesAt (c.y, i) + n.z () * lanesAt (c.z, i);
    const Lanes u = a - t;
    Lanes w, dw, ddw;
    compactWeightDerivatives<Lanes> (lanesAt (c.s, i) - 2.0 * t * a + t * t, w, dw, ddw);
    e += u * u * w;
  }
  return e[0] + e[1];
}

/** \brief energyDerivatives for any theta(s), s = |d - t n|^2: with ds/da = -2t and ds/dt = -2u,
 * w_a = -2t w', w_t = -2u w', w_aa = 4t^2 w'', w_at = 4tu w'' - 2w', w_tt = 4u^2 w'' + 2w', and
 * f = u^2 w gives f_a = 2u w + u^2 w_a, f_aa = 2w + 4u w_a + u^2 w_aa,
 * f_at = -2w + 2u (w_t - w_a) + u^2 w_at, f_t = -2u w + u^2 w_t, f_tt = 2w - 4u w_t + u^2 w_tt.
 * Here for the compact kernel, two neighbours at a time (the energy's sum is energyScaled's, to the
 * bit); the Gaussian keeps its own closed form (format-1 streams, bit for bit). */
EnergyDerivatives
energyDerivatives (const OffsetColumns& c, const LocalFrame& frame, double t)
{
  Lanes e = Lanes::Zero (), g1 = e, g2 = e, gt = e, radial = e, h11 = e, h12 = e, h22 = e, h1t = e, h2t = e, htt = e;
  for (std::size_t i = 0; i < c.size (); i += 2)
  {
    Lanes x, y, a, w, dw, ddw;
    frameLanes (c, i, frame, x, y, a);
    compactWeightDerivatives<Lanes> (lanesAt (c.s, i) - 2.0 * t * a + t * t, w, dw, ddw);
    const Lanes u = a - t;
    const Lanes u2 = u * u;
    const Lanes w_a = (-2.0 * t) * dw;
    const Lanes w_t = -2.0 * u * dw;
    const Lanes w_aa = (4.0 * t * t) * ddw;
    const Lanes w_at = (4.0 * t) * u * ddw - 2.0 * dw;
    const Lanes w_tt = 4.0 * u2 * ddw + 2.0 * dw;
    e += u * u * w;
    const Lanes f_a = 2.0 * u * w + u2 * w_a;
    const Lanes f_aa = 2.0 * w + 4.0 * u * w_a + u2 * w_aa;
    const Lanes f_at = -2.0 * w + 2.0 * u * (w_t - w_a) + u2 * w_at;
    g1 += f_a * x;
    g2 += f_a * y;
    gt += -2.0 * u * w + u2 * w_t;
    radial += f_a * a;
    h11 += f_aa * x * x;
    h12 += f_aa * x * y;
    h22 += f_aa * y * y;
    h1t += f_at * x;
    h2t += f_at * y;
    htt += 2.0 * w - 4.0 * u * w_t + u2 * w_tt;
  }
  EnergyDerivatives out;
  out.e = e[0] + e[1];
  out.grad = {g1[0] + g1[1], g2[0] + g2[1], gt[0] + gt[1]};
  out.radial = radial[0] + radial[1];
  out.h11 = h11[0] + h11[1];
  out.h12 = h12[0] + h12[1];
  out.h22 = h22[0] + h22[1];
  out.h1t = h1t[0] + h1t[1];
  out.h2t = h2t[0] + h2t[1];
  out.htt = htt[0] + htt[1];
  return out;
}

} // namespace detail
} // namespace mls
} // namespace pcl_ppss
