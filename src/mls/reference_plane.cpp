// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/mls/weight_kernel.h>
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

/** \brief A neighbour relative to r, scaled by 1/h (so that h = 1 below), and its squared norm. */
struct Offset
{
  Eigen::Vector3d d;
  double s; ///< |d|^2
};
using Offsets = std::vector<Offset>;

const Offsets&
scaledOffsets (const Eigen::Vector3d& r, const Neighbourhood& neighbours, double h)
{
  // One buffer per thread, reused across calls: no allocation per projection once warm.
  thread_local Offsets offsets;
  offsets.resize (neighbours.size ());
  const double inv_h = 1.0 / h;
  for (std::size_t i = 0; i < neighbours.size (); ++i)
  {
    offsets[i].d = (neighbours.positions[i] - r) * inv_h;
    offsets[i].s = offsets[i].d.squaredNorm ();
  }
  return offsets;
}

/** \brief |d - t n|^2 = |d|^2 - 2 t <n, d> + t^2 for unit n: the weight's argument along the normal line. */
inline double
squaredDistanceToFoot (const Offset& o, double a, double t)
{
  return o.s - 2.0 * t * a + t * t;
}

/** \brief Eq. (1) in scaled units: sum u_i^2 w_i, u_i = <n, d_i> - t, w_i = exp(-|d_i - t n|^2). */
double
energyScaled (const Offsets& d, const Eigen::Vector3d& n, double t, WeightKernel kernel)
{
  double e = 0.0;
  for (const auto& o : d)
  {
    const double a = n.dot (o.d);
    const double u = a - t;
    e += u * u * kernelWeight (kernel, squaredDistanceToFoot (o, a, t));
  }
  return e;
}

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

EnergyDerivatives
gaussianEnergyDerivatives (const Offsets& d, const LocalFrame& frame, double t)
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

/** \brief energyDerivatives for any theta(s), s = |d - t n|^2: with ds/da = -2t and ds/dt = -2u,
 * w_a = -2t w', w_t = -2u w', w_aa = 4t^2 w'', w_at = 4tu w'' - 2w', w_tt = 4u^2 w'' + 2w', and
 * f = u^2 w gives f_a = 2u w + u^2 w_a, f_aa = 2w + 4u w_a + u^2 w_aa,
 * f_at = -2w + 2u (w_t - w_a) + u^2 w_at, f_t = -2u w + u^2 w_t, f_tt = 2w - 4u w_t + u^2 w_tt.
 * For the compact kernel; the Gaussian keeps its own closed form (format-1 streams, bit for bit). */
EnergyDerivatives
compactEnergyDerivatives (const Offsets& d, const LocalFrame& frame, double t)
{
  EnergyDerivatives out;
  for (const auto& o : d)
  {
    const double a = frame.n.dot (o.d);
    const KernelValue k = compactWeightDerivatives (squaredDistanceToFoot (o, a, t));
    if (k.w == 0.0 && k.dw == 0.0)
      continue; // outside the support: no term
    const double x = frame.e1.dot (o.d);
    const double y = frame.e2.dot (o.d);
    const double u = a - t;
    const double u2 = u * u;
    const double w_a = -2.0 * t * k.dw;
    const double w_t = -2.0 * u * k.dw;
    const double w_aa = 4.0 * t * t * k.ddw;
    const double w_at = 4.0 * t * u * k.ddw - 2.0 * k.dw;
    const double w_tt = 4.0 * u2 * k.ddw + 2.0 * k.dw;
    out.e += u2 * k.w;
    const double f_a = 2.0 * u * k.w + u2 * w_a;
    const double f_aa = 2.0 * k.w + 4.0 * u * w_a + u2 * w_aa;
    const double f_at = -2.0 * k.w + 2.0 * u * (w_t - w_a) + u2 * w_at;
    out.grad[0] += f_a * x;
    out.grad[1] += f_a * y;
    out.grad[2] += -2.0 * u * k.w + u2 * w_t;
    out.radial += f_a * a;
    out.h11 += f_aa * x * x;
    out.h12 += f_aa * x * y;
    out.h22 += f_aa * y * y;
    out.h1t += f_at * x;
    out.h2t += f_at * y;
    out.htt += 2.0 * k.w - 4.0 * u * w_t + u2 * w_tt;
  }
  return out;
}

EnergyDerivatives
energyDerivatives (const Offsets& d, const LocalFrame& frame, double t, WeightKernel kernel)
{
  return kernel == WeightKernel::Compact ? compactEnergyDerivatives (d, frame, t) : gaussianEnergyDerivatives (d, frame, t);
}

/** \brief Weighted covariance of the offsets about their weighted centroid, weights about r.
 * Returns the weight sum (0 when every weight underflowed). */
