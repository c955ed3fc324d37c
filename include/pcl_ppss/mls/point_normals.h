// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file point_normals.h
 * \brief Normals of a point set from its own neighbourhoods (the plane of least squares through the
 * points within a radius): for points that are not on an MLS surface of their own, such as a format-7
 * stream's decoded points.
 */
#pragma once

#include <pcl_ppss/mls/cell_grid.h>
#include <pcl_ppss/pcl_ppss_export.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pcl_ppss {
namespace mls {

/** \brief The unit normal of the least-squares plane through the points of \a grid within \a radius of
 * each of \a points (the covariance's smallest eigenvector), oriented along \a hints (one per point;
 * a zero hint leaves the sign as computed); zero where fewer than \a min_neighbours are within reach.
 * Parallel; the same for any thread count. */
PCL_PPSS_EXPORT std::vector<Eigen::Vector3f>
planeNormals (const std::vector<Eigen::Vector3f>& points, const CellGrid& grid, double radius,
              std::size_t min_neighbours, const std::vector<Eigen::Vector3f>& hints, unsigned int threads);

/** \brief planeNormals for the points of an organized image: each point's neighbours are the points at
 * most \a window pixels away in u and v (\a pixels: each point's, row-major in an image \a width wide;
 * distinct) and within \a radii (one per point) of it, with no search structure. The same contract
 * otherwise: oriented along \a hints, zero where fewer than \a min_neighbours are within reach, the
 * same for any thread count. */
PCL_PPSS_EXPORT std::vector<Eigen::Vector3f>
imagePlaneNormals (const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint32_t>& pixels,
                   std::uint32_t width, std::uint32_t height, int window, const std::vector<double>& radii,
                   std::size_t min_neighbours, const std::vector<Eigen::Vector3f>& hints, unsigned int threads);

} // namespace mls
} // namespace pcl_ppss
