// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/common/thread_count.h>
#include <pcl_ppss/mls/gather_neighbourhood.h>
#include <pcl_ppss/mls/mls_parameters.h>
#include <pcl_ppss/mls/neighbour_index.h>
#include <pcl_ppss/mls/point_spacing.h>
#include <pcl_ppss/mls/reference_plane.h>
#include <pcl_ppss/refine/base_selection.h>

#include <pcl/common/point_tests.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pcl_ppss {
namespace refine {

namespace {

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

/** \brief Fewest points of Q_i for a plane test: what a linear fit accepts. */
constexpr std::size_t minimum_q_points = static_cast<std::size_t> (mls::MLSParameters::minimumNeighbours (1));

/** \brief The plane test of Sec. 4.2 at \a r: H_R(r) of the points of R within cutoff * h against
 * H_Q(r) of the same points without those within h (Eq. 5). Pure: depends on R and the parameters only. */
BaseTest
testBasePoint (const mls::NeighbourIndex<pcl::PointXYZ>& search, const Eigen::Vector3d& r,
               const mls::MLSParameters& params, double epsilon, BaseTestScratch& scratch)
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

/** \brief The state of one selection: R, its search, the visiting order and what is forbidden. */
struct Selection
{
  const pcl::PointCloud<pcl::PointXYZ>& cloud;
  const mls::NeighbourIndex<pcl::PointXYZ>& search;
  const mls::MLSParameters& params;
  const BaseSelectionOptions& options;
  std::vector<std::size_t> order;       ///< the visiting order: indices into R
  std::vector<std::uint8_t> forbidden;  ///< per point of R: within h of a base point
  std::vector<BaseTestScratch> scratch; ///< one per thread
  std::vector<std::size_t>& chosen;
  BaseSelectionStatistics& statistics;

  Eigen::Vector3d positionOf (std::size_t k) const { return cloud[k].getVector3fMap ().cast<double> (); }

