// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <pcl_ppss/impl/point_spacing.hpp>
#include <pcl_ppss/mls/cell_grid.h>
#include <pcl_ppss/mls/gather_neighbourhood.h>
#include <pcl_ppss/mls/reference_plane.h>
#include <pcl_ppss/ppss_base_sampler.h>

#include <pcl/common/point_tests.h>
#include <pcl/console/print.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <memory>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcl_ppss {
namespace detail {

/** \brief The outcome of the plane test of one point (Sec. 4.2). */
enum class BaseTest : std::uint8_t
{
  Accepted,  ///< 1 - |<n_R, n_Q>| <= epsilon
  Deviates,  ///< the normals deviate by more than epsilon
  Degenerate ///< Q_i has too few points, or a plane is degenerate
};

/** \brief One thread's reusable buffers for the plane tests. */
struct BaseTestScratch
{
  mls::SearchScratch search;
  mls::Neighbourhood r_neighbours; ///< N_i: R within cutoff * h
  mls::Neighbourhood q_neighbours; ///< Q_i: N_i without the closed h-ball (Eq. 5)
};

/** \brief The sampler's neighbour search over R (a subset of the input): a cell grid for the compact
 * kernel, PCL's kd-tree for the Gaussian (format 1's encoder). Queries are const and thread-safe. */
template <typename PointT>
class SamplerSearch
{
public:
  SamplerSearch (const typename pcl::PointCloud<PointT>::ConstPtr& cloud, const pcl::IndicesConstPtr& subset,
                 const mls::MLSParameters& params)
    : cloud_ (cloud), subset_ (subset)
  {
    if (params.kernel == mls::WeightKernel::Compact)
    {
      std::vector<Eigen::Vector3f> positions;
      positions.reserve (subset->size ());
      for (const auto index : *subset)
        positions.emplace_back ((*cloud)[index].x, (*cloud)[index].y, (*cloud)[index].z);
      grid_ = std::make_unique<mls::CellGrid> (positions, params.searchRadius ());
      return;
    }
    tree_ = std::make_unique<pcl::search::KdTree<PointT>> (false); // unsorted: one order, no sort cost
    tree_->setInputCloud (cloud, subset);
  }

  /** \brief The positions of R within \a radius of \a x. */
  void gather (const Eigen::Vector3d& x, double radius, mls::Neighbourhood& out, mls::SearchScratch& scratch) const
  {
    if (grid_)
      grid_->gather (x, radius, out);
    else
      mls::gatherNeighbourhood (*tree_, x, radius, out, scratch);
  }

  /** \brief visit(input index) for every point of R with |p - x| <= radius (in double from the float
   * coordinates; the kd-tree's float search is inflated slightly so that it cannot miss a boundary point). */
  template <typename Visit>
  void forEachWithin (const Eigen::Vector3d& x, double radius, mls::SearchScratch& scratch, Visit&& visit) const
  {
    if (grid_)
    {
      thread_local std::vector<std::uint32_t> found;
      grid_->gatherIndices (x, radius, found);
      for (const auto k : found)
        visit ((*subset_)[k]);
      return;
    }
    PointT query;
    query.x = static_cast<float> (x.x ());
    query.y = static_cast<float> (x.y ());
    query.z = static_cast<float> (x.z ());
    tree_->radiusSearch (query, radius * (1.0 + 1e-4), scratch.indices, scratch.squared_distances);
    for (const auto index : scratch.indices)
    {
      const PointT& p = (*cloud_)[index];
      if ((Eigen::Vector3d (p.x, p.y, p.z) - x).squaredNorm () <= radius * radius)
        visit (index);
    }
  }

private:
  typename pcl::PointCloud<PointT>::ConstPtr cloud_;
  pcl::IndicesConstPtr subset_;
  std::unique_ptr<mls::CellGrid> grid_;
  std::unique_ptr<pcl::search::KdTree<PointT>> tree_;
};

/** \brief Fewest points of Q_i for a plane test: what a linear fit accepts. */
constexpr std::size_t minimum_q_points = static_cast<std::size_t> (mls::MLSParameters::minimumNeighbours (1));

/** \brief The plane test of Sec. 4.2 at \a r: H_R(r) of the points of R within cutoff * h against
 * H_Q(r) of the same points without those within h (Eq. 5). Pure: depends on R and the parameters only.
 * \param[in] search kd-tree over R
 * \param[in] r the tested point
 * \param[in] params h and cutoff of the planes
 * \param[in] epsilon the maximum deviation 1 - |<n_R, n_Q>|
 * \param[in,out] scratch the calling thread's buffers
 */
template <typename PointT>
BaseTest
testBasePoint (const SamplerSearch<PointT>& search,
               const Eigen::Vector3d& r,
               const mls::MLSParameters& params,
               double epsilon,
               BaseTestScratch& scratch)
{
  search.gather (r, params.searchRadius (), scratch.r_neighbours, scratch.search);
  const double h2 = params.h * params.h;
  scratch.q_neighbours.clear ();
  for (const auto& p : scratch.r_neighbours.positions)
    if ((p - r).squaredNorm () > h2)
      scratch.q_neighbours.positions.push_back (p);
  if (scratch.q_neighbours.size () < minimum_q_points)
    return BaseTest::Degenerate;
  const mls::ReferencePlane plane_r = mls::computeReferencePlane (r, scratch.r_neighbours, params);
  const mls::ReferencePlane plane_q = mls::computeReferencePlane (r, scratch.q_neighbours, params);
  if (!plane_r.valid () || !plane_q.valid ())
    return BaseTest::Degenerate;
  const double deviation = 1.0 - std::abs (plane_r.normal ().dot (plane_q.normal ()));
  return deviation <= epsilon ? BaseTest::Accepted : BaseTest::Deviates;
}

/** \brief Mark every point of R within \a h of \a r (|r_k - r| <= h, in double from the float
 * coordinates) in \a forbidden. */
template <typename PointT>
void
forbidBall (const SamplerSearch<PointT>& search,
            const Eigen::Vector3d& r,
            double h,
            std::vector<std::uint8_t>& forbidden,
            mls::SearchScratch& scratch)
{
  search.forEachWithin (r, h, scratch, [&] (pcl::index_t index) { forbidden[static_cast<std::size_t> (index)] = 1; });
}

} // namespace detail
} // namespace pcl_ppss

