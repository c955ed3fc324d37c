// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file differential_geometry.h
 * \brief Normal and curvatures of the MLS surface, analytically from the polynomial g (Sec. 3).
 */
#pragma once

#include <pcl_ppss/mls/local_frame.h>
#include <pcl_ppss/mls/local_polynomial.h>
#include <pcl_ppss/pcl_ppss_export.h>

#include <Eigen/Core>

namespace pcl_ppss {
namespace mls {

/** \brief Differential geometry of the graph z = g(x, y) over a frame, at (0, 0).
 *
 * Sign convention: curvatures are measured against \c normal, positive where the surface bends
 * away from it (a sphere with outward normals has k1 = k2 = +1/R; the same sphere seen with inward
 * normals has -1/R). k1 >= k2.
 */
struct SurfaceGeometry
{
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ ();     ///< unit surface normal, same side as the frame's n
  double k1 = 0.0;                                        ///< maximum principal curvature
  double k2 = 0.0;                                        ///< minimum principal curvature
  Eigen::Vector3d direction1 = Eigen::Vector3d::UnitX (); ///< unit principal direction of k1
  Eigen::Vector3d direction2 = Eigen::Vector3d::UnitY (); ///< unit principal direction of k2
  double meanCurvature () const { return 0.5 * (k1 + k2); }
  double gaussianCurvature () const { return k1 * k2; }
};

/** \brief From the first and second fundamental forms of z = g(x, y) at the origin.
 * \param[in] frame the frame the polynomial lives in
 * \param[in] polynomial g (scaled coordinates, with its scale h)
 */
PCL_PPSS_EXPORT SurfaceGeometry computeSurfaceGeometry (const LocalFrame& frame, const LocalPolynomial& polynomial);

} // namespace mls
} // namespace pcl_ppss
