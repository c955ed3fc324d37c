// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file thread_count.h
 * \brief The threads a parallel loop uses: the requested count, or OpenMP's default for 0. The one
 * rule of every setNumberOfThreads (the cores, eval/ and the PCL shells' templates).
 */
#pragma once

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcl_ppss {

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
