// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/common/detail/parallel_for.h>
#include <pcl_ppss/common/thread_count.h>
#include <pcl_ppss/eval/detail/unit_double.h>
#include <pcl_ppss/eval/error_measures.h>

#include <pcl/common/point_tests.h>
#include <pcl/console/print.h>
#include <pcl/kdtree/kdtree_flann.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace pcl_ppss {
namespace eval {

namespace {

using detail::unitDouble;

/** \brief A point uniformly distributed in the ball of radius \a radius, by rejection from the cube. */
Eigen::Vector3d
randomInBall (std::mt19937_64& rng, double radius)
{
  while (true)
  {
    const Eigen::Vector3d v (2.0 * unitDouble (rng) - 1.0, 2.0 * unitDouble (rng) - 1.0, 2.0 * unitDouble (rng) - 1.0);
    if (v.squaredNorm () <= 1.0)
      return radius * v;
  }
}

/** \brief body(i, state) for every i in [0, n), on \a threads threads, each thread with its own
 * default-constructed State (threads take 64 indices at a time), in chunks of \a chunk indices with
 * \a progress called between them from the calling thread: pcl_ppss::detail::parallelForGroups.
 * \return false when \a progress cancelled (the indices from there on were not visited) */
template <typename State, typename Body>
bool
forEachInChunks (std::size_t n, unsigned int threads, std::size_t chunk, const ProgressCallback& progress, Body body)
{
  return pcl_ppss::detail::parallelForGroups<State> (
    n, pcl_ppss::threadCount (threads), chunk, 64, body,
    [&progress] (std::size_t done, std::size_t all) { return !progress || progress (done, all); });
}

} // namespace

DistanceStats
summarize (const std::vector<double>& distances, std::size_t failed)
{
  DistanceStats stats;
  stats.failed = failed;
  double sum = 0.0;
  double sum2 = 0.0;
  for (const double d : distances)
  {
    if (!std::isfinite (d))
    {
      ++stats.failed;
      continue;
    }
    sum += d;
    sum2 += d * d;
    stats.max = std::max (stats.max, d);
    ++stats.count;
  }
  if (stats.count > 0)
  {
    stats.mean = sum / static_cast<double> (stats.count);
    stats.rms = std::sqrt (sum2 / static_cast<double> (stats.count));
  }
  return stats;
}

DistanceStats
meshAccuracy (const std::vector<Eigen::Vector3d>& points, const TriangleMeshDistance& mesh, unsigned int threads,
              const ProgressCallback& progress)
{
  struct NoState
  {};
  std::vector<double> distances (points.size (), std::numeric_limits<double>::quiet_NaN ());
  if (!forEachInChunks<NoState> (points.size (), threads, 1u << 14, progress,
                                 [&] (std::size_t i, NoState&) { distances[i] = mesh.distance (points[i]); }))
    PCL_WARN ("[pcl_ppss::eval::meshAccuracy] Cancelled.\n");
  return summarize (distances);
}

DistanceStats
meshCoverage (const std::vector<Eigen::Vector3d>& points, const TriangleMesh& mesh, std::size_t sample_count,
              std::uint64_t seed, unsigned int threads, const ProgressCallback& progress)
{
  const std::vector<Eigen::Vector3d> samples = sampleSurface (mesh, sample_count, seed);
  if (samples.size () < sample_count)
  {
    PCL_ERROR ("[pcl_ppss::eval::meshCoverage] The mesh has no area to sample.\n");
    return summarize ({}, sample_count);
  }
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  std::vector<Eigen::Vector3d> kept; // the double positions of the cloud's points, same order
  for (const auto& p : points)
  {
    const pcl::PointXYZ f (static_cast<float> (p.x ()), static_cast<float> (p.y ()), static_cast<float> (p.z ()));
    if (p.allFinite () && pcl::isFinite (f))
    {
      cloud->push_back (f);
      kept.push_back (p);
    }
  }
  if (cloud->empty ())
  {
    PCL_ERROR ("[pcl_ppss::eval::meshCoverage] No finite points to measure the coverage of.\n");
    return summarize ({}, sample_count);
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (cloud);
  struct Scratch
  {
    pcl::Indices index = pcl::Indices (1);
    std::vector<float> squared = std::vector<float> (1);
  };
  std::vector<double> distances (samples.size (), std::numeric_limits<double>::quiet_NaN ());
  // The nearest point is found in float; its distance is measured in double.
  const auto nearest = [&] (std::size_t i, Scratch& scratch) {
    const Eigen::Vector3d& s = samples[i];
    const pcl::PointXYZ query (static_cast<float> (s.x ()), static_cast<float> (s.y ()), static_cast<float> (s.z ()));
    if (tree.nearestKSearch (query, 1, scratch.index, scratch.squared) == 1)
      distances[i] = (kept[static_cast<std::size_t> (scratch.index[0])] - s).norm ();
  };
  if (!forEachInChunks<Scratch> (samples.size (), threads, 1u << 15, progress, nearest))
    PCL_WARN ("[pcl_ppss::eval::meshCoverage] Cancelled.\n");
  return summarize (distances);
}

DistanceStats
metroError (const MLSSurface<pcl::PointXYZ>& test, const MLSSurface<pcl::PointXYZ>& ref, std::size_t sample_count,
            double offset_radius, std::uint64_t seed, unsigned int threads, const ProgressCallback& progress)
{
  if (!test.isInitialized () || !ref.isInitialized ())
  {
    PCL_ERROR ("[pcl_ppss::eval::metroError] Both surfaces need a successful initCompute() first.\n");
    return summarize ({}, sample_count);
  }
  if (!std::isfinite (offset_radius) || offset_radius < 0.0)
  {
    PCL_ERROR ("[pcl_ppss::eval::metroError] Invalid offset radius %g.\n", offset_radius);
    return summarize ({}, sample_count);
  }
  const std::vector<Eigen::Vector3d> sources = positionsOf (*test.getInputCloud ());
  if (sources.empty ())
    return summarize ({}, sample_count);

  // Queries, drawn sequentially from one seeded generator: a test point and an offset in a ball.
  std::mt19937_64 rng (seed);
  std::vector<Eigen::Vector3d> queries (sample_count);
  for (auto& q : queries)
  {
    const std::size_t source = static_cast<std::size_t> (rng () % sources.size ());
    q = sources[source] + randomInBall (rng, offset_radius);
  }

  // Each sample's distance into its own slot (NaN: failed or not reached), summed in order afterwards.
  struct Scratch
  {
    mls::Neighbourhood neighbours;
    mls::SearchScratch search;
  };
  std::vector<double> distances (sample_count, std::numeric_limits<double>::quiet_NaN ());
  const Eigen::Vector3d no_hint = Eigen::Vector3d::Zero ();
  const auto measure = [&] (std::size_t i, Scratch& scratch) {
    const mls::MLSResult on_test = test.project (queries[i], 0.0, no_hint, scratch.neighbours, scratch.search);
    if (!on_test.valid ())
      return;
    const mls::MLSResult on_ref = ref.project (queries[i], 0.0, no_hint, scratch.neighbours, scratch.search);
    if (on_ref.valid ())
      distances[i] = (on_test.point - on_ref.point).norm ();
  };
  if (!forEachInChunks<Scratch> (sample_count, threads, 1u << 12, progress, measure))
    PCL_WARN ("[pcl_ppss::eval::metroError] Cancelled before all %zu samples were projected.\n", sample_count);
  return summarize (distances);
}

std::vector<Eigen::Vector3d>
positionsOf (const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  std::vector<Eigen::Vector3d> positions;
  positions.reserve (cloud.size ());
  for (const auto& p : cloud)
    if (pcl::isFinite (p))
      positions.emplace_back (p.x, p.y, p.z);
  return positions;
}

DistanceStats
metroErrorOfClouds (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& test,
                    const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& ref, double h_test, double h_ref,
                    std::size_t sample_count, std::uint64_t seed, unsigned int threads,
                    const ProgressCallback& progress)
{
  MLSSurface<pcl::PointXYZ> surfaces[2];
  const pcl::PointCloud<pcl::PointXYZ>::ConstPtr clouds[2] = {test, ref};
  const double widths[2] = {h_test, h_ref};
  for (int k = 0; k < 2; ++k)
  {
    mls::MLSParameters params;
    params.h = widths[k];
    surfaces[k].setParameters (params);
    surfaces[k].setNumberOfThreads (threads);
    surfaces[k].setInputCloud (clouds[k]);
    if (!surfaces[k].initCompute ())
    {
      DistanceStats none;
      none.failed = sample_count;
      return none;
    }
  }
  return metroError (surfaces[0], surfaces[1], sample_count, 0.5 * std::min (h_test, h_ref), seed, threads, progress);
}

} // namespace eval
} // namespace pcl_ppss
