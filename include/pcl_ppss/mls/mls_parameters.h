// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file mls_parameters.h
 * \brief Parameters of the MLS projection operator (Fleishman et al. 2003, Sec. 3).
 */
#pragma once

#include <pcl_ppss/mls/weight_kernel.h>

#include <cmath>

namespace pcl_ppss {
namespace mls {

/** \brief Parameters of the MLS projection operator, in one place, with working defaults.
 *
 * The only parameter without a default is the Gaussian width \c h: it is the anticipated spacing
 * of the surface's features and belongs to the data (the shells derive a default from the mean point
 * spacing, estimatePointSpacing in point_spacing.h: MLSSmoothing takes twice it).
 */
struct MLSParameters
{
  /** \brief Gaussian width h of the weights theta(d) = exp(-d^2 / h^2) (Eq. 1, 2). */
  double h = 0.0;
  /** \brief The weight theta (weight_kernel.h). The compact kernel has its own support, sqrt(6) h,
   * and ignores \c cutoff. */
  WeightKernel kernel = WeightKernel::Compact;
  /** \brief Gaussian kernel only: neighbours are the points within cutoff * h (theta(3h) = 1.2e-4). */
  double cutoff = 3.0;
  /** \brief Degree m of the local polynomial g of Eq. (2), 1..4. */
  int order = 2;
  /** \brief Cap on the Newton rounds of the reference plane of Eq. (1). 0 keeps the starting
   * plane (weighted PCA about the weighted centroid, q = foot of r on it): a linear shortcut. */
  int max_rounds = 16;
  /** \brief The plane has converged when the offset t moved less than t_tolerance * h ... */
  double t_tolerance = 1e-7;
  /** \brief ... and the normal turned by less than this many radians in one round. */
  double normal_tolerance = 1e-7;

  /** \brief Settling steps of MLSSurface::project. One step of Eq. (3) from a point r lands within about
   * 1e-3 |MLS(r) - r| of the surface (the plane of MLS(r) is not exactly the plane of r;
   * docs/DESIGN.md 2.7), so the surface's fixed points are reached by projecting the result once more. A step is taken while the
   * last one moved the point by more than settle_tolerance * h, at most max_settle_steps times.
   * The default 0 is the single step of the paper (and what the refiner and the codec use); 1 makes
   * MLSSurface::project idempotent to ~1e-11 h (its cost: docs/DESIGN.md 2.7). */
  int max_settle_steps = 0;
  double settle_tolerance = 1e-3;

  /** \brief Search radius that gathers a neighbourhood: the kernel's support, sqrt(6) h, or cutoff * h
   * for the Gaussian. */
  double searchRadius () const { return (kernel == WeightKernel::Compact ? compact_support : cutoff) * h; }

  /** \brief Number of coefficients of a bivariate polynomial of degree \a m: (m+1)(m+2)/2. */
  static constexpr int coefficientCount (int m) { return (m + 1) * (m + 2) / 2; }

  /** \brief Fewest neighbours a fit of degree \a m accepts: (m+1)(m+2)/2 + 2 (docs/DESIGN.md 2.3). */
  static constexpr int minimumNeighbours (int m) { return coefficientCount (m) + 2; }

  /** \brief True when every field is in its allowed range. */
  bool valid () const
  {
    return std::isfinite (h) && h > 0.0 && std::isfinite (cutoff) && cutoff > 0.0 && order >= 1 && order <= 4 &&
           max_rounds >= 0 && t_tolerance > 0.0 && normal_tolerance > 0.0 && max_settle_steps >= 0 &&
           settle_tolerance >= 0.0;
  }
};

} // namespace mls
} // namespace pcl_ppss
