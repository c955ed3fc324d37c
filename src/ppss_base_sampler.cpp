// SPDX-License-Identifier: BSD-3-Clause
// Explicit instantiations of PPSSBaseSampler for the common point types.
#include <pcl_ppss/impl/ppss_base_sampler.hpp>

#include <pcl/point_types.h>

PCL_PPSS_INSTANTIATE_PPSSBaseSampler (pcl::PointXYZ) PCL_PPSS_INSTANTIATE_PPSSBaseSampler (pcl::PointXYZRGB)
  PCL_PPSS_INSTANTIATE_PPSSBaseSampler (pcl::PointXYZI) PCL_PPSS_INSTANTIATE_PPSSBaseSampler (pcl::PointNormal)
    PCL_PPSS_INSTANTIATE_PPSSBaseSampler (pcl::PointXYZRGBNormal)
