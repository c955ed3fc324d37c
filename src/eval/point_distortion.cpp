// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/common/detail/parallel_for.h>
#include <pcl_ppss/common/thread_count.h>
#include <pcl_ppss/eval/point_distortion.h>

#include <flann/flann.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <tuple>

namespace pcl_ppss {
namespace eval {

namespace {

using Points = std::vector<Eigen::Vector3d>;

/** \brief A cloud's finite points, with their normals when it has some (else \c normals is empty). */
struct Cloud
{
  Points points;
  Points normals;
};

/** \brief Indices and squared distances of one query's nearest points (one buffer per thread of
 * pcl_ppss::detail::parallelFor, whose threads take 256 queries at a time). */
struct SearchBuffers
{
  std::vector<std::size_t> indices;
  std::vector<float> distances;
};

/** \brief FLANN's single kd-tree (the one PCL's KdTreeFLANN builds) over float copies of \a points,
 * shifted by -centre (precision far from 0). Queried one point at a time through findNeighbors: PCL's
 * wrapper enters an OpenMP region per query, which costs more than the search inside our own loops. */
class NearestSearch
{
public:
  NearestSearch (const Points& points, const Eigen::Vector3d& centre)
    : centre_ (centre), data_ (3 * points.size ()), tree_ (flann::KDTreeSingleIndexParams (15))
  {
    for (std::size_t i = 0; i < points.size (); ++i)
    {
      const Eigen::Vector3f q = toFloat (points[i]);
      std::copy (q.data (), q.data () + 3, data_.data () + 3 * i);
    }
    tree_.buildIndex (flann::Matrix<float> (data_.data (), points.size (), 3));
  }

  /** The \a k nearest points of \a query (fewer when the cloud has fewer), nearest first, in \a out. */
  void nearestK (const Eigen::Vector3d& query, std::size_t k, SearchBuffers& out) const
  {
    k = std::min (k, data_.size () / 3);
    flann::KNNSimpleResultSet<float> result (k);
    const Eigen::Vector3f q = toFloat (query);
    tree_.findNeighbors (result, q.data (), flann::SearchParams (-1, 0.0f));
    out.indices.resize (result.size ());
    out.distances.resize (result.size ());
    result.copy (out.indices.data (), out.distances.data (), result.size (), true);
  }

private:
  Eigen::Vector3f toFloat (const Eigen::Vector3d& p) const { return (p - centre_).cast<float> (); }

