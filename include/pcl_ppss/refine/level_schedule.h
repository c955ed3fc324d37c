// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file level_schedule.h
 * \brief The sampling interval rho_i and Gaussian width h_i of each refinement step (Sec. 4.1).
 */
#pragma once

#include <pcl_ppss/pcl_ppss_export.h>

#include <string>
#include <vector>

namespace pcl_ppss {
namespace refine {

/** \brief Parameters of the step P_i -> P_{i+1}. */
struct LevelParameters
{
  double rho = 0.0; ///< sampling interval: candidates every rho, none closer than rho (criteria 1)
  double h = 0.0;   ///< Gaussian width of S_{P_i}; also the extent of a point's candidate disc and
                    ///< the neighbourhood of the convex-hull test (criterion 2)
};

/** \brief The paper's default: "if rho is halved in every step, so is h": rho_i = rho_0 / 2^i,
 * h_i = h_0 / 2^i, for i = 0 .. levels - 1. */
PCL_PPSS_EXPORT std::vector<LevelParameters> halvingSchedule (int levels, double rho0, double h0);

/** \brief Empty when every rho and h is finite and positive and rho < h (so that a point's disc holds
 * candidates other than its own foot); otherwise a message naming the first bad level. */
PCL_PPSS_EXPORT std::string checkSchedule (const std::vector<LevelParameters>& schedule);

} // namespace refine
} // namespace pcl_ppss
