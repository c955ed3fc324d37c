// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file hierarchy_steps.h
 * \brief The level-by-level builder's state and its stages (refine/hierarchy_builder.h): what a build
 * and one of its steps share, steps 1 and 2 (src/refine/candidate_acceptance.cpp: the candidates and
 * their acceptance) and steps 3 to 5 (src/refine/candidate_insertion.cpp: projection, displacement,
 * placement); src/refine/hierarchy_builder.cpp runs them.
 * Internal to the refinement, not API: not installed.
 */
#pragma once

#include <pcl_ppss/common/progress.h>
#include <pcl_ppss/common/thread_count.h>
#include <pcl_ppss/mls/mls_parameters.h>
#include <pcl_ppss/mls/neighbour_index.h>
#include <pcl_ppss/mls/mls_projection.h>
#include <pcl_ppss/refine/candidates.h>
#include <pcl_ppss/refine/hierarchy_builder.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <chrono>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace refine {
namespace detail {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Index = mls::NeighbourIndex<pcl::PointXYZ>;

/** A candidate that passed everything decided from P alone (criteria 1 against P, and 2). */
struct Survivor
{
  Eigen::Vector3d position;
  std::size_t parent;
  double priority; ///< target x 2^-u (1 x 2^-u without a target): smaller is wanted more (point budget only)
  double target;   ///< the target spacing there (1 without a target)
  double dither;   ///< u
};

/** Per-thread buffers: nothing is allocated per point once they are warm. */
struct Scratch
{
  mls::Neighbourhood neighbours;
  mls::Neighbourhood reference_neighbours;
  mls::SearchScratch search;
  std::vector<Candidate> candidates;
  std::vector<Eigen::Vector2d> plane_coordinates;
  std::vector<Eigen::Vector2d> hull_points;
  std::vector<std::size_t> near; ///< step 1: the neighbours that a candidate can meet
  std::vector<double> distances;
};

struct StepCounters
{
  std::size_t source_failures = 0, candidates = 0, rejected_distance = 0, rejected_hull = 0, rejected_lift = 0,
              rejected_density = 0, settled = 0;
  void add (const StepCounters& o)
  {
    settled += o.settled;
    source_failures += o.source_failures;
    candidates += o.candidates;
    rejected_distance += o.rejected_distance;
    rejected_hull += o.rejected_hull;
    rejected_lift += o.rejected_lift;
    rejected_density += o.rejected_density;
  }
};

/** Reports progress in thousandths of the whole build; false when the caller cancels. */
class Progress
{
public:
  Progress (const ProgressCallback& callback, std::size_t stages) : callback_ (callback), total_ (1000 * stages) {}
  bool report (std::size_t stage, double fraction) const
  {
    return ProgressSpan (callback_, 1000 * stage, 1000 * (stage + 1), total_).fraction (fraction);
  }

private:
  const ProgressCallback& callback_;
  std::size_t total_;
};

/** How the displacements towards R are measured at one level. */
struct ReferenceFit
{
  mls::MLSParameters level;     ///< the level's fits (h_i)
  mls::MLSParameters reference; ///< the fits to R (reference_width)
  double coarse_radius = 0.0;   ///< R's neighbours of the centring fit
  bool interpolate = false;     ///< BuildOptions::interpolate_reference
};

/** What the stages of a build share: the growing point set (P_0, then P_1, ...: the levels in order),
 * its points' latest normals, R's index and the output. */
struct BuildState
{
  BuildState (const BuildOptions& o, Hierarchy& h, std::string& e)
    : options (o), out (h), error (e), progress (o.progress, o.schedule.size () + (o.final_width > 0.0 ? 1 : 0)),
      threads (threadCount (o.threads))
  {}
  /** Sets the error "cancelled" and returns false. */
  bool cancelled () const
  {
    error = "cancelled";
    return false;
  }

  const BuildOptions& options;
  Hierarchy& out;
  std::string& error;
  Progress progress;
  int threads;
  Cloud::Ptr points;                        ///< P_i, in level order
  std::vector<Eigen::Vector3f> orientation; ///< of every point: a direction its next normal agrees with
  std::vector<Eigen::Vector3f> fit_normals; ///< fit_normals: every point's latest surface normal
  std::vector<float> fit_curvatures;        ///< fit_normals: and its curvature
  std::unique_ptr<Index> reference;         ///< R, null without a reference
};

/** One step's parameters and its index of P_i: what every stage of the step reads. */
struct StepState
{
  std::size_t step = 0;
  LevelParameters level;        ///< (rho_i, h_i)
  double reference_width = 0.0; ///< the h of S_R at this step
  mls::MLSParameters params;    ///< the level's fits (h_i, no settling)
  ReferenceFit fit_to_reference;
  std::size_t source_count = 0; ///< |P_i|
  std::unique_ptr<Index> tree;  ///< P_i
  std::vector<double> widths;   ///< local widths: each projected point's h (step 1); empty: h_i everywhere
  double mean_spacing = 0.0;    ///< P_i's, with local widths
  std::chrono::steady_clock::time_point start;
};

/** Points and candidates are handled in groups of this many, so that only one group's survivors or
 * projections are held (the order, and so the result, is that of one pass over all). */
constexpr std::size_t stage_group = std::size_t (1) << 14;

/** R's neighbours of the centring fit (see stepParameters): within h + the fine fit's radius for the
 * compact kernel, the level's full radius for the Gaussian (format 1's encoder). */
double coarseRadius (const mls::MLSParameters& level, const mls::MLSParameters& reference);

/** Steps 1 and 2, group by group of points of P_i in point order: the candidates accepted, in
 * acceptance order. False when cancelled. */
bool acceptCandidates (BuildState& b, StepState& st, std::vector<Survivor>& accepted, StepCounters& counters);

/** Step 2 with a point budget: the accepted candidates wanted most (smallest priority; ties in
 * acceptance order), as many as fit; the priority ranks like refinesAt, so the cut is a dithered band
 * too. Returns how many were dropped. */
std::size_t keepWantedMost (std::size_t max_points, std::size_t source_count, std::vector<Survivor>& accepted);

/** Steps 3 to 5, group by group of accepted candidates in acceptance order (the projections read P_i
 * only, never the points placed so far). Fills stats' insertion counts; false when cancelled or when
 * the hook fails. */
bool insertAccepted (BuildState& b, const StepState& st, const std::vector<Survivor>& accepted, LevelStatistics& stats);

} // namespace detail
} // namespace refine
} // namespace pcl_ppss
