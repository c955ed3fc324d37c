// SPDX-License-Identifier: BSD-3-Clause
// ppss_stream_demo: progressive transmission. Feeds a .ppss stream to PPSSStreamDecoder in chunks of N
// bytes, as a network would deliver it, and prints each level as it becomes ready: the bytes received
// then, its points and the time since the first byte. The report goes to stderr; stdout gets key=value
// lines (one per level, then a summary).
#include "tool_common.h"

#include <pcl_ppss/ppss_stream_decoder.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace pcl::console;

namespace {

void
printHelp (const char* name)
{
  print_info ("Usage: %s IN.ppss [options]\n"
              "  Feeds the stream IN.ppss to the incremental decoder (PPSSStreamDecoder) in chunks of N\n"
              "  bytes and prints, per level (0 = base set), the bytes received when it became ready, its\n"
              "  points and the seconds since the first chunk: each level is decoded as soon as the last\n"
              "  byte of its chunk is in, from the level before. Geometry only (a stream's attributes and\n"
              "  points chunk are skipped).\n"
              "Options:\n"
              "  -chunk N      bytes per chunk, 1..2^30 (default 4096)\n"
              "  -level k      decode levels 0..k only (default: all)\n"
              "  -threads T    worker threads (default: OpenMP's); the levels do not depend on it\n",
              name);
}

using Clock = std::chrono::steady_clock;

} // namespace

int
main (int argc, char** argv)
{
  if (int exit_code = 0; pcl_ppss::tools::helpRequested (argc, argv, printHelp, exit_code))
    return exit_code;
  std::vector<std::string> positional;
  if (!pcl_ppss::tools::splitArguments (argc, argv, {"-chunk", "-level", "-threads"}, {}, positional))
    return EXIT_FAILURE;
  if (positional.size () != 1)
  {
    print_error ("Expected one input stream, got %zu arguments.\n", positional.size ());
    return EXIT_FAILURE;
  }
  int chunk = 4096, level = -1, threads = 0;
  if (!pcl_ppss::tools::parseIntOption (argc, argv, "-chunk", chunk, 1, 1 << 30) ||
      !pcl_ppss::tools::parseIntOption (argc, argv, "-level", level, 0, pcl_ppss::tools::maxStreamLevel ()) ||
      !pcl_ppss::tools::parseThreadsOption (argc, argv, threads))
    return EXIT_FAILURE;
  std::vector<std::uint8_t> bytes;
  if (!pcl_ppss::tools::readFileBytes (positional[0], bytes))
    return EXIT_FAILURE;

  pcl_ppss::PPSSStreamDecoder<pcl::PointNormal> decoder;
  decoder.setNumberOfThreads (static_cast<unsigned int> (threads));
  decoder.setMaxLevel (level);
  const auto start = Clock::now ();
  std::size_t fed = 0;
  decoder.setLevelCallback ([&] (int k, const pcl::PointCloud<pcl::PointNormal>& cloud) {
    const double seconds = std::chrono::duration<double> (Clock::now () - start).count ();
    std::printf ("level=%d bytes=%zu points=%zu seconds=%.6f\n", k, fed, cloud.size (), seconds);
    std::fprintf (stderr, "level %d ready after %zu bytes: %zu points, %.3f s\n", k, fed, cloud.size (), seconds);
  });
  std::size_t chunks = 0;
  for (std::size_t at = 0; at < bytes.size (); at += static_cast<std::size_t> (chunk), ++chunks)
  {
    const std::size_t size = std::min (static_cast<std::size_t> (chunk), bytes.size () - at);
    fed = at + size;
    bool ok;
    {
      const pcl_ppss::tools::ScopedQuietConsole quiet; // the error is printed below, once
      ok = decoder.append (bytes.data () + at, size);
    }
    if (!ok)
    {
      print_error ("%s: %s.\n", positional[0].c_str (),
                   pcl_ppss::tools::withoutClassTag (decoder.getErrorMessage ()).c_str ());
      return EXIT_FAILURE;
    }
  }
  const double seconds = std::chrono::duration<double> (Clock::now () - start).count ();
  if (decoder.levelsReady () == 0)
  {
    print_error ("%s: the stream ends before its base set is complete (%zu bytes).\n", positional[0].c_str (),
                 bytes.size ());
    return EXIT_FAILURE;
  }
  if (!decoder.getSkipped ().empty ())
    print_info ("not decoded: %s\n", decoder.getSkipped ().c_str ());
  std::printf ("levels_ready=%d levels_wanted=%d complete=%d bytes=%zu chunk=%d chunks=%zu seconds=%.6f\n",
               decoder.levelsReady (), decoder.levelsWanted (), decoder.isComplete () ? 1 : 0, bytes.size (), chunk,
               chunks, seconds);
  return EXIT_SUCCESS;
}
