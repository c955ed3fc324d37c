// SPDX-License-Identifier: BSD-3-Clause
// ppss_decode: decode a .ppss stream (ppss_encode's output), or any prefix of one, to a point cloud.
// The report goes to stderr; stdout gets one line of key=value pairs (for scripts).
#include "tool_common.h"

#include <pcl_ppss/ppss_codec.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

using namespace pcl::console;

namespace {

void
printHelp (const char* name)
{
  print_info ("Usage: %s IN.ppss OUT [options]\n"
              "  Decodes the stream IN.ppss to the point cloud OUT (.pcd or .ply) with normals, curvature\n"
              "  and the fields level (0 = base set) and displacement. A stream cut short decodes to the\n"
              "  complete levels it holds (the report says how many).\n"
              "Options:\n"
              "  -level k      decode levels 0..k only (default: all)\n"
              "  -threads n    worker threads, 0 = all cores (default 0); the output does not depend on it\n"
              "  -h, --help    this text\n"
              "stdout: levels_decoded levels_in_stream truncated points bytes_read decode_seconds\n",
              name);
}

} // namespace

int
main (int argc, char** argv)
{
  if (argc < 2 || find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help"))
  {
    printHelp (argv[0]);
    return argc < 2 ? EXIT_FAILURE : EXIT_SUCCESS;
  }
  std::string in_path, out_path;
  if (!pcl_ppss::tools::inputAndOutputPaths (argc, argv, {"-level", "-threads"}, {}, in_path, out_path))
    return EXIT_FAILURE;
  int level = -1, threads = 0;
  if (!pcl_ppss::tools::parseIntOption (argc, argv, "-level", level, 0, 16) ||
      !pcl_ppss::tools::parseIntOption (argc, argv, "-threads", threads, 0, 1024))
    return EXIT_FAILURE;
  std::vector<std::uint8_t> bytes;
  if (!pcl_ppss::tools::readFileBytes (in_path, bytes))
    return EXIT_FAILURE;

  pcl_ppss::PPSSCodec<pcl::PointXYZ> codec;
  codec.setNumberOfThreads (static_cast<unsigned int> (threads));
  codec.setProgressCallback (pcl_ppss::tools::makeProgressPrinter ("ppss_decode"));
  std::istringstream stream (std::string (bytes.begin (), bytes.end ()));
  pcl::PointCloud<pcl::PointNormal> cloud;
  bool ok;
  {
    const pcl_ppss::tools::ScopedQuietConsole quiet; // the error is printed below, once
    ok = codec.decode (stream, cloud, level);
  }
  if (!ok)
  {
    print_error ("%s: %s.\n", in_path.c_str (), codec.getErrorMessage ().c_str ());
    return EXIT_FAILURE;
  }
  const auto& s = codec.getStatistics ();
  const auto& hierarchy = codec.getHierarchy ();
  if (s.truncated)
    print_warn (stderr, "%s is cut short: it holds %zu of its %d levels completely; decoded those.\n", in_path.c_str (),
                s.levels.size (), s.levels_in_stream);
  if (!pcl_ppss::tools::saveCloudAtomically (out_path, pcl_ppss::tools::levelCloud (cloud, hierarchy, cloud.size ())))
    return EXIT_FAILURE;
  print_info (stderr, "Decoded %s: levels 0..%zu of %d, %zu points (%zu in the base set), %.2f s; wrote %s.\n",
              in_path.c_str (), s.levels.size (), s.levels_in_stream, cloud.size (), s.base_points, s.seconds,
              out_path.c_str ());
  std::printf ("levels_decoded=%zu levels_in_stream=%d truncated=%d points=%zu bytes_read=%zu decode_seconds=%.3f\n",
               s.levels.size (), s.levels_in_stream, s.truncated ? 1 : 0, cloud.size (), s.total_bytes, s.seconds);
  return EXIT_SUCCESS;
}
