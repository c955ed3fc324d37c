// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/mls/differential_geometry.h>

#include <Eigen/Eigenvalues>

#include <cmath>

pcl_ppss::mls::SurfaceGeometry
pcl_ppss::mls::computeSurfaceGeometry (const LocalFrame& frame, const LocalPolynomial& polynomial)
{
  SurfaceGeometry geometry;
  const Eigen::Vector2d gradient = polynomial.gradientAtOrigin ();
  const Eigen::Matrix2d hessian = polynomial.hessianAtOrigin ();
  const double gx = gradient.x ();
  const double gy = gradient.y ();

  // Graph X(x, y) = x e1 + y e2 + g(x, y) n: tangents X_x, X_y and normal N = (n - g_x e1 - g_y e2) / W.
  const Eigen::Vector3d tangent_x = frame.e1 + gx * frame.n;
  const Eigen::Vector3d tangent_y = frame.e2 + gy * frame.n;
  const double w = std::sqrt (1.0 + gx * gx + gy * gy);
  geometry.normal = (frame.n - gx * frame.e1 - gy * frame.e2) / w;

  // First fundamental form I and second II = hessian / W (II_ij = <X_ij, N>, X_ij = g_ij n).
  Eigen::Matrix2d first;
  first << 1.0 + gx * gx, gx * gy, gx * gy, 1.0 + gy * gy;
  const Eigen::Matrix2d second = hessian / w;

  // Principal curvatures: II v = kappa I v (kappa > 0 bends towards N); this API reports -kappa.
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix2d> solver (second, first);
  const Eigen::Vector2d kappa = solver.eigenvalues (); // ascending
  const Eigen::Matrix2d directions = solver.eigenvectors ();
  geometry.k1 = -kappa[0];
  geometry.k2 = -kappa[1];
  geometry.direction1 = (directions (0, 0) * tangent_x + directions (1, 0) * tangent_y).normalized ();
  geometry.direction2 = (directions (0, 1) * tangent_x + directions (1, 1) * tangent_y).normalized ();
  return geometry;
}
