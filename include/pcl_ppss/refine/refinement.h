// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file refinement.h
 * \brief A whole refinement over plain PointXYZ clouds: the schedule and the options derived from a
 * refiner's settings, buildHierarchy, then the band filter. The one copy of this set-up, used by the
 * PCL shell PPSSRefiner and by the codec (encoder and decoder).
 */
#pragma once

#include <pcl_ppss/common/progress.h>
#include <pcl_ppss/mls/curvature_field.h>
#include <pcl_ppss/mls/mls_parameters.h>
#include <pcl_ppss/pcl_ppss_export.h>
#include <pcl_ppss/refine/band_filter.h>
#include <pcl_ppss/refine/hierarchy.h>
#include <pcl_ppss/refine/hierarchy_builder.h>
#include <pcl_ppss/refine/level_schedule.h>
#include <pcl_ppss/refine/target_spacing.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace refine {

/** \brief What a refiner is asked for (PPSSRefiner's setters, same defaults and meanings). */
struct RefinementSettings
{
  int levels = 3;                        ///< refinement steps L, when \c schedule is empty
  double h0 = 0.0;                       ///< h_0; 0 derives it: default_h_over_spacing x the base set's spacing
  double rho0 = 0.0;                     ///< rho_0; 0: h_0 / 4
  std::vector<LevelParameters> schedule; ///< explicit (rho_i, h_i); empty: halving from (rho_0, h_0)
  double reference_width = 0.0;          ///< h of S_R; 0 derives it: default_h_over_spacing x R's spacing
  /** \brief Degree, cutoff, kernel and plane rounds of every projection (its h is ignored). */
  mls::MLSParameters mls;
  bool final_geometry = true; ///< one more projection onto S_{P_L} for normals and curvature
  double final_width = 0.0;   ///< width of S_{P_L}; 0: 2 rho_{L-1}
  bool fit_normals = false;   ///< see BuildOptions (the final geometry from the steps' projections)
  CurvatureField curvature_field = CurvatureField::SurfaceVariation;
  unsigned int threads = 0;        ///< 0: OpenMP's default; the result never depends on it
  ProgressCallback progress;       ///< the whole refinement (build, then filter); false cancels
  DisplacementHook hook;           ///< see BuildOptions::displacement_hook
  std::vector<double> gains;       ///< level gains of the band filter (filterHierarchy)
  TargetSpacing target_spacing;    ///< see BuildOptions
  double settled_ratio = 0.0;      ///< see BuildOptions
  bool thin_after_packing = false; ///< see BuildOptions
  bool local_widths = false;       ///< see BuildOptions
  std::function<double (const Eigen::Vector3d&)> reference_width_at; ///< see BuildOptions
  bool interpolate_reference = false;                                ///< see BuildOptions
};

/** \brief The values a refinement used (given or derived); 0 / empty where it stopped before them. */
struct RefinementRun
{
  std::vector<LevelParameters> schedule; ///< the schedule used
  double h0 = 0.0;                       ///< h_0 used
  double reference_width = 0.0;          ///< width of S_R used (0 without a reference)
  double final_width = 0.0;              ///< width of S_{P_L} used or that would be used (finalWidth)
};

/** \brief The schedule of \a settings: its explicit one, or halving from (rho_0, h_0) with h_0 derived
 * from the base set's spacing \a base_spacing when not given.
 * \return false (\a error set) for a negative level count or an h_0 that cannot be derived */
PCL_PPSS_EXPORT bool makeRefinementSchedule (const RefinementSettings& settings, std::size_t base_size,
                                             double base_spacing, RefinementRun& run, std::string& error);

/** \brief The width of S_{P_L}: settings.final_width, or 2 rho_{L-1} (h_0 without steps). */
PCL_PPSS_EXPORT double finalWidth (const RefinementSettings& settings, const std::vector<LevelParameters>& schedule,
                                   double h0);

/** \brief The band filter's options for a hierarchy built with \a mls (its fits) and the final width
 * \a final_width (0: no final pass). */
PCL_PPSS_EXPORT BandFilterOptions bandFilterOptionsFor (const std::vector<double>& gains, const mls::MLSParameters& mls,
                                                        double final_width, CurvatureField curvature_field,
                                                        unsigned int threads);

/** \brief refineBaseSet's checks and the builder's options it derives, without a reference and without
 * gains: for a caller that runs the build step by step (HierarchyStepper; the incremental decoder).
 * \return false (\a error set) where refineBaseSet would refuse the settings */
PCL_PPSS_EXPORT bool prepareBuild (const pcl::PointCloud<pcl::PointXYZ>& base, const RefinementSettings& settings,
                                   RefinementRun& run, BuildOptions& options, std::string& error);
/** \brief Refine \a base towards \a reference (or upsample it without one) as \a settings ask:
 * R's width, at least 3 base points, the schedule, finite gains (checked in this order), then
 * buildHierarchy and, for gains that are neither all 1 nor all 0, filterHierarchy (the build takes
 * the first two thirds of the progress, the filter the rest). All-zero gains without a hook give the
 * reference-free upsampling bit for bit, so the reference is not read at all.
 * \param[in] base P_0: finite points only
 * \param[in] orientation a direction each base normal should agree with (zero: none); as base
 * \param[in] reference R (finite points only), or null
 * \param[out] run the values used
 * \param[out] out the hierarchy (cleared on failure)
 * \param[out] error why it failed
 * \return false on invalid settings or input, or when cancelled */
PCL_PPSS_EXPORT bool refineBaseSet (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& base,
                                    const std::vector<Eigen::Vector3f>& orientation,
                                    pcl::PointCloud<pcl::PointXYZ>::ConstPtr reference,
                                    const RefinementSettings& settings, RefinementRun& run, Hierarchy& out,
                                    std::string& error);

} // namespace refine
} // namespace pcl_ppss
