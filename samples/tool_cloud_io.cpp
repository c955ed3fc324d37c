// SPDX-License-Identifier: BSD-3-Clause
// The tools' cloud loading (tool_common.h): the io layer's guarded reader (pcl_ppss/io/cloud_reader.h),
// its error printed as the tool's one message.
#include "tool_common.h"

#include <pcl/common/common.h>
#include <pcl/console/print.h>

namespace pcl_ppss {
namespace tools {

bool
printedIfFailed (bool ok, const std::string& error)
{
  if (!ok)
    pcl::console::print_error ("%s.\n", error.c_str ());
  return ok;
}

bool
loadCloud (const std::string& path, pcl::PointCloud<pcl::PointXYZ>& cloud, std::size_t& non_finite,
           pcl::PCLPointCloud2* blob_out, std::vector<std::uint32_t>* pixels_out)
{
  std::string error;
  return printedIfFailed (io::loadCloud (path, cloud, non_finite, error, blob_out, pixels_out), error);
}

double
boundingBoxDiagonal (const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  if (cloud.empty ())
    return 0.0;
  pcl::PointXYZ min_p, max_p;
  pcl::getMinMax3D (cloud, min_p, max_p);
  return (max_p.getVector3fMap ().cast<double> () - min_p.getVector3fMap ().cast<double> ()).norm ();
}

} // namespace tools
} // namespace pcl_ppss
