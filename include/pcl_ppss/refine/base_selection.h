// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file base_selection.h
 * \brief The base point set P_0 of a progressive point set surface (Fleishman et al. 2003, Sec. 4.2)
 * over a plain PointXYZ cloud R: the non-template core behind PPSSBaseSampler, and what the codec
 * samples its base set with.
 */
#pragma once

#include <pcl_ppss/common/progress.h>
#include <pcl_ppss/mls/weight_kernel.h>
#include <pcl_ppss/pcl_ppss_export.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace pcl_ppss {
namespace refine {

/** \brief The default neighbourhood size h of the base set: four times the mean point spacing
 * (mls::estimatePointSpacing). Base points are more than h apart and (with the coverage pass) every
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

/** \brief Everything that shapes a base set (PPSSBaseSampler's setters, same defaults). */
struct BaseSelectionOptions
{
  /** \brief Gaussian width h of the planes, also the radius of the inner ball of Eq. (5) and the
   * exclusion radius of the base points; 0 derives it:
   * default_base_h_over_spacing x mls::estimatePointSpacing (R). */
  double h = 0.0;
  double max_normal_deviation = 0.01; ///< epsilon, as 1 - |<n_R, n_Q>|, in [0, 1]
  std::uint64_t seed = 0x5eed;        ///< seed of the visiting order (seededPermutation)
  bool coverage_pass = true;          ///< admit what the selection pass left farther than h from P_0
  double cutoff = 3.0;                ///< planes use the points within cutoff * h (> 1)
  mls::WeightKernel kernel = mls::WeightKernel::Compact;
  unsigned int threads = 0;  ///< 0: OpenMP's default; the result never depends on it
  ProgressCallback progress; ///< (visited, |R|) after every batch; false cancels
};

/** \brief What one selection did. The counts do not depend on the number of threads. */
struct BaseSelectionStatistics
{
  std::size_t reference_points = 0;    ///< |R|: distinct finite points of the filter's indices
  std::size_t non_finite = 0;          ///< indices of non-finite (or out-of-range) points, left out of R
  std::size_t visited = 0;             ///< points of R walked over by the selection pass (|R| unless cancelled)
  std::size_t tested = 0;              ///< visited points still allowed at their turn: their planes were compared
  std::size_t accepted = 0;            ///< tested points that passed the normal test: the paper's P_0
  std::size_t rejected_deviation = 0;  ///< tested points whose normals deviate by more than epsilon
  std::size_t rejected_degenerate = 0; ///< tested points with too few points in Q_i or a degenerate plane
  std::size_t coverage_added = 0;      ///< points admitted by the coverage pass
  std::size_t speculative_tests = 0;   ///< plane tests run, with those discarded (see selectBaseSet)
  double h = 0.0;                      ///< the neighbourhood size h used
};

/** \brief How a selection ended. */
enum class BaseSelectionStatus : std::uint8_t
{
  Ok,
  InvalidOptions, ///< epsilon, cutoff or h out of range
  TooFewPoints,   ///< R has fewer than 3 points, or a non-finite one
  NoSpacing,      ///< h = 0 and R has no usable spacing (fewer than 9 points, or no extent)
  Cancelled       ///< the progress callback returned false
};

/** \brief The base set P_0 of \a reference (selection pass and coverage pass, as
 * PPSSBaseSampler describes them; Sec. 4.2).
 *
 * R's points are visited in the order seededPermutation (|R|, seed). A point still allowed is
 * tested (the normals of H_R and H_Q, Eq. 1 and 5); an accepted one forbids every point within h.
 * The tests run speculatively in parallel on batches; the decisions are applied in visiting order,
 * so the result is the sequential rule's, bit-identical for any thread count.
 * \param[in] reference R: finite points only (the search runs over all of it)
 * \param[in] options h, epsilon, seed, kernel, threads, progress
 * \param[out] selection the indices into R of the base points in the order chosen (the selection
 *             pass's, then the coverage pass's); empty unless Ok
 * \param[out] statistics the counts (h is 0 unless Ok)
 * \param[out] error what is wrong, unless Ok
 */
PCL_PPSS_EXPORT BaseSelectionStatus selectBaseSet (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference,
                                                   const BaseSelectionOptions& options,
                                                   std::vector<std::size_t>& selection,
                                                   BaseSelectionStatistics& statistics, std::string& error);

/** \brief Empty when \a options are in range, else why not (what selectBaseSet reports as
 * InvalidOptions). */
PCL_PPSS_EXPORT std::string checkBaseSelectionOptions (const BaseSelectionOptions& options);

} // namespace refine
} // namespace pcl_ppss
