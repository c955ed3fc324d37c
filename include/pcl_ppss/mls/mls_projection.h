// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file mls_projection.h
 * \brief The MLS projection operator: Eq. (3), and the displaced projection of Eq. (6).
 */
#pragma once

#include <pcl_ppss/mls/differential_geometry.h>
#include <pcl_ppss/mls/local_polynomial.h>
#include <pcl_ppss/mls/mls_parameters.h>
#include <pcl_ppss/mls/neighbourhood.h>
#include <pcl_ppss/mls/reference_plane.h>
#include <pcl_ppss/pcl_ppss_export.h>

#include <Eigen/Core>

namespace pcl_ppss {
namespace mls {

/** \brief Overall status of a projection, worst first. */
enum class ProjectionStatus
{
  Ok,               ///< plane converged, polynomial of the requested degree
  ReducedDegree,    ///< valid; the polynomial fell back to a lower degree
  NotConverged,     ///< valid; the plane hit the round cap (the best plane found was used)
  TooFewNeighbours, ///< fewer than 3 neighbours: no projection, point left where it was
  Degenerate,       ///< neighbours coincident or collinear: no projection, point left where it was
};

/** \brief True when the projection produced a surface point. */
inline bool
isValid (ProjectionStatus s)
{
  return s == ProjectionStatus::Ok || s == ProjectionStatus::ReducedDegree || s == ProjectionStatus::NotConverged;
}

/** \brief Short lower-case name of a status, for messages. */
PCL_PPSS_EXPORT const char* toString (ProjectionStatus s);

/** \brief Everything one projection computes; a value, cheap to copy. */
struct MLSResult
{
  Eigen::Vector3d point = Eigen::Vector3d::Zero (); ///< MLS(r) = q + (g(0,0) + Delta) n  (Eq. 3, 6)
  ReferencePlane plane;                             ///< H = (n, t), q, frame (Eq. 1)
  LocalPolynomial polynomial;                       ///< g (Eq. 2)
  SurfaceGeometry geometry;                         ///< normal and curvatures at the projection
  int neighbour_count = 0;
  ProjectionStatus status = ProjectionStatus::Degenerate;

  bool valid () const { return isValid (status); }
};

/** \brief Eq. (6), MLS(r) = r + (t + g(0,0) + Delta) n, from a point \a from on r's normal line: the point
 * \a height along the reference plane's normal \a n from \a from (from + height n).
 * From q = r + t n the height is g(0,0) + Delta (projectPoint; Eq. 3 when Delta = 0); from the projection
 * MLS(r) = q + g(0,0) n of Eq. (3) it is Delta alone (a refined point placed on S_P displaced towards
 * S_R). Each caller keeps its own grouping, q + (g(0,0) + Delta) n or (q + g(0,0) n) + Delta n: streams
 * depend on the arithmetic bit for bit.
 * \param[in] from a point of r's normal line (q, or MLS(r))
 * \param[in] height the signed distance along \a n from \a from
 * \param[in] n the unit normal of r's reference plane */
inline Eigen::Vector3d
mlsPoint (const Eigen::Vector3d& from, double height, const Eigen::Vector3d& n)
{
  return from + height * n;
}

/** \brief Project \a r onto the MLS surface of \a neighbours: MLS(r) = q + (g(0,0) + displacement) n,
 * Eq. (3) with displacement 0 and Eq. (6) otherwise.
 * Invalid statuses leave \c point equal to \a r and the geometry at its defaults.
 * \param[in] r the point to project
 * \param[in] neighbours the points of P within params.searchRadius() of r
 * \param[in] params the operator's parameters (must be valid())
 * \param[in] displacement Delta of Eq. (6), in world units along the plane normal n
 * \param[in] orientation_hint a direction the normal should agree with, or zero
 * \param[in] initial_normal warm start of the plane search (see computeReferencePlane), or zero
 */
PCL_PPSS_EXPORT MLSResult projectPoint (const Eigen::Vector3d& r, const Neighbourhood& neighbours,
                                        const MLSParameters& params, double displacement = 0.0,
                                        const Eigen::Vector3d& orientation_hint = Eigen::Vector3d::Zero (),
                                        const Eigen::Vector3d& initial_normal = Eigen::Vector3d::Zero ());

} // namespace mls
} // namespace pcl_ppss
