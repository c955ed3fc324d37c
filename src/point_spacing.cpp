// SPDX-License-Identifier: BSD-3-Clause
// Explicit instantiations of estimatePointSpacing for the common point types.
#include <pcl_ppss/impl/point_spacing.hpp>

#include <pcl/point_types.h>

PCL_PPSS_INSTANTIATE_estimatePointSpacing (pcl::PointXYZ) PCL_PPSS_INSTANTIATE_estimatePointSpacing (pcl::PointXYZRGB)
  PCL_PPSS_INSTANTIATE_estimatePointSpacing (pcl::PointXYZI)
    PCL_PPSS_INSTANTIATE_estimatePointSpacing (pcl::PointNormal)
