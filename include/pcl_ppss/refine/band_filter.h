// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file band_filter.h
 * \brief The band filter (the paper's "multiresolution filtering", Sec. 7: "the levels essentially
 * correspond to different bands in the spectrum of the shape"): one level gain per level on the
 * displacements of a finished hierarchy.
 */
#pragma once

#include <pcl_ppss/common/progress.h>
#include <pcl_ppss/mls/curvature_field.h>
#include <pcl_ppss/mls/mls_parameters.h>
#include <pcl_ppss/pcl_ppss_export.h>
#include <pcl_ppss/refine/hierarchy.h>

#include <string>
#include <vector>

namespace pcl_ppss {
namespace refine {

/** \brief A gain per refinement step and how the filtered surface is evaluated. */
struct BandFilterOptions
{
  /** \brief g_i scales the displacements of the points inserted by step i (level i + 1); missing
   * entries are 1. 0 removes the band, 1 keeps it, > 1 enhances it, < 0 inverts it. */
  std::vector<double> gains;
  /** \brief Degree, cutoff and plane rounds of the projections (h: each level's own). */
  mls::MLSParameters mls;
  double final_width = 0.0; ///< width of the output normals' and curvatures' surface; 0: none
  CurvatureField curvature_field = CurvatureField::SurfaceVariation;
  unsigned int threads = 0;  ///< 0: OpenMP's default; results never depend on it
  ProgressCallback progress; ///< thousandths of the whole filtering; false cancels
};

/** \brief The hierarchy \a in with its bands scaled: P'_0 = P_0, and each point j inserted by step i
 * at q_j + Delta_j n_j (Eq. 6) is placed at H_{P'_i}(q_j + t) + g_i Delta_j n' (Eq. 6 on the filtered
 * level), t the move of its parent; the points, parents and levels stay those of \a in, so a decoder's
 * hierarchy can be filtered as well as an encoder's. Two exact cases:
 *  - every gain 1 (or none given): \a out is \a in, bit for bit;
 *  - gains that are 0 from step k on: levels k + 1 .. L are rebuilt by reference-free MLS upsampling of
 *    P'_k with the same schedule (all gains 0: the upsampling of the base set, as PPSSRefiner without a
 *    reference computes it).
 * Why not scale the displacements while refining: a gain changes P_i, and with it the candidates of the
 * next level, so a refiner with a reference measures the next displacements against the edited surface
 * and undoes the edit, and a decoder could no longer follow the coded symbols.
 * \return false (\a error set) on a malformed hierarchy or non-finite gain, or when cancelled */
PCL_PPSS_EXPORT bool filterHierarchy (const Hierarchy& in, const BandFilterOptions& options, Hierarchy& out,
                                      std::string& error);

/** \brief True when every gain is finite (what filterHierarchy accepts). */
PCL_PPSS_EXPORT bool areFiniteGains (const std::vector<double>& gains);

/** \brief True when \a gains leaves a hierarchy unchanged (every entry 1, or none). */
PCL_PPSS_EXPORT bool isIdentityGains (const std::vector<double>& gains);

} // namespace refine
} // namespace pcl_ppss
