// SPDX-License-Identifier: BSD-3-Clause
// Explicit instantiations of MLSSurface for the common point types.
#include <pcl_ppss/impl/mls_surface.hpp>

#include <pcl/point_types.h>

PCL_PPSS_INSTANTIATE_MLSSurface (pcl::PointXYZ) PCL_PPSS_INSTANTIATE_MLSSurface (pcl::PointXYZRGB)
  PCL_PPSS_INSTANTIATE_MLSSurface (pcl::PointXYZI) PCL_PPSS_INSTANTIATE_MLSSurface (pcl::PointNormal)
