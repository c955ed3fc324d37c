// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file limits.h
 * \brief The limits every front end applies to the options it is given (the tools in samples/ and the
 * Python module): the levels, the gains, and whether a job's points fit in memory. Each check returns
 * "" when the value is fine, or the one message (naming the option as the caller spells it: "-levels"
 * for a tool, "levels" for Python) that every front end prints or raises. Standard library only.
 */
#pragma once

#include <pcl_ppss/pcl_ppss_export.h>

#include <functional>
#include <string>
#include <vector>

namespace pcl_ppss {

/** \brief The range of an encoder's error bound, a fraction of the bounding-box diagonal. */
constexpr double min_error_bound = 1e-9;
constexpr double max_error_bound = 0.5;

/** \brief The most refinement levels an encoder accepts (the stream format's own limit). */
constexpr int max_encode_levels = 16;

/** \brief The most levels PPSSRefiner is asked for by a front end: each level has about 4x the
 * points of the one before, so 12 levels make 4^12 (1.7e7) points per base point. */
constexpr int max_refine_levels = 12;

/** \brief The largest |gain| of the band filter's level gains: a gain scales a displacement (at most
 * about the level's h, a fraction of the cloud's extent) into a point's position, so a gain of 1e3
 * moves points at most about 1e3 extents, which stays finite for every cloud within 1e15 (the tools'
 * max_coordinate); larger gains only make spikes that leave the cloud. */
constexpr double max_gain = 1e3;

/** \brief The bytes one point of a hierarchy costs while it is built (about 240 measured on fandisk,
 * counted as 300). */
constexpr double bytes_per_refined_point = 300.0;

/** \brief "" when \a levels is in [\a min_levels, \a max_levels], else "NAME: expected ... got L". */
PCL_PPSS_EXPORT std::string levelsError (const std::string& name, long long levels, int min_levels, int max_levels);

/** \brief "" when every gain is finite and within max_gain, else the message naming \a name. */
PCL_PPSS_EXPORT std::string gainsError (const std::string& name, const std::vector<double>& gains);

/** \brief The memory one job is allowed: half of MemAvailable (/proc/meminfo), so that the job leaves
 * the machine usable; 4 GiB where /proc/meminfo is not readable. */
PCL_PPSS_EXPORT double memoryBudgetBytes ();

/** \brief How much denser than at the default sampling interval a level is at \a rho: (default /
 * rho)^2 for 0 < rho < default, 1 otherwise (0: the default). */
PCL_PPSS_EXPORT double densityScale (double default_rho, double rho);

/** \brief densityScale for PPSSRefiner's default rho_0: h_0 / 4, h_0 being \a width or, for 0, twice
 * the base set's \a spacing. */
PCL_PPSS_EXPORT double refineDensityScale (double spacing, double width, double rho);

/** \brief The points of a uniform refinement of \a n base points by \a levels levels, each level
 * about 4x the last and \a density x that (densityScale): n + density n (4^(L+1) - 4) / 3. */
PCL_PPSS_EXPORT double refinedPoints (double n, int levels, double density);

/** \brief The points of a uniform encode of \a n input points by \a levels levels (levels 1..3
 * resample the input, level k past them about n 4^(k-3)): n + density n 4^(L-3) 4 / 3. */
PCL_PPSS_EXPORT double encodedPoints (double n, int levels, double density);

/** \brief The option names of a memory check: the levels' name, and the sampling interval's ("" when
 * the job has none or it was not given). */
struct MemoryCheckNames
{
  std::string levels;
  std::string rho;
  double rho_value = 0.0; ///< the value of rho, when named
};

/** \brief "" when \a estimated_points (levels) x \a bytes_per_point fits memoryBudgetBytes, else one
 * message naming the option(s), the estimate, the budget and the largest level count that fits (and
 * a larger rho when \a names.rho is given). */
PCL_PPSS_EXPORT std::string memoryError (const MemoryCheckNames& names, int levels,
                                         const std::function<double (int)>& estimated_points,
                                         double bytes_per_point = bytes_per_refined_point);

} // namespace pcl_ppss
