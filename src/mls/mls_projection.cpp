// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/mls/mls_projection.h>

const char*
pcl_ppss::mls::toString (ProjectionStatus s)
{
  switch (s)
  {
  case ProjectionStatus::Ok:
    return "ok";
  case ProjectionStatus::ReducedDegree:
    return "reduced degree";
  case ProjectionStatus::NotConverged:
    return "not converged";
  case ProjectionStatus::TooFewNeighbours:
    return "too few neighbours";
  case ProjectionStatus::Degenerate:
    return "degenerate";
  }
  return "unknown";
}

pcl_ppss::mls::MLSResult
pcl_ppss::mls::projectPoint (const Eigen::Vector3d& r, const Neighbourhood& neighbours, const MLSParameters& params,
                             double displacement, const Eigen::Vector3d& orientation_hint,
                             const Eigen::Vector3d& initial_normal)
{
  MLSResult result;
  result.point = r;
  result.neighbour_count = static_cast<int> (neighbours.size ());
  if (!params.valid () || !r.allFinite () || !std::isfinite (displacement))
    return result; // Degenerate
  if (neighbours.size () < 3)
  {
    result.status = ProjectionStatus::TooFewNeighbours;
    return result;
  }
  result.plane = computeReferencePlane (r, neighbours, params, orientation_hint, nullptr, initial_normal); // Eq. (1)
  if (!result.plane.valid ())
    return result;                                                                 // Degenerate
  const PolynomialFit fit = fitLocalPolynomial (result.plane, neighbours, params); // Eq. (2)
  if (fit.status == FitStatus::NoNeighbours)
    return result;
  result.polynomial = fit.polynomial;
  // Eq. (3) and (6): MLS(r) = q + (g(0,0) + Delta) n.
  result.point = mlsPoint (result.plane.q, result.polynomial.heightAtOrigin () + displacement, result.plane.normal ());
  result.geometry = computeSurfaceGeometry (result.plane.frame, result.polynomial);
  if (result.plane.status == PlaneStatus::NotConverged)
    result.status = ProjectionStatus::NotConverged;
  else if (fit.status == FitStatus::ReducedDegree)
    result.status = ProjectionStatus::ReducedDegree;
  else
    result.status = ProjectionStatus::Ok;
  return result;
}
