// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file point_spacing.h
 * \brief The sampling density of a cloud, and the Gaussian width h derived from it (the shell over
 * mls::estimatePointSpacing, for any point type with x, y, z).
 */
#pragma once

#include <pcl_ppss/mls/point_spacing.h>

#include <pcl/point_cloud.h>

namespace pcl_ppss {

/** \brief Mean point spacing s of a surface sample: for a sample of density 1/s^2 the distance to the
 * k-th nearest neighbour is about s sqrt(k / pi); s is the mean over (up to 20,000, evenly strided)
 * finite points of d_8 / sqrt(8 / pi). Deterministic. The positions' core: mls::estimatePointSpacing.
 * \return s, or 0 when the cloud has fewer than 9 finite points or no extent
 */
template <typename PointT>
double estimatePointSpacing (const pcl::PointCloud<PointT>& cloud);

/** \brief The default Gaussian width h of the projection operator: twice the mean point spacing
 * (mls::default_h_over_spacing). */
using mls::default_h_over_spacing;

} // namespace pcl_ppss

#ifdef PCL_NO_PRECOMPILE
#include <pcl_ppss/impl/point_spacing.hpp>
#endif
