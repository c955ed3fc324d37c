// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file reference_plane.h
 * \brief The local reference domain H = (n, t) of Eq. (1), found by Newton's method on (n, t) jointly
 * (docs/DESIGN.md 2.2).
 */
#pragma once

#include <pcl_ppss/mls/local_frame.h>
#include <pcl_ppss/mls/mls_parameters.h>
#include <pcl_ppss/mls/neighbourhood.h>
#include <pcl_ppss/pcl_ppss_export.h>

#include <Eigen/Core>

#include <vector>

namespace pcl_ppss {
namespace mls {

/** \brief What became of a reference-plane search. */
enum class PlaneStatus
{
  Converged,    ///< both the offset and the normal settled within tolerance
  NotConverged, ///< the round cap was reached; the plane is the best one found
  Degenerate,   ///< the neighbourhood does not define a plane (empty, coincident or collinear)
};

/** \brief The reference plane H of a point r: q = r + t n (Eq. 1), its frame and its energy. */
struct ReferencePlane
{
  Eigen::Vector3d q = Eigen::Vector3d::Zero (); ///< origin of the plane: q = r + t n
  double t = 0.0;                               ///< signed offset of q from r along n
  LocalFrame frame;                             ///< (e1, e2, n) from makeLocalFrame(n)
  double energy = 0.0;                          ///< value of Eq. (1) at (n, t), in units of h^2
  /** \brief lambda0 / (lambda0 + lambda1 + lambda2) of the weighted covariance of the neighbours
   * (weights about r): PCL's "surface variation", what PCL's normal estimation and MLS store in the
   * curvature field. */
  double surface_variation = 0.0;
  int rounds = 0; ///< Newton rounds done
  PlaneStatus status = PlaneStatus::Degenerate;

  const Eigen::Vector3d& normal () const { return frame.n; }
  bool valid () const { return status != PlaneStatus::Degenerate; }
};

/** \brief Eq. (1): E(n, t) = sum_i <n, p_i - r - t n>^2 exp(-|p_i - r - t n|^2 / h^2), divided by h^2
 * (so that the value is scale invariant).
 * \param[in] r query point
 * \param[in] neighbours the points p_i
 * \param[in] n unit normal
 * \param[in] t offset of the plane's origin along n
 * \param[in] h Gaussian width
 * \param[in] kernel the weight theta (the Gaussian above, or the compact one: weight_kernel.h)
 */
PCL_PPSS_EXPORT double planeEnergy (const Eigen::Vector3d& r, const Neighbourhood& neighbours, const Eigen::Vector3d& n,
                                    double t, double h, WeightKernel kernel = WeightKernel::Compact);

/** \brief The local minimum of Eq. (1) near \a r.
 *  - start: n = smallest eigenvector of the weighted covariance about the weighted centroid
 *    (weights about r), or \a initial_normal; t = <n, centroid - r>, the foot of r on the plane through
 *    the weighted centroid (the linear plane: a Newton step fewer than t = 0, docs/DESIGN.md 2.2);
 *  - rounds: one Newton step on (n, t) jointly, n kept on the unit sphere (retraction
 *    n <- normalize(n + v)), with the Hessian's spectrum shifted just past positive where it is
 *    indefinite (Levenberg-Marquardt), each step bounded and halved until it does not raise E,
 *    |t| <= h. So no round ever increases Eq. (1).
 *  - stop when a step turns n by less than normal_tolerance and moves t by less than
 *    t_tolerance * h, or when no step lowers E (a minimum to machine precision).
 * Why not alternate an eigenvector n step with q fixed and a t step: with q fixed the foot of r
 * moves tangentially when n turns, so the weights move and the eigenvector is not a descent
 * direction of Eq. (1); such steps are rejected again and again, which leaves n at its start
 * (docs/DESIGN.md 2.2).
 * The normal is oriented to agree with \a orientation_hint when given (non-zero), else with the
 * starting estimate, whose sign is fixed by making its largest-magnitude component positive.
 *
 * \param[in] r query point
 * \param[in] neighbours the points p_i (typically those within cutoff * h of r)
 * \param[in] params h, max_rounds and tolerances
 * \param[in] orientation_hint a direction n should agree with, or zero for none
 * \param[out] energy_trace if not null, receives E after the start and after every round
 * \param[in] initial_normal if non-zero, the start normal instead of the covariance's (a warm start
 * from a nearby plane, e.g. the previous projection's); ignored when params.max_rounds is 0
 */
PCL_PPSS_EXPORT ReferencePlane computeReferencePlane (
  const Eigen::Vector3d& r, const Neighbourhood& neighbours, const MLSParameters& params,
  const Eigen::Vector3d& orientation_hint = Eigen::Vector3d::Zero (), std::vector<double>* energy_trace = nullptr,
  const Eigen::Vector3d& initial_normal = Eigen::Vector3d::Zero ());

} // namespace mls
} // namespace pcl_ppss
