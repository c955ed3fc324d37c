// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/io/container_header.h>

namespace pcl_ppss {
namespace io {

codec::ContainerIndex
containerHeader (const pcl::PointCloud<pcl::PointXYZ>& cloud, double error_bound, double halo)
{
  codec::CloudExtent extent;
  extent.add (cloud);
  codec::ContainerIndex header;
  codec::setExtent (header, extent);
  header.error_bound = error_bound;
  header.halo = halo;
  return header;
}

codec::ContainerIndex
containerHeader (const codec::BinnedTiles& binned, double error_bound)
{
  codec::ContainerIndex header;
  codec::setExtent (header, binned.box_min, binned.box_max, binned.points);
  header.error_bound = error_bound;
  header.halo = binned.plan.halo;
  return header;
}

} // namespace io
} // namespace pcl_ppss
