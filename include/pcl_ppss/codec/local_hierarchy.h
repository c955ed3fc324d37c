// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file local_hierarchy.h
 * \brief The encoder's hierarchy without quantization (docs/DESIGN.md 5.1 and 8): the local schedule,
 * the derived widths and the base-scale check, as the PCL classes PPSSBaseSampler and PPSSRefiner build
 * them by default. The encoder derives its schedule, its map and its widths of S_R with the same
 * functions (codec/detail/local_schedule.h); only the quantization (the base grid, the displacements)
 * is the encoder's alone.
 */
#pragma once

#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/mls/cell_grid.h>
#include <pcl_ppss/pcl_ppss_export.h>
#include <pcl_ppss/refine/base_selection.h>
#include <pcl_ppss/refine/coverage.h>
#include <pcl_ppss/refine/refinement.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace codec {

/** \brief R as the local schedule reads it, prepared once per cloud (prepareLocalReference): what
 * the encoder measures of R before any base scale. As the encoder's, every position is relative to R's
 * box corner (the spacing map's lattice and the candidates' dither are anchored there). */
struct LocalReference
{
  pcl::PointCloud<pcl::PointXYZ>::ConstPtr cloud;    ///< R relative to origin, in R's order
  Eigen::Vector3d origin = Eigen::Vector3d::Zero (); ///< R's box corner
  double diagonal = 0.0;                             ///< R's box diagonal D
  double spacing = 0.0;                              ///< mls::estimateSurfaceSpacing (R)
  double noise = 0.0;                                ///< R's relative noise (narrowestReferenceWidth)
  std::shared_ptr<const mls::CellGrid> grid;         ///< the grid over R of the encoder's measures of R
  refine::CoverageSites coverage;                    ///< R's side of the base-scale check (may be empty)
};

/** \brief R's spacing, grid, noise and (with \a with_coverage) the coverage sites of the base-scale
 * check, as the encoder takes them. False (\a error set) for fewer than 16 points, a non-finite point,
 * no extent or no spacing. */
PCL_PPSS_EXPORT bool prepareLocalReference (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference,
                                            unsigned int threads, bool with_coverage, LocalReference& prepared,
                                            std::string& error);

/** \brief The base sampler's width at base scale \a scale: default_base_width_over_spacing x R's
 * spacing x \a scale (the encoder's baseWidthOf). */
PCL_PPSS_EXPORT double localBaseWidth (double spacing, double scale);

/** \brief rho_0 at base scale \a scale: default_rho0_over_spacing x R's spacing x \a scale. */
PCL_PPSS_EXPORT double localFirstInterval (double spacing, double scale);

/** \brief What a caller may fix of the local schedule; zeros (and levels -1) derive a value as the
 * encoder does. */
struct LocalScheduleRequest
{
  int levels = -1; ///< refinement steps; -1: localLevelCount of the base set's codes
  double h0 = 0.0; ///< h_0; 0: 2 x the base set's spacing without far points
  /** \brief rho_0; 0: localFirstInterval (R's spacing, base_scale), or h_0 / 4 where that is not below
   * h_0 (a base set far denser than a base sampler's, such as R itself). */
  double rho0 = 0.0;
  double base_scale = 1.0;      ///< the base scale the base set was sampled at
  double error_abs = 0.0;       ///< the displacements' error e D of the width ladder; 0: none (narrowest)
  double reference_width = 0.0; ///< one width of S_R; 0: referenceWidthFor R's local spacing
  unsigned int threads = 0;
};

/** \brief The local schedule's refinement of \a base (relative to R's box corner) towards R, as the
 * encoder sets it up: the halving
 * schedule from (rho_0, h_0) over the derived levels, R's spacing map at the base points as the target
 * (settled points not projected, thinning after packing, local widths of S_{P_i}) and the width of S_R
 * from R's local spacing. Fills the schedule and those fields of \a settings (the others are kept).
 * False (\a error set) for fewer than 3 base points or a schedule that is not valid. */
PCL_PPSS_EXPORT bool localRefinementSettings (const pcl::PointCloud<pcl::PointXYZ>& base,
                                              const LocalReference& reference, const LocalScheduleRequest& request,
                                              refine::RefinementSettings& settings, std::string& error);

/** \brief refine::refineBaseSet of \a base (in R's own coordinates) towards R with the local schedule
 * (localRefinementSettings of \a request over \a settings), relative to R's box corner as the encoder
 * refines, the result moved back to R's coordinates. A target spacing in \a settings replaces R's map
 * (it is asked at positions in R's coordinates); the positions a displacement hook sees are relative
 * to the corner. */
PCL_PPSS_EXPORT bool refineLocally (const pcl::PointCloud<pcl::PointXYZ>& base,
                                    const std::vector<Eigen::Vector3f>& orientation, const LocalReference& reference,
                                    const LocalScheduleRequest& request, refine::RefinementSettings settings,
                                    refine::RefinementRun& run, refine::Hierarchy& out, std::string& error);

/** \brief The base scale a base set of R was sampled at: the coarsest of the base-scale search's
 * scales (1, 2^(-1/3), ..., max_base_scale_steps of them) whose localBaseWidth is below the base
 * set's closest pair (base points are more than the width apart, and a packing of more than a few
 * points has a pair within a few percent of it); 1 when every width reaches the closest pair (a base
 * set packed tighter than the search's finest). */
PCL_PPSS_EXPORT double baseScaleOfBaseSet (const pcl::PointCloud<pcl::PointXYZ>& base, double spacing);

/** \brief The encoder's base set and its base-scale check without quantization: R's base set at scale
 * 1 (refine::selectBaseSet of R relative to its box corner with \a sampler, its h replaced by
 * localBaseWidth), refined as
 * localRefinementSettings asks with unquantized displacements, measured (refine::measureCoverage) and,
 * while it falls short (least_point_ratio, most_hole_share), sampled again a third of an octave finer,
 * at most max_base_scale_steps times. \a reference needs its coverage sites.
 * \param[out] base_indices the base set's indices into R, in the order the sampler chose them (the
 * encoder, and the check, refine them in increasing order)
 * \param[out] scale the base scale chosen
 * \param[out] coverage the coverage of the chosen scale's refinement
 * \param[out] statistics the sampler's counts at that scale */
PCL_PPSS_EXPORT bool selectLocalBaseSet (const LocalReference& reference, const refine::BaseSelectionOptions& sampler,
                                         std::vector<std::size_t>& base_indices, double& scale,
                                         refine::Coverage& coverage, refine::BaseSelectionStatistics& statistics,
                                         std::string& error);

} // namespace codec
} // namespace pcl_ppss
