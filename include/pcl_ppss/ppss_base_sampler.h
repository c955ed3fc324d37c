// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file ppss_base_sampler.h
 * \brief The base point set P_0 of a progressive point set surface (Fleishman et al. 2003, Sec. 4.2),
 * as a PCL filter: the subset of the reference cloud R that the refiner starts from.
 */
#pragma once

#include <pcl_ppss/mls_surface.h> // ProgressCallback

#include <pcl/filters/filter_indices.h>

#include <cstddef>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

namespace pcl_ppss {

/** \brief The default neighbourhood size h of the base set: four times the mean point spacing
 * (estimatePointSpacing). Base points are more than h apart and (with the coverage pass) every
 * point is within h of one: a random sequential packing of discs of diameter h, about
 * 0.55 / (pi (h/2)^2) = 0.70 / h^2 points per unit area, i.e. about 4.4% of the points. */
constexpr double default_base_h_over_spacing = 4.0;

/** \brief A uniform bounded draw in [0, range) from the raw 64-bit output of \a rng: rejection of the
 * 2^64 mod range lowest values, then the remainder. Unlike std::uniform_int_distribution its results
 * are the same with every standard library (the output of std::mt19937_64 is fixed by the standard).
 * \param[in,out] rng the generator
 * \param[in] range the number of values, > 0
 */
inline std::uint64_t
boundedDraw (std::mt19937_64& rng, std::uint64_t range)
{
  const std::uint64_t threshold = (std::uint64_t{0} - range) % range; // 2^64 mod range
  std::uint64_t x = rng ();
  while (x < threshold)
    x = rng ();
  return x % range;
}

/** \brief A pseudo-random permutation of 0 .. n-1 (Fisher-Yates from the back, with boundedDraw on a
 * std::mt19937_64 seeded with \a seed): the same on every platform for the same (n, seed).
 * \param[in] n the number of elements
 * \param[in] seed the generator's seed
 */
inline std::vector<std::size_t>
seededPermutation (std::size_t n, std::uint64_t seed)
{
  std::vector<std::size_t> permutation (n);
  for (std::size_t i = 0; i < n; ++i)
    permutation[i] = i;
  std::mt19937_64 rng (seed);
  for (std::size_t i = n; i > 1; --i)
    std::swap (permutation[i - 1], permutation[static_cast<std::size_t> (boundedDraw (rng, i))]);
  return permutation;
}

/** \brief What one run of PPSSBaseSampler did. The counts do not depend on the number of threads. */
struct PPSSBaseSamplerStatistics
{
  std::size_t reference_points = 0;    ///< |R|: distinct finite points of the filter's indices
  std::size_t non_finite = 0;          ///< indices of non-finite (or out-of-range) points, left out of R
  std::size_t visited = 0;             ///< points of R walked over by the selection pass (|R| unless cancelled)
  std::size_t tested = 0;              ///< visited points still allowed at their turn: their planes were compared
  std::size_t accepted = 0;            ///< tested points that passed the normal test: the paper's P_0
  std::size_t rejected_deviation = 0;  ///< tested points whose normals deviate by more than epsilon
  std::size_t rejected_degenerate = 0; ///< tested points with too few points in Q_i or a degenerate plane
  std::size_t coverage_added = 0;      ///< points admitted by the coverage pass
  std::size_t speculative_tests = 0;   ///< plane tests run, with those discarded (see the class description)
  double h = 0.0;                      ///< the neighbourhood size h used
};

/** \brief The base point set P_0 of a PPSS (Fleishman et al. 2003, Sec. 4.2; docs/DESIGN.md 3).
 *
 * R is the input cloud restricted to the indices (setIndices), finite points only, each index once.
 * The points of R are visited in a seeded pseudo-random order (seededPermutation). A point r_i that
 * is still allowed is tested: with N_i the points of R within cutoff * h of r_i and
 * Q_i = { r_k in N_i : |r_k - r_i| > h } (Eq. 5), the reference planes H_R(r_i) (of N_i) and
 * H_Q(r_i) (of Q_i) are the local minima of Eq. (1) with the Gaussian width h
 * (mls::computeReferencePlane). r_i is accepted when both are valid and
 * 1 - |<n_R, n_Q>| <= epsilon; then every point within h of r_i (|r_k - r_i| <= h, r_i included) is
 * forbidden. A point whose Q_i has fewer than 5 points (the fewest a linear fit accepts,
 * mls::MLSParameters::minimumNeighbours(1)) or whose planes are degenerate is rejected.
 *
 * The coverage pass (this project's addition, docs/DESIGN.md 3, on by default): afterwards, in the same
 * order, every point of R that is not yet within h of a base point is admitted (and its h-ball
 * forbidden). Then every point of R is within h of a base point, and still no two base points are
 * within h of each other. Without it, strongly curved or sharp regions, where no point passes the
 * test, are left as holes that the refiner cannot fill.
 *
 * The plane tests are pure, so they run speculatively in parallel on the next batch of still-allowed
 * points; the decisions are applied sequentially in visiting order, skipping points forbidden by an
 * earlier acceptance of the same batch. The result is that of the sequential rule, bit-identical for
 * any number of threads.
 *
 * Output: the kept indices in increasing index order (getSelectionOrder() has the base points in
 * the order they were chosen). With setNegative(true) the kept points are the other points of R.
 * Non-finite points are never kept; they go to the removed indices in both modes, so that kept plus
 * removed is the set of the filter's indices. On bad input (empty cloud, fewer than 3 finite points,
 * h or epsilon out of range, h not derivable) one PCL_ERROR is printed and nothing is kept.
 */
template <typename PointT>
class PPSSBaseSampler : public pcl::FilterIndices<PointT>
{
public:
  using Ptr = pcl::shared_ptr<PPSSBaseSampler<PointT>>;
  using ConstPtr = pcl::shared_ptr<const PPSSBaseSampler<PointT>>;
  using PointCloud = pcl::PointCloud<PointT>;

