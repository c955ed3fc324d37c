// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file stage_options.h
 * \brief The command-line options of the refinement stages shared by ppss_refine, ppss_decode and
 * ppss_filter: the level gains (the band filter) and target spacings (adaptive refinement); and
 * ppss_encode's attribute bounds.
 */
#pragma once

#include <pcl_ppss/refine/target_spacing.h>

#include <string>
#include <vector>

namespace pcl_ppss {
namespace tools {

/** \brief The options parseTargetSpacingOptions reads (all take a value). */
const std::vector<std::string>& targetSpacingFlags ();

/** \brief Usage text of the target-spacing options, for a tool's help. */
const char* targetSpacingHelp ();

/** \brief -gains g0,g1,...: comma-separated finite numbers, one per level (absent: \a gains unchanged).
 * \return false (after printing an error) on a malformed list */
bool parseGainsOption (int argc, char** argv, std::vector<double>& gains);

/** \brief The target spacing of
 *   -view_point x,y,z [-view_angle a]        viewDistanceSpacing (a in radians, default 0.002)
 *   -roi x0,y0,z0,x1,y1,z1 -roi_spacing s [-roi_grade g]   boxSpacing (grade default 0.1)
 *   -curvature_spacing s [-curvature_scale c]  curvatureSpacing (scale default 10 s)
 * Several: the finest at each place. \a target stays empty when none is given; \a description says
 * what was chosen. \return false (after printing an error) on a malformed or inconsistent option */
bool parseTargetSpacingOptions (int argc, char** argv, refine::TargetSpacing& target, std::string& description);

/** \brief \a flag's comma-separated finite numbers (exactly \a count of them; 0: any count >= 1);
 * \a present says whether the flag was given. \return false (after printing an error) when malformed */
bool parseNumberListOption (int argc, char** argv, const char* flag, std::size_t count, std::vector<double>& values,
                            bool& present);

/** \brief ppss_encode's attribute bounds: -color_error y[,c] (integers 0..127, 8-bit levels: the luma
 * bound, then the chroma bound, which defaults to 2 y) and -intensity_error e (> 0, in the
 * intensity's units). Absent options leave their values (and \a *_given) unchanged.
 * \return false (after printing an error) on a malformed value */
bool parseAttributeErrorOptions (int argc, char** argv, int& luma, int& chroma, bool& color_given, double& intensity,
                                 bool& intensity_given);

} // namespace tools
} // namespace pcl_ppss