  Eigen::Vector3d centre_;
  std::vector<float> data_;
  flann::KDTreeSingleIndex<flann::L2_Simple<float>> tree_;
};

/** \brief The finite points of \a points (with their normals, unit length, when given); counts the rest. */
Cloud
finitePart (const Points& points, const Points* normals, std::size_t& skipped)
{
  Cloud out;
  out.points.reserve (points.size ());
  for (std::size_t i = 0; i < points.size (); ++i)
  {
    if (!points[i].allFinite ())
    {
      ++skipped;
      continue;
    }
    out.points.push_back (points[i]);
    if (normals)
    {
      const double length = (*normals)[i].norm ();
      out.normals.push_back (length > 0.0 && std::isfinite (length)
                               ? Eigen::Vector3d ((*normals)[i] / length)
                               : Eigen::Vector3d::Constant (std::numeric_limits<double>::quiet_NaN ()));
    }
  }
  return out;
}

/** \brief Keeps the first of every set of exactly equal positions (in their order; their normal
 * with them) and returns how many were dropped: pc_error's dropdups=2 for geometry. */
std::size_t
mergeDuplicates (Cloud& cloud)
{
  const std::size_t n = cloud.points.size ();
  std::vector<std::size_t> order (n);
  std::iota (order.begin (), order.end (), std::size_t{0});
  auto less = [&] (std::size_t a, std::size_t b) {
    const Eigen::Vector3d& p = cloud.points[a];
    const Eigen::Vector3d& q = cloud.points[b];
    if (p.x () != q.x ())
      return p.x () < q.x ();
    if (p.y () != q.y ())
      return p.y () < q.y ();
    if (p.z () != q.z ())
      return p.z () < q.z ();
    return a < b;
  };
  std::sort (order.begin (), order.end (), less);
  std::vector<char> keep (n, 1);
  for (std::size_t k = 1; k < n; ++k)
    if (cloud.points[order[k]] == cloud.points[order[k - 1]])
      keep[order[k]] = 0;
  Cloud kept;
  for (std::size_t i = 0; i < n; ++i)
    if (keep[i])
    {
      kept.points.push_back (cloud.points[i]);
      if (!cloud.normals.empty ())
        kept.normals.push_back (cloud.normals[i]);
    }
  const std::size_t dropped = n - kept.points.size ();
  cloud = std::move (kept);
  return dropped;
}

/** \brief For every point of \a queries, the index of its nearest point in \a search. */
std::vector<std::size_t>
nearestOf (const Points& queries, const NearestSearch& search, unsigned int threads)
{
  std::vector<std::size_t> nearest (queries.size (), 0);
  pcl_ppss::detail::parallelFor<SearchBuffers> (0, queries.size (), pcl_ppss::threadCount (threads), 256,
                                                [&] (std::size_t i, SearchBuffers& buffers) {
                                                  search.nearestK (queries[i], 1, buffers);
                                                  nearest[i] = buffers.indices.empty () ? 0 : buffers.indices[0];
                                                });
  return nearest;
}

/** \brief The unit normal of the points \a indices of \a points by PCA; NaN for fewer than 3. */
Eigen::Vector3d
pcaNormal (const Points& points, const std::vector<std::size_t>& indices)
{
  if (indices.size () < 3)
    return Eigen::Vector3d::Constant (std::numeric_limits<double>::quiet_NaN ());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero ();
  for (const auto i : indices)
    mean += points[i];
  mean /= static_cast<double> (indices.size ());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero ();
  for (const auto i : indices)
  {
    const Eigen::Vector3d d = points[i] - mean;
    covariance += d * d.transpose ();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver (covariance);
  return solver.eigenvectors ().col (0).normalized ();
}

Points
estimateNormalsWith (const Points& points, const NearestSearch& search, int k, unsigned int threads)
{
  Points normals (points.size ());
  pcl_ppss::detail::parallelFor<SearchBuffers> (0, points.size (), pcl_ppss::threadCount (threads), 256,
                                                [&] (std::size_t i, SearchBuffers& buffers) {
                                                  search.nearestK (points[i], static_cast<std::size_t> (k), buffers);
                                                  normals[i] = pcaNormal (points, buffers.indices);
                                                });
  return normals;
}

/** \brief Normals on B from A's (pc_error's scaleNormals): each point of A adds its normal (sign-aligned
 * with the first one received) to its nearest point of B; the plain average where B received some,
 * else the normal of B's nearest point of A. Sequential in A's order: deterministic. */
Points
transferNormals (const Cloud& a, std::size_t b_size, const std::vector<std::size_t>& nearest_in_b,
                 const std::vector<std::size_t>& nearest_in_a)
{
  Points sum (b_size, Eigen::Vector3d::Zero ());
  Points first (b_size, Eigen::Vector3d::Zero ());
  std::vector<std::size_t> count (b_size, 0);
  for (std::size_t i = 0; i < a.points.size (); ++i)
  {
    const Eigen::Vector3d& n = a.normals[i];
    if (!n.allFinite ())
      continue;
    const std::size_t j = nearest_in_b[i];
    if (count[j] == 0)
      first[j] = n;
    sum[j] += first[j].dot (n) < 0.0 ? Eigen::Vector3d (-n) : n;
    ++count[j];
  }
  Points normals (b_size);
  for (std::size_t j = 0; j < b_size; ++j)
    normals[j] = count[j] > 0 ? Eigen::Vector3d (sum[j] / static_cast<double> (count[j])) : a.normals[nearest_in_a[j]];
  return normals;
}

/** \brief Per point of \a from: D1 = |e|^2 and D2 = (e . n)^2 against its nearest point of \a to
 * (D2 = D1 where that normal is not finite or zero). */
void
pointErrors (const Points& from, const Points& to, const Points& to_normals, const std::vector<std::size_t>& nearest,
             std::vector<double>& d1, std::vector<double>& d2)
{
  d1.resize (from.size ());
  d2.resize (from.size ());
  for (std::size_t i = 0; i < from.size (); ++i)
  {
    const std::size_t j = nearest[i];
    const Eigen::Vector3d e = from[i] - to[j];
    const Eigen::Vector3d& n = to_normals[j];
    d1[i] = e.squaredNorm ();
    const double projected = e.dot (n);
    d2[i] = n.allFinite () && n.squaredNorm () > 0.0 ? projected * projected : d1[i];
  }
}

DirectionalDistortion
summarizeDirection (const std::vector<double>& d1, const std::vector<double>& d2)
{
  DirectionalDistortion out;
  out.points = d1.size ();
  double sum1 = 0.0;
  double sum2 = 0.0;
  for (std::size_t i = 0; i < d1.size (); ++i)
  {
    sum1 += d1[i];
    sum2 += d2[i];
    out.d1_max = std::max (out.d1_max, d1[i]);
    out.d2_max = std::max (out.d2_max, d2[i]);
  }
  out.d1_mse = sum1 / static_cast<double> (out.points);
  out.d2_mse = sum2 / static_cast<double> (out.points);
  out.d1_max = std::sqrt (out.d1_max);
  out.d2_max = std::sqrt (out.d2_max);
  return out;
}

/** \brief The nearest-rank \a percent th percentile of \a sorted (ascending, not empty). */
double
percentile (const std::vector<double>& sorted, std::uint64_t percent)
{
  const std::uint64_t rank = (percent * sorted.size () + 99) / 100;
  return sorted[static_cast<std::size_t> (std::max<std::uint64_t> (rank, 1) - 1)];
}

/** \brief A's and B's finite, merged points; a message in \a out.error when one has none. */
bool
prepareClouds (const Points& reference, const Points& test, const Points* reference_normals,
               const PointDistortionOptions& options, Cloud& a, Cloud& b, PointDistortion& out)
{
  if (reference_normals && reference_normals->size () != reference.size ())
    out.error = "the reference normals are " + std::to_string (reference_normals->size ()) + " for " +
                std::to_string (reference.size ()) + " points";
  else if (options.normals_k < 3)
    out.error = "normals_k must be at least 3 (got " + std::to_string (options.normals_k) + ")";
  if (!out.error.empty ())
    return false;
  std::size_t skipped_a = 0;
  a = finitePart (reference, reference_normals, skipped_a);
  b = finitePart (test, nullptr, out.non_finite_skipped);
  out.non_finite_skipped += skipped_a;
  for (const auto& [cloud, name, skipped] :
       {std::make_tuple (&a, "reference", skipped_a), std::make_tuple (&b, "test", out.non_finite_skipped - skipped_a)})
    if (cloud->points.empty ())
    {
      out.error = std::string ("the ") + name + " cloud has no finite point" +
                  (skipped > 0 ? " (" + std::to_string (skipped) + " non-finite)" : "");
      return false;
    }
  if (options.merge_duplicates)
    out.duplicates_merged = mergeDuplicates (a) + mergeDuplicates (b);
  out.reference_points = a.points.size ();
  out.test_points = b.points.size ();
  return true;
}

Eigen::Vector3d
boundingBoxCentre (const Points& points)
{
  Eigen::Vector3d lo = points.front ();
  Eigen::Vector3d hi = points.front ();
  for (const auto& p : points)
  {
    lo = lo.cwiseMin (p);
    hi = hi.cwiseMax (p);
  }
  return 0.5 * (lo + hi);
}

} // namespace

PointDistortion
pointDistortion (const Points& reference, const Points& test, const Points* reference_normals,
                 const PointDistortionOptions& options)
{
  PointDistortion out;
  Cloud a, b;
  if (!prepareClouds (reference, test, reference_normals, options, a, b, out))
    return out;
  const Eigen::Vector3d centre = boundingBoxCentre (a.points);
  const NearestSearch search_a (a.points, centre);
  const NearestSearch search_b (b.points, centre);
  if (a.normals.empty ())
  {
    a.normals = estimateNormalsWith (a.points, search_a, options.normals_k, options.threads);
    out.normals_estimated = true;
  }
  const std::vector<std::size_t> nearest_in_a = nearestOf (b.points, search_a, options.threads);
  const std::vector<std::size_t> nearest_in_b = nearestOf (a.points, search_b, options.threads);
  const Points b_normals = transferNormals (a, b.points.size (), nearest_in_b, nearest_in_a);

  std::vector<double> d1, d2;
  pointErrors (a.points, b.points, b_normals, nearest_in_b, d1, d2);
  out.a_to_b = summarizeDirection (d1, d2);
  pointErrors (b.points, a.points, a.normals, nearest_in_a, d1, d2);
  out.b_to_a = summarizeDirection (d1, d2);
  out.d1_mse = std::max (out.a_to_b.d1_mse, out.b_to_a.d1_mse);
  out.d2_mse = std::max (out.a_to_b.d2_mse, out.b_to_a.d2_mse);

  for (double& v : d2)
    v = std::sqrt (v);
  std::sort (d2.begin (), d2.end ());
  out.d2_p50 = percentile (d2, 50);
  out.d2_p90 = percentile (d2, 90);
  out.d2_p99 = percentile (d2, 99);
  out.d2_max = d2.back ();
  return out;
}

std::vector<Eigen::Vector3d>
estimateNormals (const std::vector<Eigen::Vector3d>& points, int k, unsigned int threads)
{
  if (points.empty ())
    return {};
  const NearestSearch search (points, boundingBoxCentre (points));
  return estimateNormalsWith (points, search, std::max (k, 1), threads);
}

double
distortionPsnr (double mse, double peak, double factor)
{
  if (!(mse >= 0.0) || !(peak > 0.0) || !(factor > 0.0))
    return std::numeric_limits<double>::quiet_NaN ();
  if (mse == 0.0)
    return std::numeric_limits<double>::infinity ();
  return 10.0 * std::log10 (factor * peak * peak / mse);
}

} // namespace eval
} // namespace pcl_ppss
