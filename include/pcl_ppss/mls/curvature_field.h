// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file curvature_field.h
 * \brief Which curvature a PCL \c curvature field carries, and its value from a projection.
 */
#pragma once

#include <pcl_ppss/mls/mls_projection.h>

namespace pcl_ppss {

/** \brief What the PCL \c curvature field of an output carries. */
enum class CurvatureField
{
  SurfaceVariation, ///< lambda0 / (lambda0 + lambda1 + lambda2) about q, as PCL's own estimators
  MeanCurvature,    ///< (k1 + k2) / 2 from the polynomial, signed against the output normal
  GaussianCurvature ///< k1 k2 from the polynomial
};

namespace mls {

/** \brief The value of \a field for a projection. */
inline double
curvatureOf (const MLSResult& result, CurvatureField field)
{
  switch (field)
  {
  case CurvatureField::MeanCurvature:
    return result.geometry.meanCurvature ();
  case CurvatureField::GaussianCurvature:
    return result.geometry.gaussianCurvature ();
  case CurvatureField::SurfaceVariation:
  default:
    return result.plane.surface_variation;
  }
}

} // namespace mls
} // namespace pcl_ppss
