// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file reference_plane_terms.h
 * \brief What the reference plane's parts share (mls/reference_plane.h; docs/DESIGN.md 2.2): the
 * neighbours relative to r scaled by 1/h in the Gaussian's and the compact kernel's layouts, Eq. (1)
 * and its derivatives over them (src/mls/reference_plane_energy.cpp) and the starting plane
 * (src/mls/reference_plane_start.cpp); the Newton iteration on Eq. (1) is in reference_plane.cpp.
 * Internal to the operator, not API: not installed.
 */
#pragma once

#include <pcl_ppss/mls/local_frame.h>
#include <pcl_ppss/mls/mls_parameters.h>

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace pcl_ppss {
namespace mls {
namespace detail {

/** \brief A neighbour relative to r, scaled by 1/h (so that h = 1 below), and its squared norm. */
struct Offset
{
  Eigen::Vector3d d;
  double s; ///< |d|^2
};
using Offsets = std::vector<Offset>;

/** \brief Eq. (1) with its first and second derivatives, in the tangent basis (b1, b2) of n and in t.
 * Each term is f(a, t) = u^2 w with a = <n, d>, u = a - t, w = exp(-|d - t n|^2), so dw/da = 2 t w
 * and dw/dt = 2 u w; the Euclidean n-derivatives are f_a d and f_aa d d^T, stored here by their
 * components (x, y, a) = (<b1, d>, <b2, d>, <n, d>). */
struct EnergyDerivatives
{
  double e = 0.0;
  Eigen::Vector3d grad = Eigen::Vector3d::Zero (); ///< (dE/dv1, dE/dv2, dE/dt), Euclidean in n
  double radial = 0.0;                             ///< <n, dE/dn>
  double h11 = 0.0, h12 = 0.0, h22 = 0.0, h1t = 0.0, h2t = 0.0, htt = 0.0;
};

/** \brief The compact kernel's neighbours relative to r, scaled by 1/h, as columns (x, y, z, |d|^2),
 * padded to an even count with terms of weight 0, for sums over two lanes. */
struct OffsetColumns
{
  std::vector<double> x, y, z, s;
  std::size_t size () const { return s.size (); }
};

/** \brief Two neighbours at once: each lane sums every other neighbour, the lanes add at the end, so the
 * order of every sum is fixed by the neighbourhood alone. */
using Lanes = Eigen::Array2d;

/** \brief Lanes \a i and \a i + 1 of the column \a v. */
inline Lanes
lanesAt (const std::vector<double>& v, std::size_t i)
{
  return Eigen::Map<const Lanes> (v.data () + i);
}

/** \brief Eq. (1) in scaled units: sum u_i^2 w_i, u_i = <n, d_i> - t, w_i = exp(-|d_i - t n|^2). */
double energyScaled (const Offsets& d, const Eigen::Vector3d& n, double t);

/** \brief Eq. (1) in scaled units for the compact kernel. */
double energyScaled (const OffsetColumns& c, const Eigen::Vector3d& n, double t);

/** \brief Eq. (1) with its first and second derivatives, in the tangent basis (e1, e2) of n and in t
 * (the Gaussian's closed form: format-1 streams, bit for bit). */
EnergyDerivatives energyDerivatives (const Offsets& d, const LocalFrame& frame, double t);

/** \brief energyDerivatives for any theta(s), s = |d - t n|^2, here the compact kernel's, two
 * neighbours at a time. */
EnergyDerivatives energyDerivatives (const OffsetColumns& c, const LocalFrame& frame, double t);

/** \brief The starting plane of Eq. (1)'s search: n from the weighted covariance about the weighted
 * centroid (weights about r), or the given normal, oriented; t the foot of r on the plane through the
 * centroid. False for a degenerate neighbourhood. Instantiated for Offsets and OffsetColumns. */
template <typename Columns>
bool startPlane (const Columns& d, const MLSParameters& params, const Eigen::Vector3d& orientation_hint,
                 const Eigen::Vector3d& initial_normal, Eigen::Vector3d& n, double& t, double& surface_variation);

} // namespace detail
} // namespace mls
} // namespace pcl_ppss
