// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <pcl_ppss/mls/point_spacing.h>
#include <pcl_ppss/point_spacing.h>

#include <type_traits>

template <typename PointT>
double
pcl_ppss::estimatePointSpacing (const pcl::PointCloud<PointT>& cloud)
{
  if constexpr (std::is_same_v<PointT, pcl::PointXYZ>)
    return mls::estimatePointSpacing (cloud);
  else
  { // the positions only: the kd-tree of the core searches x, y, z as PCL's does for any PointT
    pcl::PointCloud<pcl::PointXYZ> positions;
    positions.reserve (cloud.size ());
    for (const auto& p : cloud)
      positions.push_back (pcl::PointXYZ (p.x, p.y, p.z));
    return mls::estimatePointSpacing (positions);
  }
}

#define PCL_PPSS_INSTANTIATE_estimatePointSpacing(T)                                                                   \
  template double pcl_ppss::estimatePointSpacing<T> (const pcl::PointCloud<T>&);
