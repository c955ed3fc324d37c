// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file hierarchy_builder.h
 * \brief The refinement operator of Sec. 4.1 applied level after level: P_0 -> P_1 -> ... -> P_L,
 * each inserted point displaced towards the reference's MLS surface by one scalar (Eq. 4, 6).
 */
#pragma once

#include <pcl_ppss/common/progress.h>
#include <pcl_ppss/mls/curvature_field.h>
#include <pcl_ppss/mls/mls_parameters.h>
#include <pcl_ppss/pcl_ppss_export.h>
#include <pcl_ppss/refine/hierarchy.h>
#include <pcl_ppss/refine/level_schedule.h>
#include <pcl_ppss/refine/target_spacing.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace refine {

/** \brief Everything that shapes a hierarchy. */
struct BuildOptions
{
  /** \brief Degree, cutoff, plane rounds and tolerances of every projection; \c h is ignored (each
   * level has its own, and so does the reference). */
  mls::MLSParameters mls;
  /** \brief One entry per refinement step. */
  std::vector<LevelParameters> schedule;
  /** \brief Gaussian width of the fits g_R to the reference: the h of S_R (PPSSRefiner derives it from
   * R's spacing). 0 uses each level's h_i, which smooths R as much as P_i and leaves the coarse levels'
   * points on a smoothed R for good (docs/DESIGN.md 4). */
  double reference_width = 0.0;
  /** \brief A local width of S_R: when set, the fits to R for a candidate on S_P at x use
   * reference_width_at (x) instead of reference_width (where it returns a value > 0). Encoder side only (a
   * decoder has no R), so it may follow R's own density: a codec sets R's local spacing there. */
  std::function<double (const Eigen::Vector3d&)> reference_width_at;
  /** \brief Displace toward R's points themselves: g_R(0,0) is replaced by the height of the
   * piecewise-linear interpolant of R's points of the fit (mls::interpolatedHeight) where one covers
   * the candidate and lies within the reference width of g_R(0,0). Encoder side only; the finest rung
   * of a codec's rate-distortion ladder (docs/DESIGN.md 5.1). */
  bool interpolate_reference = false;
  /** \brief Width of S_{P_L} for the output normals and curvatures (one more projection of every
   * point, positions unchanged); 0 skips it (normals are then the reference planes'). */
  double final_width = 0.0;
  /** \brief With final_width > 0 and at least one step: each point's normal and curvature are taken
   * from its latest projection in the steps (the surface normal of g_P and curvature_field there: a
   * point of P_{L-1} from its projection onto S_{P_{L-1}}, an inserted point from its own), and the
   * final projection is not done (format 8, docs/DESIGN.md 4). False: the final projection. */
  bool fit_normals = false;
  CurvatureField curvature_field = CurvatureField::SurfaceVariation;
  unsigned int threads = 0;           ///< 0: OpenMP's default; results never depend on it
  DisplacementHook displacement_hook; ///< empty: place each point with Delta itself
  /** \brief Adaptive refinement: a step of interval rho keeps only the candidates where the target
   * spacing asks for it (refinesAt, see TargetSpacing); empty (the default): every candidate. */
  TargetSpacing target_spacing;
  /** \brief With a target spacing: a point p of P_i whose own target is at least this x rho_i is not
   * projected in step 1 (it is settled: no candidate of its disc would refine unless the target fell
   * by this factor / 2 within h_i). For slowly varying targets (a codec's SpacingMap); 0 (the
   * default): every point is projected. */
  double settled_ratio = 0.0;
  /** \brief With a target spacing: test it after step 2's packing instead of before (refinesAt).
   * A packed candidate is kept when its dither u is below ((2 rho / t)^2 - 1) / 3, so that the level's
   * density follows 1 / t^2 between the step's spacing and the one before. Tested before packing, the
   * dropped candidates' places are taken by their neighbours and the density stays nearly full up
   * to t = 2 rho. False (the default): before, as refinesAt says. */
  bool thin_after_packing = false;
  /** \brief Local widths: a point p of P_i is projected with h_i x s(p) / s (s(p) P_i's spacing at p from
   * its refine::local_spacing_neighbours nearest points, s 1.5 x P_i's mean spacing, within [h_i, 4 h_i]:
   * widened only, where P_i is clearly sparser than on average), and so are its disc and its candidates. A
   * function of P_i alone, so encoder and decoder agree. False (the default): h_i everywhere. */
  bool local_widths = false;
  /** \brief A point budget: no step takes the set beyond this many points; a step that would keeps
   * the accepted candidates wanted most (the smallest target x 2^-u, see refinesAt: a cut like a
   * finer target's; without a target, a uniform thinning), the steps after it add nothing. 0 (the
   * default): none. Not with a codec's hook: a decoder would not know which points were dropped. */
  std::size_t max_points = 0;
  ProgressCallback progress; ///< (done, total) in thousandths of the whole build
};

