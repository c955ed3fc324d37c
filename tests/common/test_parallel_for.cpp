// SPDX-License-Identifier: BSD-3-Clause
// The one parallel loop (pcl_ppss/common/detail/parallel_for.h): every index once, the same results
// for 1 and 4 threads and any chunk, one state per thread reused across its indices, and the groups'
// reports in order from the calling thread, a false one stopping the loop.
#include <pcl_ppss/common/detail/parallel_for.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

using namespace pcl_ppss::detail;

namespace {

/** \brief A thread's state: the indices it ran and a scratch buffer, as the callers keep. */
struct Counting
{
  std::size_t calls = 0;
  std::vector<std::uint64_t> scratch;
};

/** \brief out[i] from i alone, through the thread's scratch (a function of i, whatever ran before). */
std::vector<std::uint64_t>
runLoop (std::size_t n, int threads, std::size_t chunk, std::vector<int>& visits)
{
  std::vector<std::uint64_t> out (n, 0);
  visits.assign (n, 0);
  parallelFor<Counting> (0, n, threads, chunk, [&] (std::size_t i, Counting& state) {
    ++state.calls;
    state.scratch.assign (i % 5 + 1, i * 0x9E3779B97F4A7C15ull);
    std::uint64_t sum = 0;
    for (const auto v : state.scratch)
      sum = sum * 31 + v;
    out[i] = sum;
    ++visits[i];
  });
  return out;
}

} // namespace

TEST (ParallelFor, EveryIndexOnceAndTheSameResultsForAnyThreadsAndChunk)
{
  for (const std::size_t n :
       {std::size_t (0), std::size_t (1), std::size_t (63), std::size_t (1000), std::size_t (100003)})
  {
    std::vector<int> visits;
    const std::vector<std::uint64_t> one = runLoop (n, 1, 64, visits);
    EXPECT_EQ (visits, std::vector<int> (n, 1)) << n;
    for (const int threads : {1, 2, 4})
      for (const std::size_t chunk : {std::size_t (1), std::size_t (7), std::size_t (1024)})
      {
        EXPECT_EQ (runLoop (n, threads, chunk, visits), one) << n << " points, " << threads << " threads";
        EXPECT_EQ (visits, std::vector<int> (n, 1)) << n << " points, " << threads << " threads, chunk " << chunk;
      }
  }
}

TEST (ParallelFor, ARangeVisitsOnlyItsIndices)
{
  std::vector<int> visits (100, 0);
  parallelFor<Counting> (30, 70, 4, 3, [&] (std::size_t i, Counting&) { ++visits[i]; });
  for (std::size_t i = 0; i < visits.size (); ++i)
    EXPECT_EQ (visits[i], (i >= 30 && i < 70) ? 1 : 0) << i;
  parallelFor<Counting> (50, 50, 4, 3, [&] (std::size_t i, Counting&) { ++visits[i]; }); // empty
  EXPECT_EQ (visits[50], 1);
}

TEST (ParallelFor, OneStatePerThreadReusedAcrossItsIndices)
{
  // Each thread builds its State once per loop: with 4 threads and 10,000 indices at most 4 states
  // exist, and together they ran every index.
  std::atomic<int> states{0};
  std::atomic<std::size_t> calls{0};
  parallelFor<Counting> (0, 10000, 4, 16, [&] (std::size_t, Counting& state) {
    if (state.calls++ == 0)
      ++states;
    ++calls;
  });
  EXPECT_GE (states.load (), 1);
  EXPECT_LE (states.load (), 4);
  EXPECT_EQ (calls.load (), 10000u);
  // With 1 thread one state runs everything, in index order.
  std::vector<std::size_t> order;
  parallelFor<Counting> (0, 500, 1, 64, [&] (std::size_t i, Counting&) { order.push_back (i); });
  ASSERT_EQ (order.size (), 500u);
  for (std::size_t i = 0; i < order.size (); ++i)
    ASSERT_EQ (order[i], i);
}

TEST (ParallelForGroups, ReportsAfterEachGroupInOrderFromTheCallingThread)
{
  for (const int threads : {1, 4})
  {
    const std::thread::id caller = std::this_thread::get_id ();
    std::vector<std::size_t> reports;
    std::vector<int> visits (1000, 0);
    const bool done = parallelForGroups<Counting> (
      visits.size (), threads, 300, 64, [&] (std::size_t i, Counting&) { ++visits[i]; },
      [&] (std::size_t finished, std::size_t all) {
        EXPECT_EQ (std::this_thread::get_id (), caller);
        EXPECT_EQ (all, 1000u);
        // Every index of the finished groups has run when the report comes.
        for (std::size_t i = 0; i < finished; ++i)
          EXPECT_EQ (visits[i], 1) << i;
        reports.push_back (finished);
        return true;
      });
    EXPECT_TRUE (done);
    EXPECT_EQ (reports, (std::vector<std::size_t>{300, 600, 900, 1000})) << threads << " threads";
    EXPECT_EQ (visits, std::vector<int> (1000, 1));
  }
}

TEST (ParallelForGroups, AFalseReportStopsTheLoop)
{
  for (const int threads : {1, 4})
  {
    std::vector<int> visits (1000, 0);
    int reports = 0;
    const bool done = parallelForGroups<Counting> (
      visits.size (), threads, 300, 7, [&] (std::size_t i, Counting&) { ++visits[i]; },
      [&] (std::size_t, std::size_t) { return ++reports < 2; });
    EXPECT_FALSE (done);
    EXPECT_EQ (reports, 2);
    for (std::size_t i = 0; i < visits.size (); ++i)
      ASSERT_EQ (visits[i], i < 600 ? 1 : 0) << i << ", " << threads << " threads";
  }
  // No index: no group, no report.
  int reports = 0;
  EXPECT_TRUE (parallelForGroups<Counting> (
    0, 4, 300, 64, [] (std::size_t, Counting&) {}, [&] (std::size_t, std::size_t) { return ++reports > 0; }));
  EXPECT_EQ (reports, 0);
}
