// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/common/detail/parallel_for.h>
#include <pcl_ppss/common/thread_count.h>
#include <pcl_ppss/mls/point_spacing.h>

#include <pcl/common/point_tests.h>

#include <flann/flann.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstddef>
#include <vector>

namespace {

/** d_8 of up to 20,000 evenly strided finite points of \a cloud, in the cloud's order (empty when it
 * has 8 finite points or fewer). */
std::vector<double>
sampledNeighbourDistances (const pcl::PointCloud<pcl::PointXYZ>& cloud, unsigned int threads)
{
  constexpr int k = 8;
  constexpr std::size_t max_samples = 20000;
  std::size_t finite_count = 0;
  for (const auto& p : cloud)
    if (pcl::isFinite (p))
      ++finite_count;
  if (finite_count <= static_cast<std::size_t> (k))
    return {};

  // The search PCL's KdTreeFLANN<PointXYZ> does (and the values this function has always returned):
  // FLANN's single kd-tree, 15 points a leaf, over the finite points in order, exact k-NN with the
  // simple result set. Queried here directly: PCL's wrapper enters an OpenMP region and allocates
  // per query. An all-finite cloud is read in place (PointXYZ's x, y, z are its first 3 floats).
  std::vector<float> compact;
  flann::Matrix<float> points;
  if (finite_count == cloud.size ())
    points = flann::Matrix<float> (const_cast<float*> (cloud.front ().data), finite_count, 3, sizeof (pcl::PointXYZ));
  else
  {
    compact.reserve (3 * finite_count);
    for (const auto& p : cloud)
      if (pcl::isFinite (p))
        compact.insert (compact.end (), {p.x, p.y, p.z});
    points = flann::Matrix<float> (compact.data (), finite_count, 3);
  }
  flann::KDTreeSingleIndex<flann::L2_Simple<float>> tree (points, flann::KDTreeSingleIndexParams (15));
  tree.buildIndex ();

  const flann::SearchParams params (-1, 0.0f);
  const std::size_t stride = (finite_count + max_samples - 1) / max_samples;
  const std::size_t samples = (finite_count + stride - 1) / stride;
  std::vector<float> kth (samples, -1.0f); // -1: fewer than k + 1 found
  struct Search
  {
    flann::KNNSimpleResultSet<float> result{k + 1}; // k + 1: the query itself is its own nearest neighbour
  };
  pcl_ppss::detail::parallelFor<Search> (0, samples, pcl_ppss::threadCount (threads), 256,
                                         [&] (std::size_t j, Search& search) {
                                           search.result.clear ();
                                           tree.findNeighbors (search.result, points[j * stride], params);
                                           if (search.result.full ())
                                             kth[j] = search.result.worstDist ();
                                         });
  // PCL left the previous query's distance in place when fewer than k + 1 points were found (only
  // when squared distances overflow); kept, so that every cloud gives the value it always gave.
  std::vector<double> distances;
  distances.reserve (kth.size ());
  float last = 0.0f;
  for (const float d : kth)
  {
    if (d >= 0.0f)
      last = d;
    distances.push_back (std::sqrt (static_cast<double> (last)));
  }
  return distances;
}

/** The mean of the \a distances at most \a limit, over sqrt(8 / pi), summed in their order; 0 when
 * their sum is not positive. */
double
spacingOfDistances (const std::vector<double>& distances, double limit)
{
  constexpr int k = 8;
  double sum = 0.0;
  std::size_t count = 0;
  for (const double d : distances)
    if (d <= limit)
    {
      sum += d;
      ++count;
    }
  if (count == 0 || !(sum > 0.0))
    return 0.0;
  return (sum / static_cast<double> (count)) / std::sqrt (k / M_PI);
}

} // namespace

double
pcl_ppss::mls::estimatePointSpacing (const pcl::PointCloud<pcl::PointXYZ>& cloud, unsigned int threads)
{
  return spacingOfDistances (sampledNeighbourDistances (cloud, threads), std::numeric_limits<double>::infinity ());
}

double
pcl_ppss::mls::estimateSurfaceSpacing (const pcl::PointCloud<pcl::PointXYZ>& cloud, unsigned int threads)
{
  return estimateSpacings (cloud, threads).without_far;
}

pcl_ppss::mls::SpacingEstimates
pcl_ppss::mls::estimateSpacings (const pcl::PointCloud<pcl::PointXYZ>& cloud, unsigned int threads)
{
  const std::vector<double> distances = sampledNeighbourDistances (cloud, threads);
  SpacingEstimates estimates;
  if (distances.empty ())
    return estimates;
  std::vector<double> sorted = distances;
  const auto middle = sorted.begin () + static_cast<std::ptrdiff_t> (sorted.size () / 2);
  std::nth_element (sorted.begin (), middle, sorted.end ());
  estimates.mean = spacingOfDistances (distances, std::numeric_limits<double>::infinity ());
  estimates.without_far = spacingOfDistances (distances, far_point_ratio * *middle);
  return estimates;
}
