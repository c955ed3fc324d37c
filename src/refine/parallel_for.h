// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file parallel_for.h
 * \brief (internal) The one parallel loop of the refinement stages: results indexed by i, so the
 * thread count and the schedule never change them.
 */
#pragma once

#include <algorithm>
#include <cstddef>

namespace pcl_ppss {
namespace refine {
namespace detail {

/** \brief Run body(i, scratch) for i in [0, n) in parallel, in chunks, each thread with its own
 * Scratch; body must write only outputs indexed by i. Calls report(fraction) from the calling thread
 * between groups of chunks; false from it stops the loop and is returned. */
template <typename Scratch, typename Body, typename Report>
bool
parallelFor (std::size_t n, int threads, Body&& body, Report&& report)
{
  constexpr std::size_t group = std::size_t (1) << 15;
  for (std::size_t begin = 0; begin < n; begin += group)
  {
    const auto end = static_cast<std::ptrdiff_t> (std::min (n, begin + group));
#pragma omp parallel num_threads(threads)
    {
      Scratch scratch;
#pragma omp for schedule(dynamic, 64)
      for (std::ptrdiff_t i = static_cast<std::ptrdiff_t> (begin); i < end; ++i)
        body (static_cast<std::size_t> (i), scratch);
    }
    if (!report (static_cast<double> (end) / static_cast<double> (n)))
      return false;
  }
  return true;
}

} // namespace detail
} // namespace refine
} // namespace pcl_ppss
