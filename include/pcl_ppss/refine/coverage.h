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

#include <Eigen/Core>

#include <cstddef>
#include <vector>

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

/** \brief R's side of measureCoverage, which does not depend on the reconstruction: prepared once
 * (coverageSitesOf), measured against any number of reconstructions. */
struct CoverageSites
{
  std::size_t finite = 0;             ///< finite points of R
  double spacing = 0.0;               ///< R's mean spacing (starts the searches)
  std::vector<Eigen::Vector3d> sites; ///< the measured points of R
  std::vector<double> local_spacings; ///< R's local spacing at each site (0: unknown, spacing is taken)
};

/** \brief Up to \a samples evenly strided finite points of \a reference and R's local spacing at each
 * (localSpacings, k = local_spacing_neighbours); no site when R has no finite point or \a spacing
 * (R's mean spacing) is not > 0. Deterministic. */
PCL_PPSS_EXPORT CoverageSites coverageSitesOf (const pcl::PointCloud<pcl::PointXYZ>& reference, double spacing,
                                               std::size_t samples = 20000);

/** \brief The coverage of \a reconstruction over the R of \a reference: the point ratio, and for each
 * site r, whether a reconstructed point lies within hole_radius_over_spacing x R's local spacing at r.
 * An empty Coverage when R has no finite point or no spacing. Deterministic. */
PCL_PPSS_EXPORT Coverage measureCoverage (const CoverageSites& reference,
                                          const pcl::PointCloud<pcl::PointXYZ>& reconstruction);

/** \brief The coverage of \a reconstruction over \a reference: the point ratio, and for up to
 * \a samples evenly strided finite points r of R, whether a reconstructed point lies within
 * hole_radius_over_spacing x R's local spacing at r (localSpacings, k = local_spacing_neighbours).
 * Deterministic; \a spacing (R's mean spacing, > 0) only starts the searches. The same as
 * measureCoverage (coverageSitesOf (reference, spacing, samples), reconstruction). */
PCL_PPSS_EXPORT Coverage measureCoverage (const pcl::PointCloud<pcl::PointXYZ>& reference,
                                          const pcl::PointCloud<pcl::PointXYZ>& reconstruction, double spacing,
                                          std::size_t samples = 20000);

} // namespace refine
} // namespace pcl_ppss
