// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file ppss_base_sampler.h
 * \brief The base point set P_0 of a progressive point set surface (Fleishman et al. 2003, Sec. 4.2),
 * as a PCL filter: the subset of the reference cloud R that the refiner starts from.
 */
#pragma once

#include <pcl_ppss/codec/local_hierarchy.h>
#include <pcl_ppss/mls_surface.h> // kept for code that relied on it; ProgressCallback is in common/progress.h
#include <pcl_ppss/refine/base_selection.h>

#include <pcl/filters/filter_indices.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl_ppss {

/** \brief The default Gaussian width h of the base set (refine::default_base_h_over_spacing). */
using refine::default_base_h_over_spacing;
/** \brief The seeded visiting order of the base set (refine::seededPermutation, refine::boundedDraw). */
using refine::boundedDraw;
using refine::seededPermutation;

/** \brief What one run of PPSSBaseSampler did (refine::BaseSelectionStatistics). The counts do not
 * depend on the number of threads. */
using PPSSBaseSamplerStatistics = refine::BaseSelectionStatistics;

/** \brief The base point set P_0 of a PPSS (Fleishman et al. 2003, Sec. 4.2; docs/DESIGN.md 3): a PCL
 * filter over refine::selectBaseSet, the algorithm's non-template core.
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
 * The width h (docs/DESIGN.md 8): with the local schedule (setLevelSchedule, the default) and the compact
 * kernel, a derived h is the encoder's (codec::localBaseWidth, 3.4 x R's spacing, at a base scale its
 * base-scale check chooses: codec::selectLocalBaseSet refines each trial without quantization and
 * samples a third of an octave finer while the result falls short of R), so that PPSSRefiner with R
 * as its reference builds the encoder's hierarchy; with the uniform schedule (or the Gaussian kernel)
 * it is default_base_h_over_spacing x R's mean spacing, one sampling.
 *
 * Output: the kept indices in increasing index order (getSelectionOrder() has the base points in
 * the order they were chosen). With setNegative(true) the kept points are the other points of R.
 * Non-finite points are never kept; they go to the removed indices in both modes, so that kept plus
 * removed is the set of the filter's indices. On bad input (empty cloud, fewer than 3 finite points,
 * h or epsilon out of range, h not derivable) one PCL_ERROR is printed, getErrorMessage() holds it and
 * nothing is kept.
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

  /** \brief Gaussian width h of the planes, also the radius of the inner ball of Eq. (5) and the
   * exclusion radius of the base points (the search radius is cutoff x h). 0 (the default) derives it:
   * with the local schedule the encoder's width at the base scale its check chooses (see the class),
   * with the uniform one default_base_h_over_spacing x estimatePointSpacing(R); see getUsedGaussianWidth(). */
  void setGaussianWidth (double h) { width_ = h; }
  double getGaussianWidth () const { return width_; }
  /** \brief The h of the last run (0 before a run or after a failure). */
  double getUsedGaussianWidth () const { return statistics_.h; }
  /** \brief Old names of setGaussianWidth, getGaussianWidth and getUsedGaussianWidth, kept for one release. */
  [[deprecated ("use setGaussianWidth")]] void setSearchRadius (double h) { setGaussianWidth (h); }
  [[deprecated ("use getGaussianWidth")]] double getSearchRadius () const { return getGaussianWidth (); }
  [[deprecated ("use getUsedGaussianWidth")]] double getUsedSearchRadius () const { return getUsedGaussianWidth (); }

  /** \brief How a derived h is chosen (default codec::LevelSchedule::Local, the encoder's; Uniform: one
   * global h, default_base_h_over_spacing x R's mean spacing, as before the local schedule). */
  void setLevelSchedule (codec::LevelSchedule schedule) { schedule_ = schedule; }
  codec::LevelSchedule getLevelSchedule () const { return schedule_; }
  /** \brief The base scale of the last run (codec::EncoderOptions::base_scale): the one the local
   * schedule's check chose, else 1 (0 after a failure). */
  double getUsedBaseScale () const { return used_base_scale_; }
  /** \brief How the local schedule's unquantized refinement of the chosen base set covered R (the
   * base-scale check's measure); zeros when no check ran. */
  const refine::Coverage& getBaseScaleCoverage () const { return coverage_; }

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
   * (nothing is kept). The local schedule's base-scale check samples once per scale it tries: the
   * count then starts again from 0. */
  void setProgressCallback (const ProgressCallback& progress) { progress_ = progress; }

  /** \brief The base points of the last run in the order they were chosen: the selection pass's
   * acceptances, then the coverage pass's additions (also in negative mode). */
  const pcl::Indices& getSelectionOrder () const { return selection_order_; }

  const PPSSBaseSamplerStatistics& getStatistics () const { return statistics_; }
  /** \brief Why the last run kept nothing, "[pcl_ppss::PPSSBaseSampler::applyFilter] ..." (empty after a
   * success). */
  const std::string& getErrorMessage () const { return error_; }

protected:
  using pcl::FilterIndices<PointT>::applyFilter;
  using pcl::FilterIndices<PointT>::input_;
  using pcl::FilterIndices<PointT>::indices_;
  using pcl::FilterIndices<PointT>::negative_;
  using pcl::FilterIndices<PointT>::removed_indices_;
  using pcl::FilterIndices<PointT>::extract_removed_indices_;
  using pcl::Filter<PointT>::filter_name_;
  using pcl::Filter<PointT>::getClassName;

  /** \brief Fills \a indices with the kept points (see the class description). */
  void applyFilter (pcl::Indices& indices) override;

  /** \brief The base set in selection order into selection_order_ (refine::selectBaseSet over R);
   * false (after a PCL_ERROR) on bad input or cancellation. */
  bool selectBase ();
  /** \brief The base set of the local schedule's derived h (codec::selectLocalBaseSet) into \a chosen. */
  bool selectLocalBase (const pcl::PointCloud<pcl::PointXYZ>::Ptr& positions,
                        const refine::BaseSelectionOptions& options, std::vector<std::size_t>& chosen,
                        std::string& error);
  /** \brief R: the distinct finite points of the filter's indices, in increasing index order (their
   * input indices); the others are counted in statistics_.non_finite. */
  pcl::Indices referenceIndices ();
  /** \brief Records \a reason in getErrorMessage() and prints it with PCL_ERROR. */
  void setError (const char* method, const std::string& reason);

  double width_ = 0.0;
  codec::LevelSchedule schedule_ = codec::LevelSchedule::Local;
  double used_base_scale_ = 0.0;
  refine::Coverage coverage_;
  double max_normal_deviation_ = 0.01;
  std::uint64_t seed_ = 0x5eed;
  bool coverage_pass_ = true;
  double cutoff_ = 3.0;
  mls::WeightKernel kernel_ = mls::WeightKernel::Compact;
  unsigned int threads_ = 0;
  ProgressCallback progress_;
  pcl::Indices selection_order_;
  PPSSBaseSamplerStatistics statistics_;
  std::string error_;
};

} // namespace pcl_ppss

#ifdef PCL_NO_PRECOMPILE
#include <pcl_ppss/impl/ppss_base_sampler.hpp>
#endif
