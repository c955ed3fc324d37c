// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file checks.h
 * \brief The Python module's checks of its arguments, made before any work: ValueError (or TypeError)
 * naming the argument. Where a tool has the same option, the limit and its message are the library's
 * (pcl_ppss/common/limits.h, thread_count.h), so that both refuse the same value with the same words.
 */
#pragma once

#include "stages.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace python {

/** \brief The library refused the data of argument \a name (too few points, a corrupt stream):
 * raised in Python as pcl_ppss.InputError, a ValueError and a RuntimeError, "name: message". */
class InputError : public std::runtime_error
{
public:
  InputError (const std::string& name, const std::string& message) : std::runtime_error (name + ": " + message) {}
};

/** \brief ValueError(\a error) unless it is empty (a library check's answer). */
void raiseIfError (const std::string& error);

/** \brief threads in [0, max_threads]. */
void checkThreads (long long threads);

/** \brief \a value finite and >= \a min_value (a width, a spacing, a bound; 0 often meaning "derive it"). */
void checkFiniteAtLeast (const char* name, double value, double min_value, const char* meaning);

/** \brief Every option of refine() but the memory: levels, rho, widths, gains, target_spacing,
 * view_point, view_angle, threads. */
void checkRefineOptions (const RefineOptions& options);

/** \brief The levels of \a options on \a base fit the memory budget (the tools' estimate). */
void checkRefineMemory (const pcl::PointCloud<pcl::PointXYZ>& base, const RefineOptions& options);

/** \brief error, levels, color_error, intensity_error, threads of encode(). */
void checkEncodeLimits (const EncodeOptions& options);

/** \brief \a count colour values: each finite, a whole number, in 0..255. */
void checkColorValues (const float* values, std::size_t count);

/** \brief \a count intensity values: each finite. */
void checkIntensityValues (const float* values, std::size_t count);

} // namespace python
} // namespace pcl_ppss
