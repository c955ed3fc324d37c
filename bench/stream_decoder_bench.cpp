// SPDX-License-Identifier: BSD-3-Clause
// stream_decoder_bench: progressive transmission's cost. Each .ppss stream given is decoded whole
// (codec::decodePointSet, the geometry, as PPSSCodec::decode into a PointXYZ cloud) and fed to
// codec::IncrementalDecoder in chunks of --chunk bytes, taking every level's hierarchy as it becomes
// ready (what a viewer shows; --take 0: only the last); the two alternate (each first in every other pair), --runs times each, and the report gives each one's median
// and their ratio, in wall time and in the process's CPU time (all threads; less sensitive to other load
// on the machine). The last level fed must equal the whole decode bit for bit (checked).
// Usage: stream_decoder_bench [--chunk N] [--runs R] [--threads T] [--take 1|0] STREAM.ppss...
#include "bench_common.h"

#include <pcl_ppss/codec/incremental_decoder.h>
#include <pcl_ppss/codec/stream_codec.h>

#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

using namespace pcl_ppss;
using pcl_ppss_bench::median;
using pcl_ppss_bench::secondsSince;

namespace {

using Clock = std::chrono::steady_clock;

/** \brief The process's CPU seconds so far (every thread's). */
double
cpuSeconds ()
{
  timespec t{};
  clock_gettime (CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double> (t.tv_sec) + 1e-9 * static_cast<double> (t.tv_nsec);
}

struct Settings
{
  std::size_t chunk = 4096;
  int runs = 3;
  unsigned int threads = 0;
  bool take = true; ///< take every level's hierarchy as it becomes ready (--take 0: the last one only)
  std::vector<std::string> streams;
};

bool
parseArguments (int argc, char** argv, Settings& s)
{
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--chunk" && has_value)
      s.chunk = std::strtoull (argv[++i], nullptr, 10);
    else if (a == "--runs" && has_value)
      s.runs = std::atoi (argv[++i]);
    else if (a == "--take" && has_value)
      s.take = std::atoi (argv[++i]) != 0;
    else if (a == "--threads" && has_value)
      s.threads = static_cast<unsigned int> (std::atoi (argv[++i]));
    else if (!a.empty () && a[0] != '-')
      s.streams.push_back (a);
    else
    {
      std::fprintf (stderr, "stream_decoder_bench: unknown or incomplete option %s\n", a.c_str ());
      return false;
    }
  }
  return s.chunk > 0 && s.runs > 0 && !s.streams.empty ();
}

/** \brief One whole decode's seconds; \a out its hierarchy. */
double
decodeWhole (const std::vector<std::uint8_t>& bytes, const codec::DecoderOptions& options, refine::Hierarchy& out)
{
  const auto start = Clock::now ();
  codec::CodecStatistics statistics;
  std::string error;
  if (!codec::decodePointSet (bytes.data (), bytes.size (), options, out, statistics, error))
  {
    std::fprintf (stderr, "decode failed: %s\n", error.c_str ());
    std::exit (EXIT_FAILURE);
  }
  return secondsSince (start);
}

/** \brief One feeding's seconds, every level's hierarchy taken when ready; \a last the last level's,
 * \a taking the seconds spent taking them (hierarchy (): the output geometry of each level, a copy). */
double
feed (const std::vector<std::uint8_t>& bytes, std::size_t chunk, bool take, const codec::DecoderOptions& options,
      refine::Hierarchy& last, std::vector<double>& level_seconds, double& taking)
{
  const auto start = Clock::now ();
  codec::IncrementalDecoder decoder (options);
  level_seconds.clear ();
  taking = 0.0;
  decoder.setLevelCallback ([&] (int) {
    const auto asked = Clock::now ();
    if (take || decoder.complete ())
      last = decoder.hierarchy ();
    taking += secondsSince (asked);
    level_seconds.push_back (secondsSince (start));
  });
  for (std::size_t at = 0; at < bytes.size (); at += chunk)
    if (!decoder.append (bytes.data () + at, std::min (chunk, bytes.size () - at)))
    {
      std::fprintf (stderr, "append failed: %s\n", decoder.error ().c_str ());
      std::exit (EXIT_FAILURE);
    }
  return secondsSince (start);
}

bool
sameHierarchy (const refine::Hierarchy& a, const refine::Hierarchy& b)
{
  return a.points.size () == b.points.size () && a.normals.size () == b.normals.size () &&
         std::memcmp (a.points.data (), b.points.data (), a.points.size () * sizeof (pcl::PointXYZ)) == 0 &&
         std::memcmp (a.normals.data (), b.normals.data (), a.normals.size () * sizeof (Eigen::Vector3f)) == 0;
}

} // namespace

int
main (int argc, char** argv)
{
  Settings s;
  if (pcl_ppss_bench::helpRequested (argc, argv) || !parseArguments (argc, argv, s))
  {
    std::fprintf (stderr, "Usage: %s [--chunk N (4096)] [--runs R (3)] [--threads T (0)] [--take 1|0] STREAM.ppss...\n",
                  argv[0]);
    return pcl_ppss_bench::helpRequested (argc, argv) ? EXIT_SUCCESS : EXIT_FAILURE;
  }
  const std::string load_at_start = pcl_ppss_bench::readLoadAverage ();
  std::printf ("# stream_decoder_bench: feeding in chunks of %zu bytes against one whole decode (median of %d), %s\n\n",
               s.chunk, s.runs, s.take ? "every level taken when ready" : "the last level taken");
  codec::DecoderOptions options;
  options.threads = s.threads;
  for (const std::string& path : s.streams)
  {
    std::ifstream file (path, std::ios::binary);
    const std::vector<std::uint8_t> bytes ((std::istreambuf_iterator<char> (file)), std::istreambuf_iterator<char> ());
    std::vector<double> whole, fed, whole_cpu, fed_cpu, taken, level_seconds;
    refine::Hierarchy a, b;
    for (int run = 0; run < 2 * s.runs; ++run)
    { // the two in turn, each first in every other pair
      const double cpu = cpuSeconds ();
      if ((run + run / 2) % 2 == 0)
      {
        whole.push_back (decodeWhole (bytes, options, a));
        whole_cpu.push_back (cpuSeconds () - cpu);
      }
      else
      {
        double taking = 0.0;
        fed.push_back (feed (bytes, s.chunk, s.take, options, b, level_seconds, taking));
        taken.push_back (taking);
        fed_cpu.push_back (cpuSeconds () - cpu);
      }
    }
    const bool same = sameHierarchy (a, b);
    std::string levels;
    for (const double t : level_seconds)
      levels += pcl_ppss_bench::format ("%s%.3f", levels.empty () ? "" : ",", t);
    std::printf ("stream=%s bytes=%zu points=%zu whole_seconds=%.3f fed_seconds=%.3f ratio=%.3f whole_cpu=%.3f "
                 "fed_cpu=%.3f cpu_ratio=%.3f levels_taken_seconds=%.3f same=%d level_ready_seconds=%s\n",
                 path.c_str (), bytes.size (), a.points.size (), median (whole), median (fed),
                 median (fed) / median (whole), median (whole_cpu), median (fed_cpu),
                 median (fed_cpu) / median (whole_cpu), median (taken), same ? 1 : 0, levels.c_str ());
    if (!same)
      return EXIT_FAILURE;
  }
  std::printf ("\n");
  pcl_ppss_bench::printRunContext (argc, argv, load_at_start, pcl_ppss_bench::readLoadAverage ());
  return EXIT_SUCCESS;
}