double
weightedCovariance (const Offsets& d, WeightKernel kernel, Eigen::Matrix3d& covariance, Eigen::Vector3d& centroid)
{
  double weight_sum = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero ();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero ();
  for (const auto& o : d)
  {
    const Eigen::Vector3d& x = o.d;
    const double w = kernelWeight (kernel, o.s);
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

/** \brief Fixed sign for a normal without a hint: its largest-magnitude component is positive. */
Eigen::Vector3d
canonicalSign (const Eigen::Vector3d& n)
{
  Eigen::Index largest = 0;
  n.cwiseAbs ().maxCoeff (&largest);
  return n[largest] < 0.0 ? Eigen::Vector3d (-n) : n;
}

/** \brief The Newton step on the unit sphere x R: tangent coordinates (v1, v2) of the normal in the
 * frame's (e1, e2) and the offset change dt. Where the Hessian is not positive definite, a bounded
 * steepest-descent step instead. */
Eigen::Vector3d
newtonStep (const EnergyDerivatives& de)
{
  // Second-order model of E(normalize(n + v1 e1 + v2 e2), t + dt): the Euclidean Hessian in the
  // tangent plane minus <n, grad> for the sphere's curvature.
  Eigen::Matrix3d hessian;
  hessian << de.h11 - de.radial, de.h12, de.h1t, //
      de.h12, de.h22 - de.radial, de.h2t,        //
      de.h1t, de.h2t, de.htt;
  Eigen::LLT<Eigen::Matrix3d> llt (hessian);
  Eigen::Vector3d step;
  if (llt.info () == Eigen::Success)
    step = llt.solve (-de.grad);
  else
  {
    // Indefinite: shift the spectrum just past positive (a Levenberg-Marquardt step), which keeps
    // the curvature the model has instead of a bare gradient step.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver (hessian);
    const Eigen::Vector3d lambda = solver.eigenvalues ();
    const double shift = -lambda[0] + 1e-3 * std::max (1.0, lambda.cwiseAbs ().maxCoeff ());
    const Eigen::Vector3d inverse = (lambda.array () + shift).inverse ().matrix ();
    step = -(solver.eigenvectors () * (inverse.asDiagonal () * (solver.eigenvectors ().transpose () * de.grad)));
    if (!step.allFinite ())
    {
      const double norm = de.grad.norm ();
      step = norm > 0.0 ? Eigen::Vector3d (-0.25 * de.grad / norm) : Eigen::Vector3d::Zero ();
    }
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
planeEnergy (const Eigen::Vector3d& r, const Neighbourhood& neighbours, const Eigen::Vector3d& n, double t, double h,
             WeightKernel kernel)
{
  return energyScaled (scaledOffsets (r, neighbours, h), n, t / h, kernel);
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
  const Offsets& d = scaledOffsets (r, neighbours, params.h);
  const bool has_hint = orientation_hint.squaredNorm () > 0.0 && orientation_hint.allFinite ();
  const bool warm = params.max_rounds > 0 && initial_normal.squaredNorm () > 0.0 && initial_normal.allFinite ();

  // Start: n from the weighted covariance about the weighted centroid (weights about r), or the
  // given normal. The covariance also tells degenerate neighbourhoods and gives PCL's surface variation.
  Eigen::Matrix3d covariance;
  Eigen::Vector3d centroid, n;
  double surface_variation = 0.0;
  if (!(weightedCovariance (d, params.kernel, covariance, centroid) > 0.0) || !smallestEigenvector (covariance, n, surface_variation))
    return plane;
  if (warm)
    n = initial_normal.normalized ();
  else if (!has_hint)
    n = canonicalSign (n);
  if (has_hint && n.dot (orientation_hint) < 0.0)
    n = -n;

  // t starts at the foot of r on the plane through the weighted centroid: the linear plane, which
  // is also the whole answer when params.max_rounds is 0.
  double t = std::clamp (n.dot (centroid), -1.0, 1.0);
  if (params.max_rounds == 0)
  {
    plane.status = PlaneStatus::Converged;
    if (energy_trace)
      energy_trace->push_back (energyScaled (d, n, t, params.kernel));
  }
  else
  {
    // Newton's method on (n, t) jointly, n on the unit sphere, with step halving: each accepted
    // step lowers Eq. (1), so the energy never increases from one round to the next.
    LocalFrame basis = makeLocalFrame (n);
    EnergyDerivatives at = energyDerivatives (d, basis, t, params.kernel);
    if (energy_trace)
      energy_trace->push_back (at.e);
    plane.status = PlaneStatus::NotConverged;
    for (int round = 1; round <= params.max_rounds; ++round)
    {
      Eigen::Vector3d step = newtonStep (at);
      bool converged = step.head<2> ().norm () < params.normal_tolerance && std::abs (step[2]) < params.t_tolerance;
      if (!converged)
      {
        bool improved = false;
        for (int halving = 0; halving <= max_halvings && !improved; ++halving, step *= 0.5)
        {
          const Eigen::Vector3d n_new = (n + step[0] * basis.e1 + step[1] * basis.e2).normalized ();
          const double t_new = std::clamp (t + step[2], -1.0, 1.0);
          const LocalFrame basis_new = makeLocalFrame (n_new);
          const EnergyDerivatives candidate = energyDerivatives (d, basis_new, t_new, params.kernel);
          if (candidate.e <= at.e)
          {
            improved = true;
            converged = step.head<2> ().norm () < params.normal_tolerance && std::abs (t_new - t) < params.t_tolerance;
            n = n_new;
            t = t_new;
            basis = basis_new;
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
    plane.energy = at.e;
  }

  plane.t = t * params.h;
  plane.q = r + plane.t * n;
  plane.frame = makeLocalFrame (n);
  if (params.max_rounds == 0)
    plane.energy = energyScaled (d, n, t, params.kernel);
  plane.surface_variation = surface_variation;
  return plane;
}

} // namespace mls
} // namespace pcl_ppss