template <typename PointT>
bool
pcl_ppss::PPSSBaseSampler<PointT>::selectBase ()
{
  const char* tag = "[pcl_ppss::PPSSBaseSampler::applyFilter]";
  if (!(max_normal_deviation_ >= 0.0 && max_normal_deviation_ <= 1.0))
  {
    PCL_ERROR ("%s The maximum normal deviation epsilon = %g must be in [0, 1].\n", tag, max_normal_deviation_);
    return false;
  }
  if (!(std::isfinite (cutoff_) && cutoff_ > 1.0))
  {
    PCL_ERROR ("%s The cutoff = %g must be a finite number > 1.\n", tag, cutoff_);
    return false;
  }
  if (!(std::isfinite (search_radius_) && search_radius_ >= 0.0))
  {
    PCL_ERROR ("%s The search radius h = %g must be > 0 (or 0 to derive it from the data).\n", tag, search_radius_);
    return false;
  }
  if (input_->empty ())
  {
    PCL_ERROR ("%s The input cloud is empty.\n", tag);
    return false;
  }

  // R: the distinct finite points of indices_, in increasing index order.
  const std::size_t cloud_size = input_->size ();
  std::vector<std::uint8_t> in_r (cloud_size, 0);
  for (const auto index : *indices_)
  {
    if (index < 0 || static_cast<std::size_t> (index) >= cloud_size || !pcl::isFinite ((*input_)[index]))
      ++statistics_.non_finite;
    else
      in_r[static_cast<std::size_t> (index)] = 1;
  }
  auto reference = pcl::make_shared<pcl::Indices> ();
  for (std::size_t i = 0; i < cloud_size; ++i)
    if (in_r[i])
      reference->push_back (static_cast<pcl::index_t> (i));
  statistics_.reference_points = reference->size ();
  if (reference->size () < 3)
  {
    PCL_ERROR ("%s The filter's indices hold %zu finite points; at least 3 are needed.\n", tag, reference->size ());
    return false;
  }

  double h = search_radius_;
  if (h == 0.0)
  {
    pcl::PointCloud<pcl::PointXYZ> positions;
    positions.reserve (reference->size ());
    for (const auto index : *reference)
      positions.push_back (pcl::PointXYZ ((*input_)[index].x, (*input_)[index].y, (*input_)[index].z));
    h = default_base_h_over_spacing * estimatePointSpacing (positions);
    if (!(std::isfinite (h) && h > 0.0))
    {
      PCL_ERROR ("%s Cannot derive h: R has fewer than 9 finite points or no extent. Set it with "
                 "setSearchRadius().\n",
                 tag);
      return false;
    }
  }
  mls::MLSParameters params;
  params.h = h;
  params.cutoff = cutoff_;
  params.kernel = kernel_;

  const detail::SamplerSearch<PointT> tree (input_, reference, params);
  const auto position_of = [this] (pcl::index_t index) {
    const PointT& p = (*input_)[index];
    return Eigen::Vector3d (p.x, p.y, p.z);
  };

  // Visiting order: a seeded permutation of R.
  const std::vector<std::size_t> permutation = seededPermutation (reference->size (), seed_);
  pcl::Indices order (reference->size ());
  for (std::size_t k = 0; k < order.size (); ++k)
    order[k] = (*reference)[permutation[k]];

#ifdef _OPENMP
  const int threads = threads_ == 0 ? omp_get_max_threads () : static_cast<int> (threads_);
#else
  const int threads = 1;
#endif
  std::vector<detail::BaseTestScratch> scratch (static_cast<std::size_t> (threads));
  std::vector<std::uint8_t> forbidden (cloud_size, 0);
  // The batch bounds the speculation: tests of points that an earlier acceptance of the same batch
  // forbids are wasted. Late in the pass the allowed points crowd into small gaps and more are, so the
  // batch halves when over 1/8 of its tests were wasted and doubles when under 1/32 were (what that
  // saves: docs/DESIGN.md 3). The batch size depends on the
  // decisions only, never on the threads, and the result depends on neither.
  constexpr std::size_t min_batch = 16, max_batch = 256;
  std::size_t batch_size = max_batch;
  pcl::Indices batch;
  batch.reserve (max_batch);
  std::vector<detail::BaseTest> outcomes (max_batch);
  const double epsilon = max_normal_deviation_;

  // Selection pass (Sec. 4.2).
  std::size_t cursor = 0;
  while (cursor < order.size ())
  {
    batch.clear ();
    while (cursor < order.size () && batch.size () < batch_size)
    {
      const pcl::index_t index = order[cursor++];
      ++statistics_.visited;
      if (!forbidden[static_cast<std::size_t> (index)])
        batch.push_back (index);
    }
    const auto count = static_cast<std::ptrdiff_t> (batch.size ());
    statistics_.speculative_tests += batch.size ();
#pragma omp parallel for num_threads(threads) schedule(dynamic, 4)
    for (std::ptrdiff_t b = 0; b < count; ++b)
    {
#ifdef _OPENMP
      detail::BaseTestScratch& mine = scratch[static_cast<std::size_t> (omp_get_thread_num ())];
#else
      detail::BaseTestScratch& mine = scratch[0];
#endif
      outcomes[static_cast<std::size_t> (b)] =
          detail::testBasePoint (tree, position_of (batch[b]), params, epsilon, mine);
    }
    std::size_t wasted = 0;
    for (std::size_t b = 0; b < batch.size (); ++b)
    {
      const pcl::index_t index = batch[b];
      if (forbidden[static_cast<std::size_t> (index)])
      {
        ++wasted; // forbidden by an acceptance earlier in this batch: the sequential rule never tests it
        continue;
      }
      ++statistics_.tested;
      if (outcomes[b] == detail::BaseTest::Deviates)
        ++statistics_.rejected_deviation;
      else if (outcomes[b] == detail::BaseTest::Degenerate)
        ++statistics_.rejected_degenerate;
      else
      {
        ++statistics_.accepted;
        selection_order_.push_back (index);
        detail::forbidBall (tree, position_of (index), h, forbidden, scratch[0].search);
      }
    }
    if (8 * wasted > batch.size ())
      batch_size = std::max (min_batch, batch_size / 2);
    else if (32 * wasted < batch.size ())
      batch_size = std::min (max_batch, 2 * batch_size);
    if (progress_ && !progress_ (cursor, order.size ()))
    {
      PCL_ERROR ("%s Cancelled by the progress callback.\n", tag);
      return false;
    }
  }

  // Coverage pass (docs/DESIGN.md 3): admit what is still farther than h from every base point.
  if (coverage_pass_)
    for (const auto index : order)
      if (!forbidden[static_cast<std::size_t> (index)])
      {
        ++statistics_.coverage_added;
        selection_order_.push_back (index);
        detail::forbidBall (tree, position_of (index), h, forbidden, scratch[0].search);
      }
  statistics_.h = h;
  return true;
}