  /** \brief \param[in] extract_removed_indices fill getRemovedIndices() as well */
  explicit PPSSBaseSampler (bool extract_removed_indices = false) : pcl::FilterIndices<PointT> (extract_removed_indices)
  {
    filter_name_ = "PPSSBaseSampler";
  }

  /** \brief Neighbourhood size h: the radius of the inner ball of Eq. (5), the exclusion radius of the
   * base points and the Gaussian width of the planes. 0 (the default) derives it:
   * default_base_h_over_spacing x estimatePointSpacing(R); see getUsedSearchRadius(). */
  void setSearchRadius (double h) { search_radius_ = h; }
  double getSearchRadius () const { return search_radius_; }
  /** \brief The h of the last run (0 before a run or after a failure). */
  double getUsedSearchRadius () const { return statistics_.h; }

  /** \brief Maximum deviation epsilon of the two normals, as 1 - |<n_R, n_Q>|, in [0, 1]. The default
   * 0.01 (8.1 degrees) rejects mostly points on thin or strongly curved parts; 0 rejects every point,
   * 1 accepts every valid pair of planes (what other values do on the bunny: docs/DESIGN.md 3). */
  void setMaxNormalDeviation (double epsilon) { max_normal_deviation_ = epsilon; }
  double getMaxNormalDeviation () const { return max_normal_deviation_; }

  /** \brief Seed of the visiting order (default 0x5eed). */
  void setSeed (std::uint64_t seed) { seed_ = seed; }
  std::uint64_t getSeed () const { return seed_; }

  /** \brief Run the coverage pass after the paper's selection (default true). */
  void setCoveragePass (bool coverage_pass) { coverage_pass_ = coverage_pass; }
  bool getCoveragePass () const { return coverage_pass_; }

  /** \brief The weight theta (default compact: mls::WeightKernel). The Gaussian is the paper's and
   * format 1's; the compact kernel needs no exp and gathers 2/3 of the neighbours. */
  void setWeightKernel (mls::WeightKernel kernel) { kernel_ = kernel; }
  mls::WeightKernel getWeightKernel () const { return kernel_; }
  /** \brief Gaussian kernel: neighbours of a plane are the points within cutoff * h (default 3, > 1: Q_i lies
   * between h and cutoff * h). */
  void setCutoff (double cutoff) { cutoff_ = cutoff; }
  double getCutoff () const { return cutoff_; }

  /** \brief Threads (0: OpenMP's default). The result does not depend on it. */
  void setNumberOfThreads (unsigned int threads) { threads_ = threads; }
  unsigned int getNumberOfThreads () const { return threads_; }

  /** \brief Called after every batch of the selection pass with (visited, |R|); false cancels
   * (nothing is kept). */
  void setProgressCallback (const ProgressCallback& progress) { progress_ = progress; }

  /** \brief The base points of the last run in the order they were chosen: the selection pass's
   * acceptances, then the coverage pass's additions (also in negative mode). */
  const pcl::Indices& getSelectionOrder () const { return selection_order_; }

  const PPSSBaseSamplerStatistics& getStatistics () const { return statistics_; }

protected:
  using pcl::FilterIndices<PointT>::applyFilter;
  using pcl::FilterIndices<PointT>::input_;
  using pcl::FilterIndices<PointT>::indices_;
  using pcl::FilterIndices<PointT>::negative_;
  using pcl::FilterIndices<PointT>::removed_indices_;
  using pcl::FilterIndices<PointT>::extract_removed_indices_;
  using pcl::Filter<PointT>::filter_name_;

  /** \brief Fills \a indices with the kept points (see the class description). */
  void applyFilter (pcl::Indices& indices) override;

  /** \brief The base set in selection order into selection_order_; false (after a PCL_ERROR) on bad
   * input or cancellation. */
  bool selectBase ();

  double search_radius_ = 0.0;
  double max_normal_deviation_ = 0.01;
  std::uint64_t seed_ = 0x5eed;
  bool coverage_pass_ = true;
  double cutoff_ = 3.0;
  mls::WeightKernel kernel_ = mls::WeightKernel::Compact;
  unsigned int threads_ = 0;
  ProgressCallback progress_;
  pcl::Indices selection_order_;
  PPSSBaseSamplerStatistics statistics_;
};

} // namespace pcl_ppss

#ifdef PCL_NO_PRECOMPILE
#include <pcl_ppss/impl/ppss_base_sampler.hpp>
#endif
