// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file hierarchy.h
 * \brief A progressive point set P_0, P_1, ... P_L stored as one cloud ordered by level (Sec. 4),
 * and the hook through which each inserted point's displacement passes before it is placed.
 */
#pragma once

#include <pcl_ppss/pcl_ppss_export.h>
#include <pcl_ppss/refine/level_schedule.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/types.h>

#include <Eigen/Core>

#include <cstddef>
#include <functional>
#include <vector>

namespace pcl_ppss {
namespace refine {

/** \brief What is known about an inserted point when its displacement is decided: everything here
 * depends only on P_i (never on the reference R), so a decoder sees the same values. */
struct InsertionContext
{
  int level = 0;          ///< i: the point joins P_{i+1}
  std::size_t index = 0;  ///< position among this level's insertions (acceptance order)
  std::size_t count = 0;  ///< candidates accepted at this level: a bound on its insertions and on index
  std::size_t parent = 0; ///< the point of P_i whose plane produced the candidate
  Eigen::Vector3d candidate = Eigen::Vector3d::Zero ();  ///< a_j, lifted onto g_P(parent)
  Eigen::Vector3d on_surface = Eigen::Vector3d::Zero (); ///< projection of a_j onto S_{P_i} (Eq. 3)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ ();    ///< n of H_P(a_j): the displacement direction
  double mean_curvature = 0.0;                           ///< of S_{P_i} at on_surface, against \c normal
};

/** \brief Called once per accepted candidate, sequentially in acceptance order, level by level, with
 * the displacement Delta = g_R(0,0) - g_P(0,0) of Eq. (4) (0 when there is no reference); returns the
 * displacement to place the point with (Eq. 6). A codec quantizes here; a decoder ignores \a delta
 * and returns the decoded value. Calls never overlap, but with several threads they may come from
 * any of the build's threads (while the others project later candidates).
 * NaN, as \a delta or as the result, means "leave this point out": \a delta is NaN where R has no
 * surface near the candidate (over a hole of R, or where S_{P_i} took a different sheet of a thin part
 * than R has: the displaced point would be farther than the reference width from every point of R, or
 * |Delta| > h_i). A codec records that choice so that its decoder makes it too. */
using DisplacementHook = std::function<double (const InsertionContext& context, double delta)>;

/** \brief What happened in one step P_i -> P_{i+1}. */
struct LevelStatistics
{
  LevelParameters parameters;                 ///< rho_i, h_i
  double reference_width = 0.0;               ///< width of the fits g_R (0 without a reference)
  std::size_t source_points = 0;              ///< |P_i|
  std::size_t source_projection_failures = 0; ///< points of P_i whose projection failed (no candidates)
  std::size_t candidates = 0;                 ///< grid points generated
  std::size_t rejected_distance = 0;          ///< criterion 1: a point of P_i or an accepted one closer than rho
  std::size_t rejected_hull = 0;              ///< criterion 2: outside the convex hull of the h-neighbourhood
  std::size_t rejected_lift = 0;              ///< lifted farther than (cutoff - 1) h from its point (runaway g)
  std::size_t rejected_density = 0;           ///< where the target spacing asks for no refinement (adaptive)
  std::size_t settled_points = 0;             ///< points of P_i not projected (BuildOptions::settled_ratio)
  std::size_t rejected_budget = 0;            ///< accepted, but beyond the point budget (BuildOptions::max_points)
  std::size_t accepted = 0;                   ///< passed both criteria (and, with a budget, kept by it)
  std::size_t projection_failures = 0;        ///< accepted, but H_P(a_j) failed: not inserted
  std::size_t rejected_reference = 0;         ///< not inserted: no surface of R there (see DisplacementHook)
  std::size_t inserted = 0;                   ///< |P_{i+1}| - |P_i|
  double mean_abs_displacement = 0.0;         ///< of the displacements placed
  double max_abs_displacement = 0.0;
  double seconds = 0.0; ///< wall time of the step
};

/** \brief The points of all levels, ordered by level: level 0 (the base set) first, then the points
 * inserted by each step in acceptance order. P_k is the prefix [0, level_offsets[k + 1]). */
struct Hierarchy
{
  pcl::PointCloud<pcl::PointXYZ> points;
  /** \brief Level k holds points [level_offsets[k], level_offsets[k + 1]); size levelCount() + 1. */
  std::vector<std::size_t> level_offsets;
  /** \brief The displacement each point was placed with (Eq. 6); 0 for the base set. */
  std::vector<double> displacements;
  /** \brief The point whose plane produced each inserted point; -1 for the base set. */
  std::vector<pcl::index_t> parents;
  /** \brief Unit normal of each point: the final surface's when computed (see BuildOptions::final_width),
   * otherwise the reference-plane normal found when the point was inserted or first refined from. */
  std::vector<Eigen::Vector3f> normals;
  /** \brief The direction each point was displaced along: n of H_{P_i}(a_j) (Eq. 6); for the base set,
   * the orientation hints it was refined with (zero where there was none). The band filter
   * moves points along these. */
  std::vector<Eigen::Vector3f> insertion_normals;
  /** \brief Curvature of the final surface at each point (empty when it was not computed). */
  std::vector<float> curvatures;
  std::vector<LevelStatistics> statistics;   ///< one entry per refinement step
  std::size_t final_projection_failures = 0; ///< points whose final projection failed (normal kept, curvature 0)

  /** \brief Number of levels including the base set (steps + 1), 0 when empty. */
  int levelCount () const { return level_offsets.empty () ? 0 : static_cast<int> (level_offsets.size ()) - 1; }
  /** \brief |P_k|: points of levels 0..k. */
  std::size_t prefixSize (int k) const { return level_offsets[static_cast<std::size_t> (k) + 1]; }
  /** \brief Level of point \a i. */
  int levelOf (std::size_t i) const;
  void clear ();
};

/** \brief Appends the levels of \a continuation, a hierarchy built with all of \a out's points as its
 * base set, to \a out: their points, displacements, parents (which index the same points) and
 * statistics; normals and curvatures become \a continuation's (its final surface covers every point). */
PCL_PPSS_EXPORT void appendContinuation (Hierarchy& out, Hierarchy&& continuation);

} // namespace refine
} // namespace pcl_ppss
