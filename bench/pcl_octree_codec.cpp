// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file pcl_octree_codec.cpp
 * \brief pcl_octree_codec IN.pcd OUT.pcd -resolution r [-point_resolution p]: one round trip through
 * PCL's pcl::io::OctreePointCloudCompression, the baseline codec of bench/codec_bench.py.
 *
 * IN (read as the tools read it, pcl_ppss::io::loadCloud: a .pcd or .ply file, its finite points) is
 * encoded into memory (a std::stringstream), decoded by a second codec instance (as a receiver
 * would), and the decoded cloud saved as a binary PCD. One line of key=value pairs goes to stdout:
 *   bytes=B points_in=N points_out=M encode_seconds=t decode_seconds=t
 *
 * Configuration: MANUAL_CONFIGURATION, no colour, no statistics, one intra frame, and
 * doVoxelGridDownDownSampling = false, so that every point is coded (the leaf voxel's point count,
 * then each point's offset from the voxel's lower corner in units of p, one byte per axis).
 * PCL truncates the offsets towards zero and clamps them to 127, hence p < r <= 128 p is required.
 */
#include "bench_common.h"
#include "bench_options.h"

#include <pcl_ppss/io/cloud_reader.h>

#include <pcl/compression/octree_pointcloud_compression.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace pcl::console;

namespace {

using Codec = pcl::io::OctreePointCloudCompression<pcl::PointXYZ>;

/** \brief PCL's offsets are one byte per axis, clamped to 127: r / p above this loses points' detail. */
constexpr double max_resolution_ratio = 128.0;
/** \brief Default p = r / default_ratio. */
constexpr double default_ratio = 16.0;

void
printHelp (const char* name)
{
  print_info ("Usage: %s IN.pcd OUT.pcd -resolution r [-point_resolution p]\n"
              "  Encodes IN with PCL's OctreePointCloudCompression<PointXYZ> (manual configuration,\n"
              "  no colour, no voxel-grid downsampling: every point is kept), decodes it again and\n"
              "  writes the decoded cloud to OUT (binary PCD). Prints one line on stdout:\n"
              "    bytes=B points_in=N points_out=M encode_seconds=t decode_seconds=t\n"
              "Options:\n"
              "  -resolution r        octree leaf voxel size, in IN's units (required, > 0)\n"
              "  -point_resolution p  quantisation step of a point's offset inside its voxel\n"
              "                       (default r / %g; r / %g <= p < r)\n"
              "  -h, --help           this text\n",
              name, default_ratio, max_resolution_ratio);
}

} // namespace

int
main (int argc, char** argv)
{
  if (argc < 2 || pcl_ppss_bench::helpRequested (argc, argv))
  {
    printHelp (argv[0]);
    return argc < 2 ? EXIT_FAILURE : EXIT_SUCCESS;
  }

  pcl_ppss_bench::CommandLine command;
  if (!command.parse (argc, argv, {"-resolution", "-point_resolution"}))
    return EXIT_FAILURE;
  const std::vector<std::string>& positional = command.positional;
  if (positional.size () != 2)
  {
    print_error ("Expected IN.pcd OUT.pcd, got %zu file arguments (see -h).\n", positional.size ());
    return EXIT_FAILURE;
  }
  const std::string in_path = positional[0];
  const std::string out_path = positional[1];
  if (pcl_ppss::io::extensionOf (out_path) != ".pcd")
  {
    print_error ("%s: OUT must be a .pcd file.\n", out_path.c_str ());
    return EXIT_FAILURE;
  }

  double resolution = 0.0, point_resolution = 0.0;
  if (!command.number ("-resolution", 1e-12, 1e12, resolution) ||
      !command.number ("-point_resolution", 1e-12, 1e12, point_resolution))
    return EXIT_FAILURE;
  const bool have_resolution = resolution > 0.0, have_point_resolution = point_resolution > 0.0;
  if (!have_resolution)
  {
    print_error ("-resolution r is required (see -h).\n");
    return EXIT_FAILURE;
  }
  if (!have_point_resolution)
    point_resolution = resolution / default_ratio;
  if (point_resolution >= resolution)
  {
    print_error ("-point_resolution %g must be below -resolution %g: otherwise PCL codes one point per voxel "
                 "(voxel-grid downsampling).\n",
                 point_resolution, resolution);
    return EXIT_FAILURE;
  }
  if (resolution > max_resolution_ratio * point_resolution * (1.0 + 1e-6)) // r = 128 p itself is fine
  {
    print_error ("-resolution %g is more than %g x -point_resolution %g: PCL clamps the offsets to one byte.\n",
                 resolution, max_resolution_ratio, point_resolution);
    return EXIT_FAILURE;
  }

  // The guarded reader (PCL 1.13's PCD reader crashes on a file without a header; PCL's octree does not
  // end on NaN coordinates): the finite points, of any coordinate type.
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  std::size_t non_finite = 0;
  std::string error;
  if (!pcl_ppss::io::loadCloud (in_path, *cloud, non_finite, error))
  {
    print_error ("%s.\n", error.c_str ());
    return EXIT_FAILURE;
  }

  std::stringstream stream (std::ios::in | std::ios::out | std::ios::binary);
  auto decoded = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  double encode_seconds = 0.0, decode_seconds = 0.0;
  std::size_t bytes = 0;
  try
  {
    // showStatistics = false, iFrameRate = 30 (one frame: always an intra frame), colour off.
    Codec encoder (pcl::io::MANUAL_CONFIGURATION, false, point_resolution, resolution, false, 30, false);
    const auto t0 = std::chrono::steady_clock::now ();
    encoder.encodePointCloud (cloud, stream);
    encode_seconds = pcl_ppss_bench::secondsSince (t0);
    bytes = stream.str ().size ();

    Codec decoder (pcl::io::MANUAL_CONFIGURATION, false, point_resolution, resolution, false, 30, false);
    stream.seekg (0);
    const auto t1 = std::chrono::steady_clock::now ();
    decoder.decodePointCloud (stream, decoded);
    decode_seconds = pcl_ppss_bench::secondsSince (t1);
  }
  catch (const std::exception& e)
  {
    print_error ("%s: PCL's octree codec failed: %s\n", in_path.c_str (), e.what ());
    return EXIT_FAILURE;
  }

  // Write beside OUT, then rename: a failure never leaves a half-written OUT.
  const std::string tmp_path = out_path + ".tmp";
  {
    const int saved = getVerbosityLevel ();
    setVerbosityLevel (L_ALWAYS);
    const int status = decoded->empty () ? -1 : pcl::io::savePCDFileBinary (tmp_path, *decoded);
    setVerbosityLevel (static_cast<VERBOSITY_LEVEL> (saved));
    if (status < 0 || std::rename (tmp_path.c_str (), out_path.c_str ()) != 0)
    {
      std::remove (tmp_path.c_str ());
      print_error ("%s: could not be written (%zu decoded points).\n", out_path.c_str (), decoded->size ());
      return EXIT_FAILURE;
    }
  }

  std::printf ("bytes=%zu points_in=%zu points_out=%zu encode_seconds=%.6f decode_seconds=%.6f resolution=%.9g "
               "point_resolution=%.9g\n",
               bytes, cloud->size (), decoded->size (), encode_seconds, decode_seconds, resolution, point_resolution);
  return EXIT_SUCCESS;
}
