// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/mls/gaussian_weight.h>
#include <pcl_ppss/mls/reference_plane.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace pcl_ppss {
namespace mls {
namespace {

// Eigenvalue ratios below which a neighbourhood has no plane: all points (nearly) coincident, or
// (nearly) on one line. In units of h^2, so the tests are scale invariant.
constexpr double coincident_spread = 1e-24;
constexpr double collinear_ratio = 1e-10;
constexpr int max_halvings = 30;
constexpr double max_turn = 0.5;  // radians per step
constexpr double max_shift = 0.5; // h per step

/** \brief The neighbours relative to r, scaled by 1/h (so that h = 1 below). */
const std::vector<Eigen::Vector3d>&
scaledOffsets (const Eigen::Vector3d& r, const Neighbourhood& neighbours, double h)
{
  // One buffer per thread, reused across calls: no allocation per projection once warm.
  thread_local std::vector<Eigen::Vector3d> offsets;
  offsets.resize (neighbours.size ());
  const double inv_h = 1.0 / h;
  for (std::size_t i = 0; i < neighbours.size (); ++i)
    offsets[i] = (neighbours.positions[i] - r) * inv_h;
  return offsets;
}

/** \brief Eq. (1) in scaled units: sum u_i^2 w_i, u_i = <n, d_i> - t, w_i = exp(-|d_i - t n|^2). */
double
energyScaled (const std::vector<Eigen::Vector3d>& d, const Eigen::Vector3d& n, double t)
{
  double e = 0.0;
  for (const auto& di : d)
  {
    const double u = n.dot (di) - t;
    e += u * u * gaussianWeight ((di - t * n).squaredNorm ());
  }
  return e;
}

/** \brief Eq. (1) with its first and second derivatives in n (Euclidean, before the unit-sphere
 * constraint) and t. Each term is f(a, t) = u^2 w with a = <n, d>, u = a - t, w = exp(-|d - t n|^2),
 * so dw/da = 2 t w and dw/dt = 2 u w; the n-derivatives are f_a d and f_aa d d^T. */
struct EnergyDerivatives
{
  double e = 0.0;
  Eigen::Vector3d grad_n = Eigen::Vector3d::Zero ();
  double grad_t = 0.0;
  Eigen::Matrix3d hess_nn = Eigen::Matrix3d::Zero ();
  Eigen::Vector3d hess_nt = Eigen::Vector3d::Zero ();
  double hess_tt = 0.0;
};

EnergyDerivatives
energyDerivatives (const std::vector<Eigen::Vector3d>& d, const Eigen::Vector3d& n, double t)
{
  EnergyDerivatives out;
  for (const auto& di : d)
  {
    const double u = n.dot (di) - t;
    const double u2 = u * u;
    const double w = gaussianWeight ((di - t * n).squaredNorm ());
    const double tu = t * u;
    out.e += u * u * w; // the same expression as energyScaled: both energies agree to the bit
    const double f_a = w * (2.0 * u + 2.0 * tu * u);
    const double f_aa = w * (2.0 + 8.0 * tu + 4.0 * tu * tu);
    out.grad_n += f_a * di;
    out.hess_nn.noalias () += f_aa * di * di.transpose ();
    out.grad_t += w * (2.0 * u2 * u - 2.0 * u);
    out.hess_nt += (w * (-2.0 + 6.0 * u2 - 4.0 * tu + 4.0 * tu * u2)) * di;
    out.hess_tt += w * (2.0 - 10.0 * u2 + 4.0 * u2 * u2);
  }
  return out;
}

/** \brief Weighted covariance of the offsets about their weighted centroid, weights about \a centre.
 * Returns the weight sum (0 when every weight underflowed). */
double
weightedCovariance (const std::vector<Eigen::Vector3d>& d, const Eigen::Vector3d& centre, Eigen::Matrix3d& covariance)
{
  double weight_sum = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero ();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero ();
  for (const auto& di : d)
  {
    const Eigen::Vector3d x = di - centre;
    const double w = gaussianWeight (x.squaredNorm ());
    weight_sum += w;
    first += w * x;
    second.noalias () += w * x * x.transpose ();
  }
  covariance.setZero ();
  if (!(weight_sum > 0.0))
    return 0.0;
  const Eigen::Vector3d mean = first / weight_sum;
  covariance = second / weight_sum - mean * mean.transpose ();
  return weight_sum;
}

/** \brief Smallest eigenvector of a covariance and lambda0 / sum(lambda); false when the
 * neighbourhood is coincident or collinear. */
bool
smallestEigenvector (const Eigen::Matrix3d& covariance, Eigen::Vector3d& n, double& surface_variation)
{
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver (covariance);
  const Eigen::Vector3d lambda = solver.eigenvalues ().cwiseMax (0.0); // ascending
  const double sum = lambda.sum ();
  if (!(lambda[2] > coincident_spread) || !std::isfinite (sum) || lambda[1] < collinear_ratio * lambda[2])
    return false;
  n = solver.eigenvectors ().col (0).normalized ();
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

/** \brief The Newton step on the unit sphere x R: tangent coordinates (v1, v2) of the normal in the
 * basis (b1, b2) and the offset change dt. Where the Hessian is not positive definite, a bounded
 * steepest-descent step instead. */
Eigen::Vector3d
newtonStep (const EnergyDerivatives& de, const Eigen::Vector3d& n, const Eigen::Vector3d& b1, const Eigen::Vector3d& b2)
{
  // Second-order model of E(normalize(n + v1 b1 + v2 b2), t + dt): the Euclidean Hessian in the
  // tangent plane minus <n, grad> for the sphere's curvature.
  const double radial = n.dot (de.grad_n);
  const Eigen::Vector3d g (b1.dot (de.grad_n), b2.dot (de.grad_n), de.grad_t);
  Eigen::Matrix3d hessian;
  hessian (0, 0) = b1.dot (de.hess_nn * b1) - radial;
  hessian (1, 1) = b2.dot (de.hess_nn * b2) - radial;
  hessian (0, 1) = hessian (1, 0) = b1.dot (de.hess_nn * b2);
  hessian (0, 2) = hessian (2, 0) = b1.dot (de.hess_nt);
  hessian (1, 2) = hessian (2, 1) = b2.dot (de.hess_nt);
  hessian (2, 2) = de.hess_tt;
  Eigen::LLT<Eigen::Matrix3d> llt (hessian);
  Eigen::Vector3d step;
  if (llt.info () == Eigen::Success)
    step = llt.solve (-g);
  else
  {
    const double norm = g.norm ();
    step = norm > 0.0 ? Eigen::Vector3d (-0.25 * g / norm) : Eigen::Vector3d::Zero ();
  }
  // Bound the step: a local method, kept near the local minimum it starts by.
  const double turn = step.head<2> ().norm ();
  if (turn > max_turn)
    step.head<2> () *= max_turn / turn;
  step[2] = std::clamp (step[2], -max_shift, max_shift);
  return step;
}

} // namespace

double
planeEnergy (const Eigen::Vector3d& r, const Neighbourhood& neighbours, const Eigen::Vector3d& n, double t, double h)
{
  return energyScaled (scaledOffsets (r, neighbours, h), n, t / h);
}

ReferencePlane
computeReferencePlane (const Eigen::Vector3d& r,
                       const Neighbourhood& neighbours,
                       const MLSParameters& params,
                       const Eigen::Vector3d& orientation_hint,
                       std::vector<double>* energy_trace,
                       const Eigen::Vector3d& initial_normal)
{
  ReferencePlane plane;
  plane.q = r;
  if (energy_trace)
    energy_trace->clear ();
  if (neighbours.size () < 3 || !(params.h > 0.0))
    return plane; // Degenerate
  const std::vector<Eigen::Vector3d>& d = scaledOffsets (r, neighbours, params.h);
  const bool has_hint = orientation_hint.squaredNorm () > 0.0 && orientation_hint.allFinite ();
  const bool warm = params.max_rounds > 0 && initial_normal.squaredNorm () > 0.0 && initial_normal.allFinite ();

  // Start: t = 0 and n given, or n from the weighted covariance about the weighted centroid.
  Eigen::Matrix3d covariance;
  Eigen::Vector3d n;
  double surface_variation = 0.0;
  if (warm)
    n = initial_normal.normalized ();
  else
  {
    if (!(weightedCovariance (d, Eigen::Vector3d::Zero (), covariance) > 0.0) ||
        !smallestEigenvector (covariance, n, surface_variation))
      return plane;
    if (!has_hint)
      n = canonicalSign (n);
  }
  if (has_hint && n.dot (orientation_hint) < 0.0)
    n = -n;

  double t = 0.0;
  if (params.max_rounds == 0)
  {
    // The linear shortcut: the foot of r on the plane through the weighted centroid.
    double weight_sum = 0.0;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero ();
    for (const auto& di : d)
    {
      const double w = gaussianWeight (di.squaredNorm ());
      weight_sum += w;
      centroid += w * di;
    }
    t = n.dot (centroid / weight_sum);
  }

  // Newton's method on (n, t) jointly, n on the unit sphere, with step halving: each accepted step
  // lowers Eq. (1), so the energy never increases from one round to the next.
  EnergyDerivatives at = energyDerivatives (d, n, t);
  if (energy_trace)
    energy_trace->push_back (at.e);
  plane.status = params.max_rounds == 0 ? PlaneStatus::Converged : PlaneStatus::NotConverged;
  for (int round = 1; round <= params.max_rounds; ++round)
  {
    const LocalFrame basis = makeLocalFrame (n);
    Eigen::Vector3d step = newtonStep (at, n, basis.e1, basis.e2);
    bool converged = step.head<2> ().norm () < params.normal_tolerance && std::abs (step[2]) < params.t_tolerance;
    if (!converged)
    {
      bool improved = false;
      for (int halving = 0; halving <= max_halvings && !improved; ++halving, step *= 0.5)
      {
        const Eigen::Vector3d n_new = (n + step[0] * basis.e1 + step[1] * basis.e2).normalized ();
        const double t_new = std::clamp (t + step[2], -1.0, 1.0);
        EnergyDerivatives candidate = energyDerivatives (d, n_new, t_new);
        if (candidate.e <= at.e)
        {
          improved = true;
          converged = step.head<2> ().norm () < params.normal_tolerance && std::abs (t_new - t) < params.t_tolerance;
          n = n_new;
          t = t_new;
          at = candidate;
        }
      }
      // No step lowers E any more: a minimum to machine precision.
      converged = converged || !improved;
    }
    plane.rounds = round;
    if (energy_trace)
      energy_trace->push_back (at.e);
    if (converged)
    {
      plane.status = PlaneStatus::Converged;
      break;
    }
  }

  // PCL's surface variation, of the weighted covariance about q.
  if (params.max_rounds > 0 && weightedCovariance (d, t * n, covariance) > 0.0)
  {
    Eigen::Vector3d unused;
    if (!smallestEigenvector (covariance, unused, surface_variation))
      surface_variation = 0.0;
  }

  plane.t = t * params.h;
  plane.q = r + plane.t * n;
  plane.frame = makeLocalFrame (n);
  plane.energy = at.e;
  plane.surface_variation = surface_variation;
  return plane;
}

} // namespace mls
} // namespace pcl_ppss
