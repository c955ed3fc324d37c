// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file adaptive_refinement.h
 * \brief More levels beyond a finished hierarchy, by reference-free MLS upsampling, only where a
 * target-spacing function asks for them (view-dependent level of detail, a region, curvature).
 */
#pragma once

#include <pcl_ppss/common/progress.h>
#include <pcl_ppss/mls/curvature_field.h>
#include <pcl_ppss/mls/mls_parameters.h>
#include <pcl_ppss/pcl_ppss_export.h>
#include <pcl_ppss/refine/hierarchy.h>
#include <pcl_ppss/refine/level_schedule.h>
#include <pcl_ppss/refine/target_spacing.h>

#include <string>
#include <vector>

namespace pcl_ppss {
namespace refine {

/** \brief The extra levels and where they go. */
struct AdaptiveOptions
{
  int levels = 0;               ///< extra steps after the hierarchy's last level (0: none)
  TargetSpacing target_spacing; ///< where to refine; empty: everywhere (uniform upsampling)
  /** \brief At most this many points in all (BuildOptions::max_points: the last level that does not fit
   * keeps the points the target wants most); 0: no limit. Never drops a point of the input hierarchy. */
  std::size_t max_points = 0;
  /** \brief (rho, h) of the extra steps; empty: the hierarchy's last step halved again at each step. */
  std::vector<LevelParameters> schedule;
  mls::MLSParameters mls;   ///< degree, cutoff, plane rounds (h: each step's own)
  double final_width = 0.0; ///< width of the output normals' and curvatures' surface; 0: none
  CurvatureField curvature_field = CurvatureField::SurfaceVariation;
  unsigned int threads = 0;
  ProgressCallback progress;
};

/** \brief \a in followed by \a options.levels steps of reference-free refinement (Sec. 4.1 with
 * Delta = 0) whose candidates are kept only where the target spacing asks for them (refinesAt).
 *
 * This is where a codec's stream is refined adaptively: its coded levels must be decoded whole (the
 * candidates of a level depend on every point of the one before, so a decoder that skipped some would
 * lose its place in the symbols), while the levels beyond them carry no data and may follow any density
 * the viewer chooses. Decoding fewer coded levels (a coarser, cheaper P_k) and refining adaptively
 * beyond is how a stream is decoded to a view or a point budget.
 * \return false (\a error set) on a malformed hierarchy or schedule, or when cancelled */
PCL_PPSS_EXPORT bool refineAdaptively (const Hierarchy& in, const AdaptiveOptions& options, Hierarchy& out,
                                       std::string& error);

} // namespace refine
} // namespace pcl_ppss