/** \brief Build the hierarchy from \a base, displacing towards \a reference when given.
 *
 * One step, for P = P_i with (rho, h) = schedule[i]:
 *  1. (parallel) each point p of P is projected onto S_P; its plane is sampled on the grid
 *     (a rho, b rho) within radius h and lifted by g_P(p) (generateCandidates); a candidate survives when no point of
 *     P is closer than rho and it lies inside the convex hull of the plane projections of the points of P
 *     within h of it (insideConvexHull) — both decided from p's neighbourhood, which contains them;
 *     with a target spacing, a candidate also needs refinesAt(target_spacing(a), rho, candidateDither(a, rho));
 *  2. (sequential, in point then grid order) a survivor is accepted when no accepted candidate is
 *     closer than rho (PointGridHash);
 *     with a point budget, only the accepted candidates wanted most that fit are kept;
 *  3. (parallel) each accepted a_j is projected onto S_P, giving H_P(a_j) and g_P; on that frame
 *     g_R is fitted to the reference points within cutoff * reference_width, and
 *     Delta = g_R(0,0) - g_P(0,0) (Eq. 4). When reference_width < h_i the fit is centred where a first fit
 *     at h_i puts R (S_P can lie farther from R than reference_width reaches; R's neighbours of q would then
 *     all be on one side). Delta is NaN ("no surface of R here") when |Delta| > h_i or the displaced
 *     point has no point of R within reference_width: over R's holes, or where S_P followed the wrong sheet
 *     of a part thinner than h_i;
 *  4. (sequential, acceptance order) the hook turns Delta into the displacement placed; NaN leaves the
 *     point out;
 *  5. the point q + g_P(0,0) n + displacement n (Eq. 6) is stored (in float, as every PCL cloud).
 * Every step reads only P_i and the reference, so the result is bit-identical for any thread count.
 *
 * \param[in] base P_0 (finite points only)
 * \param[in] base_orientation a direction each base normal should agree with (zero: none); same size as base
 * \param[in] reference R, or null for a pure MLS upsampler (Delta = 0)
 * \param[in] options the schedule and parameters
 * \param[out] out the hierarchy
 * \param[out] error why it failed, when it returns false
 * \return false on invalid options or input, or when cancelled
 */
PCL_PPSS_EXPORT bool buildHierarchy (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& base,
                                     const std::vector<Eigen::Vector3f>& base_orientation,
                                     const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference,
                                     const BuildOptions& options, Hierarchy& out, std::string& error);

/** \brief buildHierarchy one step at a time, for a decoder that refines each level as its data arrive:
 * start (), then step () once per level of the schedule, then finish (). buildHierarchy is this loop, so
 * the result is the same bit for bit; snapshot () gives, between steps, the hierarchy of the steps done
 * so far as buildHierarchy with the schedule's first steps () levels would give it (docs/DESIGN.md 5.9).
 * After a failure (false), only start () again is valid. */
class PCL_PPSS_EXPORT HierarchyStepper
{
public:
  HierarchyStepper ();
  ~HierarchyStepper ();
  HierarchyStepper (HierarchyStepper&&) noexcept;
  HierarchyStepper& operator= (HierarchyStepper&&) noexcept;

  /** \brief P_0 = \a base: buildHierarchy's input checks and set-up (its parameters). */
  bool start (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& base,
              const std::vector<Eigen::Vector3f>& base_orientation,
              const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference, const BuildOptions& options,
              std::string& error);
  /** \brief The steps done (0 after start (), the schedule's size when all are). */
  std::size_t steps () const;
  /** \brief The next step of the schedule: P_i -> P_{i+1}; false (\a error set) on failure, when cancelled,
   * or when every step is done. */
  bool step (std::string& error);
  /** \brief A copy of the hierarchy P_0..P_{steps ()} with the output geometry of a build whose schedule is
   * the first steps () levels and whose final width is \a final_width; the stepper is unchanged. */
  bool snapshot (double final_width, Hierarchy& out, std::string& error);
  /** \brief The output geometry (BuildOptions::final_width) and the hierarchy, moved into \a out: what
   * buildHierarchy returns. The stepper is then empty. */
  bool finish (Hierarchy& out, std::string& error);

private:
  struct State;
  std::unique_ptr<State> state_;
};

} // namespace refine
} // namespace pcl_ppss
