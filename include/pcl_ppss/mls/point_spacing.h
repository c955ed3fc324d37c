// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file mls/point_spacing.h
 * \brief The sampling density of a plain PointXYZ cloud, and the Gaussian width h derived from it:
 * the core behind the shell's estimatePointSpacing template (pcl_ppss/point_spacing.h).
 */
#pragma once

#include <pcl_ppss/pcl_ppss_export.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace pcl_ppss {
namespace mls {

/** \brief Mean point spacing s of a surface sample: for a sample of density 1/s^2 the distance to the
 * k-th nearest neighbour is about s sqrt(k / pi); s is the mean over (up to 20,000, evenly strided)
 * finite points of d_8 / sqrt(8 / pi). Deterministic (the same value for every \a threads: the
 * sampled points' searches run in parallel, their sum in order); non-finite points are skipped.
 * \param[in] threads the searches' threads (0: one per core)
 * \return s, or 0 when the cloud has fewer than 9 finite points or no extent
 */
PCL_PPSS_EXPORT double estimatePointSpacing (const pcl::PointCloud<pcl::PointXYZ>& cloud, unsigned int threads = 1);

/** \brief A sampled point is far from the rest when its d_8 exceeds this many times the median d_8. */
constexpr double far_point_ratio = 16.0;

/** \brief estimatePointSpacing without the far points: the mean over the same sampled points, leaving
 * out those whose d_8 exceeds far_point_ratio x the median d_8 (isolated outliers, a few points far
 * from the rest). Equal to estimatePointSpacing, bit for bit, when no sampled point is far; a handful
 * of far outliers, which move that mean by orders of magnitude, do not move this one.
 * \return the spacing, or 0 as estimatePointSpacing */
PCL_PPSS_EXPORT double estimateSurfaceSpacing (const pcl::PointCloud<pcl::PointXYZ>& cloud, unsigned int threads = 1);

/** \brief Both estimates from one neighbour search: estimatePointSpacing and estimateSurfaceSpacing. */
struct SpacingEstimates
{
  double mean = 0.0;        ///< estimatePointSpacing
  double without_far = 0.0; ///< estimateSurfaceSpacing
};
PCL_PPSS_EXPORT SpacingEstimates estimateSpacings (const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                                   unsigned int threads = 1);

/** \brief The default Gaussian width h of the projection operator: twice the mean point spacing,
 * so that the Gaussian weight covers about 12 points (pi h^2 / s^2), enough for a quadratic fit. */
constexpr double default_h_over_spacing = 2.0;

} // namespace mls
} // namespace pcl_ppss
