// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file target_spacing.h
 * \brief Adaptive refinement (Sec. 1: "densities varying with respect to the viewing parameters or the
 * local geometric behaviour"): a function giving the point spacing wanted at each place of the surface.
 */
#pragma once

#include <pcl_ppss/pcl_ppss_export.h>

#include <Eigen/Core>

#include <cmath>
#include <functional>

namespace pcl_ppss {
namespace refine {

/** \brief What a target-spacing function is asked about: one candidate of a refinement step. */
struct SpacingQuery
{
  Eigen::Vector3d position = Eigen::Vector3d::Zero (); ///< the candidate a_j
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ ();  ///< n of the plane of the point that produced it
  double mean_curvature = 0.0;                         ///< of S_{P_i} at that point (1 / length)
  int level = 0;                                       ///< i: the candidate would join P_{i+1}
};

/** \brief The point spacing wanted at a place (length units; +infinity: no refinement there). A step
 * with interval rho inserts a candidate where the target is below rho 2^u, u in [0, 1) a hash of the
 * candidate's position (refinesAt): below rho every candidate goes in, above 2 rho none, and in between
 * a share that falls from 1 to 0 as log2(target / rho) rises, so the density ramps from one level to
 * the next instead of stepping (no seam where a level ends). Called from several threads at once: it
 * must be a pure function of its argument.
 * Grading: where the target changes by |grad| per unit of distance, the ramp from a level of spacing s
 * to the next is about s / |grad| wide, 1 / |grad| of its own spacings. viewDistanceSpacing (|grad| =
 * angle, a few thousandths: ramps of hundreds of spacings) and boxSpacing (|grad| = grade, 0.1 by
 * default: ramps of 10 spacings) change density gradually; a target that jumps (boxSpacing with grade
 * 0, curvatureSpacing at a crease) puts regions several levels apart next to each other: a seam. */
using TargetSpacing = std::function<double (const SpacingQuery& query)>;

/** \brief View-dependent level of detail: spacing = \a angle x distance to \a eye, so that points are
 * about \a angle apart as seen from \a eye (e.g. one pixel: field of view / image height, in radians);
 * never below \a min_spacing. */
PCL_PPSS_EXPORT TargetSpacing viewDistanceSpacing (const Eigen::Vector3d& eye, double angle, double min_spacing = 0.0);

/** \brief Detail where the surface bends: spacing = \a flat_spacing / (1 + |H| x \a curvature_scale),
 * H the mean curvature (\a curvature_scale a length: 1 / the curvature that halves the spacing). */
PCL_PPSS_EXPORT TargetSpacing curvatureSpacing (double flat_spacing, double curvature_scale);

/** \brief A region of interest: \a inside_spacing within the box [\a min, \a max], growing by
 * \a grade per unit of distance outside it (graded: see TargetSpacing); \a grade <= 0: +infinity
 * outside, nothing there is refined, and the box's faces are a seam. */
PCL_PPSS_EXPORT TargetSpacing boxSpacing (const Eigen::Vector3d& min, const Eigen::Vector3d& max, double inside_spacing,
                                          double grade = 0.1);

/** \brief The u of TargetSpacing for a candidate at \a position of a step with interval \a rho: a hash
 * of the position on a grid of rho / 8, uniform in [0, 1), the same on every run and thread. */
PCL_PPSS_EXPORT double candidateDither (const Eigen::Vector3d& position, double rho);

/** \brief True when a step of interval \a rho inserts a candidate of target spacing \a target and
 * dither \a u (candidateDither). */
inline bool
refinesAt (double target, double rho, double u)
{
  return target < rho * std::exp2 (u);
}

/** \brief With thinning after packing (BuildOptions::thin_after_packing): the share of a packed step's
 * candidates kept where the target spacing is \a target. A full step of interval rho has about 4x the
 * points of the step before (spacing 2 rho), so keeping a share f gives (1 + 3 f) x; f = ((2 rho / t)^2
 * - 1) / 3 makes that (2 rho / t)^2, the density of spacing t (t <= rho: all, t >= 2 rho: none). */
inline double
densityKeepFraction (double target, double rho)
{
  const double ratio = 2.0 * rho / target;
  return (ratio * ratio - 1.0) / 3.0;
}

} // namespace refine
} // namespace pcl_ppss