template <typename PointT>
void
pcl_ppss::PPSSBaseSampler<PointT>::applyFilter (pcl::Indices& indices)
{
  indices.clear ();
  selection_order_.clear ();
  statistics_ = PPSSBaseSamplerStatistics ();
  if (removed_indices_)
    removed_indices_->clear ();
  const bool ok = selectBase ();
  if (!ok)
  {
    selection_order_.clear ();
    statistics_.h = 0.0;
  }

  // 0: not in indices_; 1: in indices_ and not kept; 2: kept.
  std::vector<std::uint8_t> state (input_->size (), 0);
  for (const auto index : *indices_)
    if (index >= 0 && static_cast<std::size_t> (index) < state.size ())
      state[static_cast<std::size_t> (index)] = (ok && negative_ && pcl::isFinite ((*input_)[index])) ? 2 : 1;
  for (const auto index : selection_order_)
    state[static_cast<std::size_t> (index)] = negative_ ? 1 : 2;
  for (std::size_t i = 0; i < state.size (); ++i)
  {
    if (state[i] == 2)
      indices.push_back (static_cast<pcl::index_t> (i));
    else if (state[i] == 1 && extract_removed_indices_)
      removed_indices_->push_back (static_cast<pcl::index_t> (i));
  }
}

#define PCL_PPSS_INSTANTIATE_PPSSBaseSampler(T) template class pcl_ppss::PPSSBaseSampler<T>;
