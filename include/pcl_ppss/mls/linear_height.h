// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file linear_height.h
 * \brief The height of a point set's piecewise-linear interpolant above a reference plane: the limit
 * of a fit that no longer smooths (the finest rung of the codec's rate-distortion ladder, where the
 * levels are displaced to R's own points rather than to R's MLS surface).
 */
#pragma once

#include <pcl_ppss/mls/local_frame.h>
#include <pcl_ppss/mls/neighbourhood.h>
#include <pcl_ppss/pcl_ppss_export.h>

#include <Eigen/Core>

#include <optional>

namespace pcl_ppss {
namespace mls {

/** \brief The triangles interpolatedHeight chooses among: those of the nearest this many points. */
constexpr int linear_height_points = 8;

/** \brief The height above \a origin along \a frame.n of the triangle of \a points that covers the
 * origin in the plane (\a frame.e1, \a frame.e2) through \a origin: among the triangles of the
 * linear_height_points points nearest to the origin in that plane whose projection holds it, the one
 * with the shortest longest edge (a local stand-in for a Delaunay triangle), interpolated
 * barycentrically. Pure; the same for any order of \a points with distinct plane distances.
 * \return the height, or nothing when no such triangle exists (fewer than 3 points, or the origin
 *         outside all of them: at a border) */
PCL_PPSS_EXPORT std::optional<double> interpolatedHeight (const Eigen::Vector3d& origin, const LocalFrame& frame,
                                                          const Neighbourhood& points);

} // namespace mls
} // namespace pcl_ppss
