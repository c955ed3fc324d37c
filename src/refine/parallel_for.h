// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file parallel_for.h
 * \brief (internal) The loops of the refinement stages, on the library's one parallel loop
 * (pcl_ppss/common/detail/parallel_for.h): results indexed by i, so the thread count and the schedule
 * never change them.
 */
#pragma once

#include <pcl_ppss/common/detail/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <memory>
#include <mutex>

namespace pcl_ppss {
namespace refine {
namespace detail {

/** \brief The stages' groups of points (a report between two, the memory of a group's survivors
 * bounded) and the chunks the threads take. */
constexpr std::size_t loop_group = std::size_t (1) << 15, loop_chunk = 64;

/** \brief Run body(i, scratch) for i in [0, n) in parallel, in chunks, each thread with its own
 * Scratch; body must write only outputs indexed by i. Calls report(fraction) from the calling thread
 * between groups of chunks; false from it stops the loop and is returned. */
template <typename Scratch, typename Body, typename Report>
bool
parallelForPoints (std::size_t n, int threads, Body&& body, Report&& report)
{
  return pcl_ppss::detail::parallelForGroups<Scratch> (
    n, threads, loop_group, loop_chunk, body, [&report] (std::size_t done, std::size_t all) {
      return report (static_cast<double> (done) / static_cast<double> (all));
    });
}

/** \brief Like parallelForPoints, and then tail(i) for every i in the order of i, one at a time, while the
 * other threads go on with later bodies: the sequential part of a stage overlaps its parallel part.
 * body must write only outputs indexed by i, and read nothing that a tail writes; tail(i) reads body
 * i's output and returns false to stop (the tails after it are skipped). Returns false when a tail or
 * report stopped the loop; \a stopped_by_tail then tells which. */
template <typename Scratch, typename Body, typename Tail, typename Report>
bool
parallelOrdered (std::size_t n, int threads, Body&& body, Tail&& tail, Report&& report, bool& stopped_by_tail)
{
  constexpr std::size_t group = loop_group, chunk = loop_chunk;
  stopped_by_tail = false;
  bool stop = false; // written by tails only, under tails_mutex
  for (std::size_t begin = 0; begin < n && !stop; begin += group)
  {
    const std::size_t end = std::min (n, begin + group), chunks = (end - begin + chunk - 1) / chunk;
    std::unique_ptr<std::atomic<bool>[]> done (new std::atomic<bool>[chunks]);
    for (std::size_t c = 0; c < chunks; ++c)
      done[c].store (false);
    std::atomic<std::size_t> next_chunk{0};
    std::mutex tails_mutex;
    std::size_t next_tails = 0; // the first chunk whose tails have not run; under tails_mutex
    // Whoever finds the mutex free runs the tails of the finished chunks, in chunk order. A chunk
    // finished while another thread held it waits for the next drain (at the latest the last one).
    const auto drain = [&] (bool wait) {
      std::unique_lock<std::mutex> lock (tails_mutex, std::defer_lock);
      if (wait)
        lock.lock ();
      else if (!lock.try_lock ())
        return;
      for (; next_tails < chunks && done[next_tails].load (std::memory_order_acquire); ++next_tails)
        for (std::size_t i = begin + next_tails * chunk; i < std::min (end, begin + (next_tails + 1) * chunk) && !stop;
             ++i)
          stop = !tail (i);
    };
#pragma omp parallel num_threads(threads)
    {
      Scratch scratch;
      for (std::size_t c = next_chunk++; c < chunks; c = next_chunk++)
      {
        for (std::size_t i = begin + c * chunk; i < std::min (end, begin + (c + 1) * chunk); ++i)
          body (i, scratch);
        done[c].store (true, std::memory_order_release);
        drain (false);
      }
    }
    drain (true); // every body has run (the region's end is a barrier)
    if (stop)
    {
      stopped_by_tail = true;
      return false;
    }
    if (!report (static_cast<double> (end) / static_cast<double> (n)))
      return false;
  }
  return true;
}

} // namespace detail
} // namespace refine
} // namespace pcl_ppss