  /** \brief Make \a k a base point: forbid every point of R within h of it (r_k included). */
  void admit (std::size_t k)
  {
    chosen.push_back (k);
    search.forEachWithin (positionOf (k), params.h, scratch[0].search, [this] (std::size_t j) { forbidden[j] = 1; });
  }
};

/** \brief The next up to \a batch_size still-allowed points of the visiting order from \a cursor on. */
void
collectBatch (Selection& s, std::size_t& cursor, std::size_t batch_size, std::vector<std::size_t>& batch)
{
  batch.clear ();
  while (cursor < s.order.size () && batch.size () < batch_size)
  {
    const std::size_t k = s.order[cursor++];
    ++s.statistics.visited;
    if (!s.forbidden[k])
      batch.push_back (k);
  }
}

/** \brief The plane tests of a batch, in parallel (pure, so speculative: some are discarded). */
void
testBatch (Selection& s, const std::vector<std::size_t>& batch, std::vector<BaseTest>& outcomes)
{
  const auto count = static_cast<std::ptrdiff_t> (batch.size ());
  const int threads = static_cast<int> (s.scratch.size ());
  s.statistics.speculative_tests += batch.size ();
#pragma omp parallel for num_threads(threads) schedule(dynamic, 4)
  for (std::ptrdiff_t b = 0; b < count; ++b)
  {
#ifdef _OPENMP
    BaseTestScratch& mine = s.scratch[static_cast<std::size_t> (omp_get_thread_num ())];
#else
    BaseTestScratch& mine = s.scratch[0];
#endif
    outcomes[static_cast<std::size_t> (b)] = testBasePoint (
      s.search, s.positionOf (batch[static_cast<std::size_t> (b)]), s.params, s.options.max_normal_deviation, mine);
  }
}

/** \brief The batch's decisions in visiting order, as the sequential rule takes them.
 * \return the wasted tests: points forbidden by an acceptance earlier in the same batch */
std::size_t
applyBatch (Selection& s, const std::vector<std::size_t>& batch, const std::vector<BaseTest>& outcomes)
{
  std::size_t wasted = 0;
  for (std::size_t b = 0; b < batch.size (); ++b)
  {
    const std::size_t k = batch[b];
    if (s.forbidden[k])
    {
      ++wasted; // the sequential rule never tests it
      continue;
    }
    ++s.statistics.tested;
    if (outcomes[b] == BaseTest::Deviates)
      ++s.statistics.rejected_deviation;
    else if (outcomes[b] == BaseTest::Degenerate)
      ++s.statistics.rejected_degenerate;
    else
    {
      ++s.statistics.accepted;
      s.admit (k);
    }
  }
  return wasted;
}

/** \brief The selection pass (Sec. 4.2): batches of speculative tests, decided in order.
 * \return false when cancelled by the progress callback */
bool
selectionPass (Selection& s)
{
  // The batch bounds the speculation: tests of points that an earlier acceptance of the same batch
  // forbids are wasted. Late in the pass the allowed points crowd into small gaps and more are, so the
  // batch halves when over 1/8 of its tests were wasted and doubles when under 1/32 were (what that
  // saves: docs/DESIGN.md 3). The batch size depends on the
  // decisions only, never on the threads, and the result depends on neither.
  constexpr std::size_t min_batch = 16, max_batch = 256;
  std::size_t batch_size = max_batch;
  std::vector<std::size_t> batch;
  batch.reserve (max_batch);
  std::vector<BaseTest> outcomes (max_batch);
  std::size_t cursor = 0;
  while (cursor < s.order.size ())
  {
    collectBatch (s, cursor, batch_size, batch);
    testBatch (s, batch, outcomes);
    const std::size_t wasted = applyBatch (s, batch, outcomes);
    if (8 * wasted > batch.size ())
      batch_size = std::max (min_batch, batch_size / 2);
    else if (32 * wasted < batch.size ())
      batch_size = std::min (max_batch, 2 * batch_size);
    if (s.options.progress && !s.options.progress (cursor, s.order.size ()))
      return false;
  }
  return true;
}

/** \brief The coverage pass (docs/DESIGN.md 3): admit, in visiting order, what is still farther than h
 * from every base point. */
void
coveragePass (Selection& s)
{
  for (const std::size_t k : s.order)
    if (!s.forbidden[k])
    {
      ++s.statistics.coverage_added;
      s.admit (k);
    }
}

/** \brief h from the options, or derived from R's spacing; 0 when it cannot be derived. */
double
neighbourhoodSize (const pcl::PointCloud<pcl::PointXYZ>& reference, const BaseSelectionOptions& options)
{
  if (options.h != 0.0)
    return options.h;
  const double h = default_base_h_over_spacing * mls::estimatePointSpacing (reference, options.threads);
  return std::isfinite (h) && h > 0.0 ? h : 0.0;
}

/** \brief Empty when R can be selected from, else why not. */
std::string
checkReference (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference)
{
  const std::size_t size = reference ? reference->size () : 0;
  if (size < 3)
    return "The filter's indices hold " + std::to_string (size) + " finite points; at least 3 are needed.";
  for (const auto& p : *reference)
    if (!pcl::isFinite (p))
      return "The reference set has a non-finite point; remove it first.";
  return {};
}

} // namespace

std::string
checkBaseSelectionOptions (const BaseSelectionOptions& options)
{
  char message[160];
  if (!(options.max_normal_deviation >= 0.0 && options.max_normal_deviation <= 1.0))
    std::snprintf (message, sizeof (message), "The maximum normal deviation epsilon = %g must be in [0, 1].",
                   options.max_normal_deviation);
  else if (!(std::isfinite (options.cutoff) && options.cutoff > 1.0))
    std::snprintf (message, sizeof (message), "The cutoff = %g must be a finite number > 1.", options.cutoff);
  else if (!(std::isfinite (options.h) && options.h >= 0.0))
    std::snprintf (message, sizeof (message), "The search radius h = %g must be > 0 (or 0 to derive it from the data).",
                   options.h);
  else
    return {};
  return message;
}

BaseSelectionStatus
selectBaseSet (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference, const BaseSelectionOptions& options,
               std::vector<std::size_t>& selection, BaseSelectionStatistics& statistics, std::string& error)
{
  selection.clear ();
  statistics = BaseSelectionStatistics ();
  if ((error = checkBaseSelectionOptions (options)), !error.empty ())
    return BaseSelectionStatus::InvalidOptions;
  if ((error = checkReference (reference)), !error.empty ())
    return BaseSelectionStatus::TooFewPoints;
  statistics.reference_points = reference->size ();
  mls::MLSParameters params;
  params.h = neighbourhoodSize (*reference, options);
  if (params.h == 0.0)
  {
    error = "Cannot derive h: R has fewer than 9 finite points or no extent. Set it with setGaussianWidth().";
    return BaseSelectionStatus::NoSpacing;
  }
  params.cutoff = options.cutoff;
  params.kernel = options.kernel;
  // The selection's neighbour search over R: a cell grid for the compact kernel (every point, non-finite
  // ones too: forEachWithin's indices are into R), PCL's kd-tree for the Gaussian (format 1's encoder).
  const mls::NeighbourIndex<pcl::PointXYZ> search (reference, params.kernel, params.searchRadius ());
  Selection s{*reference,
              search,
              params,
              options,
              seededPermutation (reference->size (), options.seed),
              std::vector<std::uint8_t> (reference->size (), 0),
              std::vector<BaseTestScratch> (static_cast<std::size_t> (pcl_ppss::threadCount (options.threads))),
              selection,
              statistics};
  if (!selectionPass (s))
  {
    selection.clear ();
    error = "Cancelled by the progress callback.";
    return BaseSelectionStatus::Cancelled;
  }
  if (options.coverage_pass)
    coveragePass (s);
  statistics.h = params.h;
  return BaseSelectionStatus::Ok;
}

} // namespace refine
} // namespace pcl_ppss
