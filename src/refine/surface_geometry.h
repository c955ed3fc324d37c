// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file surface_geometry.h
 * \brief (internal) The final pass of every refinement stage: each point projected once onto the
 * MLS surface of all points for its normal and curvature (positions unchanged).
 */
#pragma once

#include <pcl_ppss/mls/curvature_field.h>
#include <pcl_ppss/mls/mls_parameters.h>
#include <pcl_ppss/refine/hierarchy.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <functional>
#include <vector>

namespace pcl_ppss {
namespace refine {
namespace detail {

/** \brief Normals and curvatures of S_{points} at every point, of width params.h, or with \a widths
 * non-empty, widths[k] for the points [offsets[k], offsets[k + 1]) (offsets: one more entry than
 * widths, covering all points); a point whose projection fails keeps its \a orientation as normal
 * and gets curvature 0 (counted in \a failures).
 * \return false when \a report (fraction done) returns false */
bool computeSurfaceGeometry (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& points,
                             const std::vector<Eigen::Vector3f>& orientation, const mls::MLSParameters& params,
                             const std::vector<double>& widths, const std::vector<std::size_t>& offsets,
                             CurvatureField field, int threads, const std::function<bool (double)>& report,
                             std::vector<Eigen::Vector3f>& normals, std::vector<float>& curvatures,
                             std::size_t& failures);

/** \brief computeSurfaceGeometry over \a hierarchy's points, oriented by its normals, with one width per
 * level (\a widths empty: params.h for all); sets its normals, curvatures and final_projection_failures.
 * \return false (the hierarchy cleared) when \a report returns false */
bool computeHierarchyGeometry (Hierarchy& hierarchy, const mls::MLSParameters& params,
                               const std::vector<double>& widths, CurvatureField field, int threads,
                               const std::function<bool (double)>& report);

} // namespace detail
} // namespace refine
} // namespace pcl_ppss
