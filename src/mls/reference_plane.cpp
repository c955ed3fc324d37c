// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/mls/weight_kernel.h>
#include <pcl_ppss/mls/reference_plane.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <type_traits>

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

/** \brief The compact kernel's neighbours relative to r, scaled by 1/h, as columns (x, y, z, |d|^2),
 * padded to an even count with terms of weight 0, for sums over two lanes. */
struct OffsetColumns
{
  std::vector<double> x, y, z, s;
  std::size_t size () const { return s.size (); }
};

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

/** \brief Two neighbours at once: each lane sums every other neighbour, the lanes add at the end, so the
 * order of every sum is fixed by the neighbourhood alone. */
using Lanes = Eigen::Array2d;

inline Lanes
lanesAt (const std::vector<double>& v, std::size_t i)
{
  return Eigen::Map<const Lanes> (v.data () + i);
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
