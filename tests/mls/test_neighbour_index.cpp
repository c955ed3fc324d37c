// SPDX-License-Identifier: BSD-3-Clause
// mls::NeighbourIndex, the one neighbour search of a point set (the projections' and the base
// sampler's): with either kernel's structure, forEachWithin finds exactly the points within the radius
// (a boundary point included), by index into the cloud; with the grid, gather finds as many.
#include "analytic_surfaces.h"

#include <pcl_ppss/mls/neighbour_index.h>

#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

using namespace pcl_ppss;

namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr
randomCloud (std::size_t n, std::uint64_t seed)
{
  std::mt19937_64 rng (seed);
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  for (std::size_t i = 0; i < n; ++i)
    cloud->push_back (pcl::PointXYZ (static_cast<float> (test::symmetricUnit (rng)),
                                     static_cast<float> (test::symmetricUnit (rng)),
                                     static_cast<float> (0.2 * test::symmetricUnit (rng))));
  cloud->push_back (pcl::PointXYZ (0.25f, 0.0f, 0.0f)); // exactly 0.25 from the origin
  return cloud;
}

std::vector<std::size_t>
bruteForce (const pcl::PointCloud<pcl::PointXYZ>& cloud, const Eigen::Vector3d& x, double radius)
{
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < cloud.size (); ++i)
    if ((Eigen::Vector3d (cloud[i].x, cloud[i].y, cloud[i].z) - x).squaredNorm () <= radius * radius)
      out.push_back (i);
  return out;
}

} // namespace

TEST (NeighbourIndex, ForEachWithinFindsExactlyThePointsWithinTheRadius)
{
  const auto cloud = randomCloud (3000, 5);
  for (const mls::WeightKernel kernel : {mls::WeightKernel::Compact, mls::WeightKernel::Gaussian})
  {
    const mls::NeighbourIndex<pcl::PointXYZ> index (cloud, kernel, 0.1);
    mls::SearchScratch scratch;
    std::mt19937_64 rng (6);
    for (int q = 0; q < 200; ++q)
    {
      const Eigen::Vector3d x = q == 0
                                  ? Eigen::Vector3d::Zero ()
                                  : Eigen::Vector3d (1.1 * test::symmetricUnit (rng), 1.1 * test::symmetricUnit (rng),
                                                     0.3 * test::symmetricUnit (rng));
      const double radius = q == 0 ? 0.25 : (q % 2 == 0 ? 0.1 : 0.23);
      std::vector<std::size_t> found;
      index.forEachWithin (x, radius, scratch, [&] (std::size_t i) { found.push_back (i); });
      std::sort (found.begin (), found.end ());
      const std::vector<std::size_t> expected = bruteForce (*cloud, x, radius);
      ASSERT_EQ (found, expected) << "query " << q << (kernel == mls::WeightKernel::Compact ? " (grid)" : " (kd-tree)");
      if (q == 0)
      {
        ASSERT_FALSE (found.empty ());
        EXPECT_EQ (found.back (), cloud->size () - 1) << "the point exactly at the radius";
      }
      if (kernel == mls::WeightKernel::Compact) // (the kd-tree's gather is PCL's float search, as coded)
      {
        mls::Neighbourhood neighbours;
        EXPECT_EQ (index.gather (x, radius, neighbours, scratch), expected.size ());
      }
    }
  }
}
