// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file local_polynomial.h
 * \brief The weighted least-squares bivariate polynomial g over a reference plane (Eq. 2).
 */
#pragma once

#include <pcl_ppss/mls/mls_parameters.h>
#include <pcl_ppss/mls/neighbourhood.h>
#include <pcl_ppss/mls/reference_plane.h>
#include <pcl_ppss/pcl_ppss_export.h>

#include <Eigen/Core>

namespace pcl_ppss {
namespace mls {

/** \brief A bivariate polynomial of degree 0..4 in the frame of a reference plane, in coordinates
 * scaled by 1/h: g(x, y) = sum c_k x^i y^j over the monomials ordered
 * 1, x, y, x^2, xy, y^2, x^3, x^2y, xy^2, y^3, x^4, ...  (degree by degree, falling powers of x).
 */
struct LocalPolynomial
{
  static constexpr int max_degree = 4;
  static constexpr int max_coefficients = 15;

  int degree = 0; ///< degree actually fitted (after fallbacks)
  Eigen::Matrix<double, max_coefficients, 1> coefficients = Eigen::Matrix<double, max_coefficients, 1>::Zero ();
  double scale = 1.0; ///< h: world length = scale * local length

  /** \brief g(x, y) in scaled units. */
  PCL_PPSS_EXPORT double evaluate (double x, double y) const;
  /** \brief g(0,0) in world units (the height of the projection above q, Eq. 3). */
  double heightAtOrigin () const { return scale * coefficients[0]; }
  /** \brief First derivatives (g_x, g_y) at the origin (dimensionless slopes). */
  Eigen::Vector2d gradientAtOrigin () const { return {coefficients[1], coefficients[2]}; }
  /** \brief Second derivatives [g_xx g_xy; g_xy g_yy] at the origin, in 1/world-length units. */
  Eigen::Matrix2d hessianAtOrigin () const;
};

/** \brief Outcome of a polynomial fit. */
enum class FitStatus
{
  Ok,            ///< fitted with the requested degree
  ReducedDegree, ///< too few neighbours or an ill-conditioned system: a lower degree was fitted
  NoNeighbours,  ///< nothing to fit: the polynomial is zero
};

/** \brief Result of fitLocalPolynomial. */
struct PolynomialFit
{
  LocalPolynomial polynomial;
  FitStatus status = FitStatus::NoNeighbours;
};

/** \brief Eq. (2): minimize sum_i (g(x_i, y_i) - f_i)^2 theta(|p_i - q|) over polynomials of degree
 * params.order, with (x_i, y_i, f_i) = frame coordinates of (p_i - q) / h.
 * Solved by LDLT on the normal equations, by column-pivoting QR when those are ill-conditioned;
 * falls back to a lower degree when there are fewer than (m+1)(m+2)/2 + 2 neighbours or the system
 * is rank-deficient, down to a constant (m = 0).
 * \param[in] plane the reference plane (q and frame)
 * \param[in] neighbours the points to fit (any point set: P or R, on the same plane)
 * \param[in] params h and order
 */
PCL_PPSS_EXPORT PolynomialFit fitLocalPolynomial (const ReferencePlane& plane, const Neighbourhood& neighbours,
                                                  const MLSParameters& params);

} // namespace mls
} // namespace pcl_ppss
