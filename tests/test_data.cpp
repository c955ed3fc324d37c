// SPDX-License-Identifier: BSD-3-Clause
// The loader of the bundled models (test_data.h); dataDir () and dataPath () are in test_main.cpp.
#include "test_data.h"

#include <pcl/io/pcd_io.h>

#include <gtest/gtest.h>

namespace pcl_ppss {
namespace test {

template <typename PointT>
typename pcl::PointCloud<PointT>::Ptr
loadCloud (const std::string& name)
{
  auto cloud = pcl::make_shared<pcl::PointCloud<PointT>> ();
  const std::string path = dataPath (name);
  if (pcl::io::loadPCDFile (path, *cloud) != 0)
  {
    ADD_FAILURE () << "cannot load the model " << path << (dataDir ().empty () ? " (no --data-dir given)" : "");
    cloud->clear ();
  }
  return cloud;
}

template pcl::PointCloud<pcl::PointXYZ>::Ptr loadCloud<pcl::PointXYZ> (const std::string& name);

} // namespace test
} // namespace pcl_ppss
