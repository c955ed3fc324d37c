// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/mls/point_spacing.h>

#include <pcl/common/point_tests.h>
#include <pcl/kdtree/kdtree_flann.h>

#include <cmath>
#include <vector>

double
pcl_ppss::mls::estimatePointSpacing (const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  constexpr int k = 8;
  constexpr std::size_t max_samples = 20000;
  auto finite = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  finite->reserve (cloud.size ());
  for (const auto& p : cloud)
    if (pcl::isFinite (p))
      finite->push_back (p);
  if (finite->size () <= static_cast<std::size_t> (k))
    return 0.0;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (finite);
  const std::size_t stride = (finite->size () + max_samples - 1) / max_samples;
  pcl::Indices indices (k + 1);
  std::vector<float> squared_distances (k + 1);
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < finite->size (); i += stride)
  {
    // k + 1: the query itself is its own nearest neighbour
    if (tree.nearestKSearch ((*finite)[i], k + 1, indices, squared_distances) == k + 1)
    {
      sum += std::sqrt (static_cast<double> (squared_distances[k]));
      ++count;
    }
  }
  if (count == 0 || !(sum > 0.0))
    return 0.0;
  return (sum / static_cast<double> (count)) / std::sqrt (k / M_PI);
}
