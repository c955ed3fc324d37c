// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file convex_hull.h
 * \brief The boundary criterion of the refinement operator (Sec. 4.1, criterion 2): is a candidate
 * inside the 2-D convex hull of its neighbours' projections?
 * Internal to the refinement, not API: not installed.
 */
#pragma once

#include <pcl_ppss/pcl_ppss_export.h>

#include <Eigen/Core>

#include <vector>

namespace pcl_ppss {
namespace refine {
namespace detail {

/** \brief True when \a point lies strictly inside the convex hull of \a points (2-D).
 *
 * The point is outside or on the boundary exactly when a line through it leaves every point on one
 * closed side; such a line can always be turned until it passes through one of the points, so it is
 * enough to try the lines from \a point through each point: O(n^2) multiplications and additions, no
 * trigonometry, the same answer on every machine. Points equal to \a point are ignored; fewer than
 * three distinct directions are never "inside".
 * \param[in] point the candidate's plane coordinates
 * \param[in] points the neighbours' plane coordinates
 */
PCL_PPSS_EXPORT bool insideConvexHull (const Eigen::Vector2d& point, const std::vector<Eigen::Vector2d>& points);

} // namespace detail
} // namespace refine
} // namespace pcl_ppss
