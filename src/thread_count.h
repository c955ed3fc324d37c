// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file thread_count.h
 * \brief (internal) The threads a parallel stage uses: the requested count, or OpenMP's default for 0.
 */
#pragma once

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcl_ppss {
namespace detail {

/** \brief \a requested, or OpenMP's default for 0 (1 without OpenMP). */
inline int
threadCount (unsigned int requested)
{
#ifdef _OPENMP
  return requested == 0 ? omp_get_max_threads () : static_cast<int> (requested);
#else
  (void) requested;
  return 1;
#endif
}

} // namespace detail
} // namespace pcl_ppss
