// SPDX-License-Identifier: BSD-3-Clause
// Explicit instantiations of MLSSmoothing for the common point types.
#include <pcl_ppss/impl/mls_smoothing.hpp>

#include <pcl/point_types.h>

PCL_PPSS_INSTANTIATE_MLSSmoothing (pcl::PointXYZ, pcl::PointNormal)
  PCL_PPSS_INSTANTIATE_MLSSmoothing (pcl::PointXYZRGB, pcl::PointNormal)
    PCL_PPSS_INSTANTIATE_MLSSmoothing (pcl::PointXYZI, pcl::PointNormal)
      PCL_PPSS_INSTANTIATE_MLSSmoothing (pcl::PointNormal, pcl::PointNormal)
        PCL_PPSS_INSTANTIATE_MLSSmoothing (pcl::PointXYZRGB, pcl::PointXYZRGBNormal)
