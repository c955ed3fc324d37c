// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file test_data.h
 * \brief The bundled-data directory, handed to every test binary as --data-dir=DIR by CTest, and the
 * one loader of its models (test_data.cpp, in the test binaries that link pcl_io).
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <string>

namespace pcl_ppss {
namespace test {

/** \brief The data directory given on the command line, or "" when none was given. */
const std::string& dataDir ();

/** \brief dataDir() + "/" + name. */
std::string dataPath (const std::string& name);

/** \brief The PCD model \a name of the data directory (e.g. "bunny.pcd"); when it does not load, the
 * current test fails, saying which file, and the cloud is empty. PointT: pcl::PointXYZ (instantiated). */
template <typename PointT = pcl::PointXYZ>
typename pcl::PointCloud<PointT>::Ptr loadCloud (const std::string& name);

} // namespace test
} // namespace pcl_ppss

/** \brief Skip the current test when no data directory was passed in. */
#define PCL_PPSS_REQUIRE_DATA()                                                                                        \
  do                                                                                                                   \
  {                                                                                                                    \
    if (pcl_ppss::test::dataDir ().empty ())                                                                           \
      GTEST_SKIP () << "no --data-dir given";                                                                          \
  } while (0)
