// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file coverage.h
 * \brief How completely a reconstruction covers the cloud it was made from: its point count and the
 * share of the cloud's points with no reconstructed point near them (holes). The encoder checks its
 * own reconstruction with it (codec::EncoderOptions::base_scale).
 */
#pragma once

#include <pcl_ppss/pcl_ppss_export.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>

namespace pcl_ppss {
namespace refine {

/** \brief A point of R is in a hole when no reconstructed point is within this many of R's local
 * spacings of it (a reconstruction at R's density has one within about half a spacing). */
constexpr double hole_radius_over_spacing = 1.5;

/** \brief How a reconstruction covers R (measureCoverage). */
struct Coverage
{
  double point_ratio = 0.0; ///< reconstructed points / finite points of R
  double hole_share = 0.0;  ///< share of the measured points of R in a hole (hole_radius_over_spacing)
  std::size_t measured = 0; ///< points of R measured (every one, or an even stride of them)
};

/** \brief The coverage of \a reconstruction over \a reference: the point ratio, and for up to
 * \a samples evenly strided finite points r of R, whether a reconstructed point lies within
 * hole_radius_over_spacing x R's local spacing at r (localSpacings, k = local_spacing_neighbours).
 * Deterministic; \a spacing (R's mean spacing, > 0) only starts the searches. */
PCL_PPSS_EXPORT Coverage measureCoverage (const pcl::PointCloud<pcl::PointXYZ>& reference,
                                          const pcl::PointCloud<pcl::PointXYZ>& reconstruction, double spacing,
                                          std::size_t samples = 20000);

} // namespace refine
} // namespace pcl_ppss
