// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file parallel_for.h
 * \brief (internal) The one parallel loop of the library: body(i, state) for the indices of a range,
 * on OpenMP threads that take chunks of indices dynamically, each thread with its own State; and the
 * same in groups of indices with a report between groups (progress, cancellation). Every index must
 * write only its own outputs: then neither the thread count nor the schedule changes a result.
 *
 * Installed, unlike most detail/ headers, because the PCL shells' templates run their loops on it
 * (impl/mls_surface.hpp). Not API.
 */
#pragma once

#include <algorithm>
#include <cstddef>

namespace pcl_ppss {
namespace detail {

/** \brief body(i, state) for every i in [\a begin, \a end) on \a threads threads (threadCount's),
 * chunks of \a chunk consecutive indices taken dynamically, each thread with its own
 * default-constructed State (scratch reused across its indices). */
template <typename State, typename Body>
void
parallelFor (std::size_t begin, std::size_t end, int threads, std::size_t chunk, Body&& body)
{
  const auto first = static_cast<std::ptrdiff_t> (begin), last = static_cast<std::ptrdiff_t> (end);
#pragma omp parallel num_threads(threads)
  {
    State state;
#pragma omp for schedule(dynamic, chunk)
    for (std::ptrdiff_t i = first; i < last; ++i)
      body (static_cast<std::size_t> (i), state);
  }
  (void)threads; // unused without OpenMP
  (void)chunk;
}

/** \brief parallelFor over [0, \a n) in groups of \a group indices, one parallel region each; after
 * each group, report(done, n) from the calling thread, done the indices finished so far. false from
 * it stops the loop (the later groups are not visited) and is returned. Groups bound the time
 * between reports and the memory of anything kept per group; they change no result. */
template <typename State, typename Body, typename Report>
bool
parallelForGroups (std::size_t n, int threads, std::size_t group, std::size_t chunk, Body&& body, Report&& report)
{
  for (std::size_t begin = 0; begin < n; begin += group)
  {
    const std::size_t end = std::min (n, begin + group);
    parallelFor<State> (begin, end, threads, chunk, body);
    if (!report (end, n))
      return false;
  }
  return true;
}

} // namespace detail
} // namespace pcl_ppss
