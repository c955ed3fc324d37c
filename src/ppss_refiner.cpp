// SPDX-License-Identifier: BSD-3-Clause
// Explicit instantiations of PPSSRefiner for the common point types.
#include <pcl_ppss/impl/ppss_refiner.hpp>

#include <pcl/point_types.h>

PCL_PPSS_INSTANTIATE_PPSSRefiner (pcl::PointXYZ, pcl::PointXYZ)
  PCL_PPSS_INSTANTIATE_PPSSRefiner (pcl::PointXYZ, pcl::PointNormal)
    PCL_PPSS_INSTANTIATE_PPSSRefiner (pcl::PointXYZI, pcl::PointNormal)
      PCL_PPSS_INSTANTIATE_PPSSRefiner (pcl::PointXYZI, pcl::PointXYZI)
        PCL_PPSS_INSTANTIATE_PPSSRefiner (pcl::PointXYZI, pcl::PointXYZINormal)
          PCL_PPSS_INSTANTIATE_PPSSRefiner (pcl::PointXYZINormal, pcl::PointXYZINormal)
            PCL_PPSS_INSTANTIATE_PPSSRefiner (pcl::PointNormal, pcl::PointNormal)
              PCL_PPSS_INSTANTIATE_PPSSRefiner (pcl::PointXYZRGB, pcl::PointXYZRGB)
                PCL_PPSS_INSTANTIATE_PPSSRefiner (pcl::PointXYZRGB, pcl::PointXYZRGBNormal)
                  PCL_PPSS_INSTANTIATE_PPSSRefiner (pcl::PointXYZRGBA, pcl::PointXYZRGBA)
                    PCL_PPSS_INSTANTIATE_PPSSRefiner (pcl::PointXYZRGBNormal, pcl::PointXYZRGBNormal)
