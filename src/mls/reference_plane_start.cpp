// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file reference_plane_start.cpp
 * \brief The plane Eq. (1)'s search starts from: the weighted covariance of the neighbours about their
 * weighted centroid, its smallest eigenvector (or the given normal) oriented, t at r's foot.
 */
#include <pcl_ppss/mls/detail/reference_plane_terms.h>
#include <pcl_ppss/mls/weight_kernel.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace pcl_ppss {
namespace mls {
namespace detail {
namespace {

// Eigenvalue ratios below which a neighbourhood has no plane: all points (nearly) coincident, or
// (nearly) on one line. In units of h^2, so the tests are scale invariant.
constexpr double coincident_spread = 1e-24;
constexpr double collinear_ratio = 1e-10;

/** \brief weightedCovariance for the compact kernel, two neighbours at a time. */
double
weightedCovariance (const OffsetColumns& c, Eigen::Matrix3d& covariance, Eigen::Vector3d& centroid)
{
  Lanes sw = Lanes::Zero (), sx = sw, sy = sw, sz = sw, xx = sw, xy = sw, xz = sw, yy = sw, yz = sw, zz = sw;
  for (std::size_t i = 0; i < c.size (); i += 2)
  {
    Lanes w, dw, ddw;
    compactWeightDerivatives<Lanes> (lanesAt (c.s, i), w, dw, ddw);
    const Lanes x = lanesAt (c.x, i), y = lanesAt (c.y, i), z = lanesAt (c.z, i);
    const Lanes wx = w * x, wy = w * y, wz = w * z;
    sw += w;
    sx += wx;
    sy += wy;
    sz += wz;
    xx += wx * x;
    xy += wx * y;
    xz += wx * z;
    yy += wy * y;
    yz += wy * z;
    zz += wz * z;
  }
  covariance.setZero ();
  centroid.setZero ();
  const double weight_sum = sw[0] + sw[1];
  if (!(weight_sum > 0.0))
    return 0.0;
  const auto sum = [] (const Lanes& l) { return l[0] + l[1]; };
  centroid = Eigen::Vector3d (sum (sx), sum (sy), sum (sz)) / weight_sum;
  covariance << sum (xx), sum (xy), sum (xz), sum (xy), sum (yy), sum (yz), sum (xz), sum (yz), sum (zz);
  covariance = covariance / weight_sum - centroid * centroid.transpose ();
  return weight_sum;
}

/** \brief Weighted covariance of the offsets about their weighted centroid, weights about r.
 * Returns the weight sum (0 when every weight underflowed). */
double
weightedCovariance (const Offsets& d, Eigen::Matrix3d& covariance, Eigen::Vector3d& centroid)
{
  double weight_sum = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero ();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero ();
  for (const auto& o : d)
  {
    const Eigen::Vector3d& x = o.d;
    const double w = gaussianWeight (o.s);
    weight_sum += w;
    first += w * x;
    second.noalias () += w * x * x.transpose ();
  }
  covariance.setZero ();
  centroid.setZero ();
  if (!(weight_sum > 0.0))
    return 0.0;
  centroid = first / weight_sum;
  covariance = second / weight_sum - centroid * centroid.transpose ();
  return weight_sum;
}

/** \brief Smallest eigenvector of a covariance and lambda0 / sum(lambda); false when the
 * neighbourhood is coincident or collinear. */
bool
smallestEigenvector (const Eigen::Matrix3d& covariance, Eigen::Vector3d& n, double& surface_variation)
{
  // The iterative solver: the closed-form one (computeDirect) is faster but its eigenvalues carry
  // errors of ~1e-9 of the largest, which hides collinear neighbourhoods.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver (covariance);
  const Eigen::Vector3d lambda = solver.eigenvalues ().cwiseMax (0.0); // ascending
  const double sum = lambda.sum ();
  if (!(lambda[2] > coincident_spread) || !std::isfinite (sum) || lambda[1] < collinear_ratio * lambda[2])
    return false;
  n = solver.eigenvectors ().col (0).normalized ();
  surface_variation = lambda[0] / sum;
  return true;
}

/** \brief smallestEigenvector by the closed-form solver (several times faster), for the compact
 * kernel: where the spectrum is near degenerate (the two smaller eigenvalues within 1e-6 of the
 * largest of each other or of zero, where the closed form's errors of ~1e-9 of the largest matter) or
 * the result is not finite, the iterative solver decides, as above. */
bool
smallestEigenvectorDirect (const Eigen::Matrix3d& covariance, Eigen::Vector3d& n, double& surface_variation)
{
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect (covariance);
  const Eigen::Vector3d lambda = solver.eigenvalues ().cwiseMax (0.0); // ascending
  const double sum = lambda.sum ();
  const double margin = 1e-6 * lambda[2];
  const Eigen::Vector3d v = solver.eigenvectors ().col (0);
  if (!std::isfinite (sum) || !(lambda[1] > margin) || !(lambda[1] - lambda[0] > margin) || !v.allFinite () ||
      !(v.squaredNorm () > 0.5))
    return smallestEigenvector (covariance, n, surface_variation);
  n = v.normalized ();
  surface_variation = lambda[0] / sum;
  return true;
}

/** \brief Fixed sign for a normal without a hint: its largest-magnitude component is positive. */
Eigen::Vector3d
canonicalSign (const Eigen::Vector3d& n)
{
  Eigen::Index largest = 0;
  n.cwiseAbs ().maxCoeff (&largest);
  return n[largest] < 0.0 ? Eigen::Vector3d (-n) : n;
}

} // namespace

/** \brief The starting plane: n from the weighted covariance about the weighted centroid (weights
 * about r), or the given normal, oriented; t the foot of r on the plane through the centroid. The
 * covariance also tells degenerate neighbourhoods and gives PCL's surface variation. */
template <typename Columns>
bool
startPlane (const Columns& d, const MLSParameters& params, const Eigen::Vector3d& orientation_hint,
            const Eigen::Vector3d& initial_normal, Eigen::Vector3d& n, double& t, double& surface_variation)
{
  const bool has_hint = orientation_hint.squaredNorm () > 0.0 && orientation_hint.allFinite ();
  const bool warm = params.max_rounds > 0 && initial_normal.squaredNorm () > 0.0 && initial_normal.allFinite ();
  Eigen::Matrix3d covariance;
  Eigen::Vector3d centroid;
  if (!(weightedCovariance (d, covariance, centroid) > 0.0))
    return false;
  // The compact kernel's (format 2) planes start from the closed-form eigenvector; the Gaussian's
  // (format 1) from the iterative solver, bit for bit as that format was coded.
  const bool direct = std::is_same_v<Columns, OffsetColumns>;
  if (!(direct ? smallestEigenvectorDirect (covariance, n, surface_variation)
               : smallestEigenvector (covariance, n, surface_variation)))
    return false;
  if (warm)
    n = initial_normal.normalized ();
  else if (!has_hint)
    n = canonicalSign (n);
  if (has_hint && n.dot (orientation_hint) < 0.0)
    n = -n;
  t = std::clamp (n.dot (centroid), -1.0, 1.0);
  return true;
}

template bool startPlane<Offsets> (const Offsets& d, const MLSParameters& params,
                                   const Eigen::Vector3d& orientation_hint, const Eigen::Vector3d& initial_normal,
                                   Eigen::Vector3d& n, double& t, double& surface_variation);
template bool startPlane<OffsetColumns> (const OffsetColumns& d, const MLSParameters& params,
                                         const Eigen::Vector3d& orientation_hint, const Eigen::Vector3d& initial_normal,
                                         Eigen::Vector3d& n, double& t, double& surface_variation);

} // namespace detail
} // namespace mls
} // namespace pcl_ppss
