// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file reference_plane.cpp
 * \brief The reference plane of Eq. (1): the neighbours scaled by 1/h in the kernel's layout, then
 * Newton's method on (n, t) jointly from the starting plane, each step halved until it does not raise
 * the energy (computeReferencePlane, planeEnergy).
 */
#include <pcl_ppss/mls/detail/reference_plane_terms.h>
#include <pcl_ppss/mls/reference_plane.h>
#include <pcl_ppss/mls/weight_kernel.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace pcl_ppss {
namespace mls {

using detail::EnergyDerivatives;
using detail::energyDerivatives;
using detail::energyScaled;
using detail::OffsetColumns;
using detail::Offsets;
using detail::startPlane;

namespace {

constexpr int max_halvings = 30;
constexpr double max_turn = 0.5;  // radians per step
constexpr double max_shift = 0.5; // h per step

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

const OffsetColumns&
scaledColumns (const Eigen::Vector3d& r, const Neighbourhood& neighbours, double h)
{
  thread_local OffsetColumns c;
  const std::size_t n = neighbours.size (), padded = n + (n & 1);
  c.x.resize (padded);
  c.y.resize (padded);
  c.z.resize (padded);
  c.s.resize (padded);
  const double inv_h = 1.0 / h;
  for (std::size_t i = 0; i < n; ++i)
  {
    const Eigen::Vector3d d = (neighbours.positions[i] - r) * inv_h;
    c.x[i] = d.x ();
    c.y[i] = d.y ();
    c.z[i] = d.z ();
    c.s[i] = d.x () * d.x () + d.y () * d.y () + d.z () * d.z ();
  }
  if (padded > n)
  {
    c.x[n] = c.y[n] = c.z[n] = 0.0;
    c.s[n] = 2.0 * compact_support2; // outside the support (also at any foot: |t| <= 1): weight 0
  }
  return c;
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
    de.h12, de.h22 - de.radial, de.h2t,          //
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

/** \brief Newton's method on (n, t) jointly, n on the unit sphere, with step halving: each accepted
 * step lowers Eq. (1), so the energy never increases from one round to the next. */
template <typename Columns>
void
newtonRounds (const Columns& d, const MLSParameters& params, Eigen::Vector3d& n, double& t, ReferencePlane& plane,
              std::vector<double>* energy_trace)
{
  LocalFrame basis = makeLocalFrame (n);
  EnergyDerivatives at = energyDerivatives (d, basis, t);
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
        const EnergyDerivatives candidate = energyDerivatives (d, basis_new, t_new);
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

/** \brief computeReferencePlane over offsets of either layout (the kernel's). */
template <typename Columns>
ReferencePlane
referencePlaneOf (const Columns& d, const Eigen::Vector3d& r, const MLSParameters& params,
                  const Eigen::Vector3d& orientation_hint, std::vector<double>* energy_trace,
                  const Eigen::Vector3d& initial_normal)
{
  ReferencePlane plane;
  plane.q = r;
  Eigen::Vector3d n;
  double t = 0.0, surface_variation = 0.0;
  if (!startPlane (d, params, orientation_hint, initial_normal, n, t, surface_variation))
    return plane; // Degenerate
  if (params.max_rounds == 0)
  {
    // The linear plane is the whole answer.
    plane.status = PlaneStatus::Converged;
    plane.energy = energyScaled (d, n, t);
    if (energy_trace)
      energy_trace->push_back (plane.energy);
  }
  else
    newtonRounds (d, params, n, t, plane, energy_trace);
  plane.t = t * params.h;
  plane.q = r + plane.t * n;
  plane.frame = makeLocalFrame (n);
  plane.surface_variation = surface_variation;
  return plane;
}

} // namespace

double
planeEnergy (const Eigen::Vector3d& r, const Neighbourhood& neighbours, const Eigen::Vector3d& n, double t, double h,
             WeightKernel kernel)
{
  if (kernel == WeightKernel::Compact)
    return energyScaled (scaledColumns (r, neighbours, h), n, t / h);
  return energyScaled (scaledOffsets (r, neighbours, h), n, t / h);
}

ReferencePlane
computeReferencePlane (const Eigen::Vector3d& r, const Neighbourhood& neighbours, const MLSParameters& params,
                       const Eigen::Vector3d& orientation_hint, std::vector<double>* energy_trace,
                       const Eigen::Vector3d& initial_normal)
{
  if (energy_trace)
    energy_trace->clear ();
  if (neighbours.size () < 3 || !(params.h > 0.0))
  {
    ReferencePlane plane;
    plane.q = r;
    return plane; // Degenerate
  }
  if (params.kernel == WeightKernel::Compact)
    return referencePlaneOf (scaledColumns (r, neighbours, params.h), r, params, orientation_hint, energy_trace,
                             initial_normal);
  return referencePlaneOf (scaledOffsets (r, neighbours, params.h), r, params, orientation_hint, energy_trace,
                           initial_normal);
}

} // namespace mls
} // namespace pcl_ppss
