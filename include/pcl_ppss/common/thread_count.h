// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file thread_count.h
 * \brief The threads a parallel loop uses: the requested count, or OpenMP's default for 0. The one
 * rule of every setNumberOfThreads (the cores, eval/ and the PCL shells' templates).
 */
#pragma once

#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcl_ppss {

/** \brief The most threads a front end (a tool's -threads, Python's threads=) asks for: 256, the
 * hardware threads of a large two-socket server (2 x 64 cores x 2). More threads than cores only add
 * stacks and scheduling to these loops, and a count in the thousands makes OpenMP's thread creation
 * fail (libgomp aborts the process) on an ordinary machine. */
constexpr unsigned int max_threads = 256;

/** \brief "" when \a requested is in [0, max_threads] (0: OpenMP's default), else the one message,
 * naming \a name ("-threads" for a tool, "threads" for Python). */
inline std::string
threadsError (const std::string& name, long long requested)
{
  if (requested >= 0 && requested <= static_cast<long long> (max_threads))
    return "";
  return name + ": expected a thread count in [0, " + std::to_string (max_threads) + "] (0: one per core), got " +
         std::to_string (requested);
}

/** \brief \a requested, or OpenMP's default (omp_get_max_threads) for 0; 1 without OpenMP. */
inline int
threadCount (unsigned int requested)
{
#ifdef _OPENMP
  return requested == 0 ? omp_get_max_threads () : static_cast<int> (requested);
#else
  (void)requested;
  return 1;
#endif
}

} // namespace pcl_ppss
