// SPDX-License-Identifier: BSD-3-Clause
// ppss_tile_encode: cut a cloud (one or several files) into tiles and encode each, with a halo of its
// neighbours' points, as an independent progressive stream of a tiled container (.ppsst).
// The report goes to stderr; stdout gets one line of key=value pairs (for scripts).
#include "tool_common.h"

#include <pcl_ppss/codec/tile_binning.h>
#include <pcl_ppss/codec/tile_container.h>
#include <pcl_ppss/io/cloud_chunks.h>
#include <pcl_ppss/io/container_header.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>

#include <atomic>
#include <functional>
#include <numeric>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

using namespace pcl::console;

namespace {

void
printHelp (const char* name)
{
  print_info ("Usage: %s IN [IN2 ...] OUT.ppsst [options]\n"
              "  Encodes the points of every IN (.pcd or .ply; several files are one cloud) as a tiled\n"
              "  container: tiles in x and y, each an independent .ppss stream of its points and a halo of\n"
              "  its neighbours', with an index of their boxes, points and level byte ranges. Decode with\n"
              "  ppss_tile_decode (a region, a view or all), inspect with ppss_info.\n"
              "Options (one of -tile_size and -tile_points):\n"
              "  -tile_size s    square tiles of side s in x and y, from the cloud's box corner\n"
              "  -tile_points n  median splits until no tile holds more than n points\n"
              "  -halo w         halo width in x and y (default %.0f x the point spacing)\n"
              "  -error e        every displacement within e D, D the whole cloud's diagonal (default 1e-4)\n"
              "  -levels L       refinement levels of every tile (default: derived per tile)\n"
              "  -jobs n         tiles encoded at once (default 1; each then uses one thread); the\n"
              "                  container does not depend on it\n"
              "  -threads n      worker threads of each tile with -jobs 1, 0 = all cores (default 0)\n"
              "  -scratch DIR    with -tile_size, the inputs are read in chunks and binned into one scratch\n"
              "                  file per tile in DIR (default: a new directory beside OUT, removed after):\n"
              "                  memory follows the tile size, not the cloud's\n"
              "  -in_memory      with -tile_size, load the whole cloud instead (the same container)\n"
              "  -h, --help      this text\n"
              "stdout: tiles input_points halo_points bytes index_bytes bits_per_input_point halo_fraction\n"
              "  out_of_core encode_seconds\n",
              name, pcl_ppss::codec::halo_over_spacing);
}

struct TileSettings
{
  std::vector<std::string> inputs;
  std::string out_path;
  pcl_ppss::codec::TilingOptions tiling;
  pcl_ppss::codec::EncoderOptions encoder;
  int jobs = 1;
  bool in_memory = false;
  std::string scratch;
};

bool
parseSettings (int argc, char** argv, TileSettings& o)
{
  std::vector<std::string> positional;
  const std::vector<std::string> flags = {"-tile_size", "-tile_points", "-halo",    "-error",
                                          "-levels",    "-jobs",        "-threads", "-scratch"};
  if (!pcl_ppss::tools::splitArguments (argc, argv, flags, {"-in_memory"}, positional))
    return false;
  o.in_memory = find_switch (argc, argv, "-in_memory") != 0;
  if (const int at = find_argument (argc, argv, "-scratch"); at >= 0 && at + 1 < argc)
    o.scratch = argv[at + 1];
  if (positional.size () < 2 || pcl_ppss::tools::extensionOf (positional.back ()) != ".ppsst")
  {
    print_error ("expected IN [IN2 ...] OUT.ppsst (the output's extension .ppsst).\n");
    return false;
  }
  o.out_path = positional.back ();
  o.inputs.assign (positional.begin (), positional.end () - 1);
  if (!pcl_ppss::tools::checkOutputPaths ({o.out_path}, o.inputs))
    return false;
  double tile_points = 0.0;
  int threads = 0;
  if (!pcl_ppss::tools::parseDoubleOption (argc, argv, "-tile_size", o.tiling.tile_size, 1e-12, 1e15) ||
      !pcl_ppss::tools::parseDoubleOption (argc, argv, "-tile_points", tile_points, 1000.0, 1e12) ||
      !pcl_ppss::tools::parseDoubleOption (argc, argv, "-halo", o.tiling.halo, 1e-12, 1e15) ||
      !pcl_ppss::tools::parseDoubleOption (argc, argv, "-error", o.encoder.error_bound, 1e-9, 0.5) ||
      !pcl_ppss::tools::parseIntOption (argc, argv, "-levels", o.encoder.levels, 0, 16) ||
      !pcl_ppss::tools::parseIntOption (argc, argv, "-jobs", o.jobs, 1, 256) ||
      !pcl_ppss::tools::parseThreadsOption (argc, argv, threads))
    return false;
  o.tiling.tile_points = static_cast<std::size_t> (tile_points);
  if ((o.tiling.tile_size > 0.0) == (o.tiling.tile_points > 0))
  {
    print_error ("give one of -tile_size s and -tile_points n.\n");
    return false;
  }
  o.encoder.threads = o.jobs > 1 ? 1u : static_cast<unsigned int> (threads);
  return true;
}

/** \brief The points of every input, in order, as one cloud. */
bool
loadInputs (const std::vector<std::string>& inputs, pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  for (const auto& path : inputs)
  {
    pcl::PointCloud<pcl::PointXYZ> part;
    std::size_t non_finite = 0;
    if (!pcl_ppss::tools::loadCloud (path, part, non_finite))
      return false;
    print_info (stderr, "Loaded %s: %zu points (%zu non-finite skipped).\n", path.c_str (), part.size (), non_finite);
    cloud += part;
  }
  return true;
}

/** \brief Runs \a encode (t, tile, error) for every tile, \a jobs at a time; false (the first failure
 * printed) on an error. */
bool
encodeTiles (std::size_t count, int jobs,
             const std::function<bool (std::uint32_t, pcl_ppss::codec::EncodedTile&, std::string&)>& encode,
             std::vector<pcl_ppss::codec::EncodedTile>& tiles)
{
  tiles.assign (count, {});
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex mutex;
  std::string first_error;
  const pcl_ppss::tools::ProgressPrinter progress ("ppss_tile_encode");
  const auto report = progress.callback ();
  const auto work = [&] {
    for (std::size_t t; (t = next++) < count;)
    {
      std::string error;
      const bool ok = encode (static_cast<std::uint32_t> (t), tiles[t], error);
      const std::lock_guard<std::mutex> lock (mutex);
      if (!ok && first_error.empty ())
        first_error = error;
      report (++done, count);
    }
  };
  std::vector<std::thread> workers;
  for (int j = 1; j < jobs; ++j)
    workers.emplace_back (work);
  work ();
  for (auto& w : workers)
    w.join ();
  if (!first_error.empty ())
    print_error ("%s.\n", first_error.c_str ());
  return first_error.empty ();
}

/** \brief \a encoded (codec::encodeTile's result), with this tool's remedy added to \a error when it
 * failed: the codec's own advice names ppss_encode's options. */
bool
withRemedy (bool encoded, std::string& error)
{
  if (!encoded)
    error += "; larger tiles (-tile_size, -tile_points) hold more points";
  return encoded;
}

/** \brief Whether the cloud of \a header's box has an extent (error printed when not): a cloud of
 * one repeated point has no surface and no diagonal for the error bound. */
bool
hasExtent (const pcl_ppss::codec::ContainerIndex& header)
{
  if (header.diagonal > 0.0)
    return true;
  print_error ("the cloud to encode has no extent (all %llu points are equal).\n",
               static_cast<unsigned long long> (header.input_points));
  return false;
}

/** \brief The whole cloud in memory: planTiles, tileMembers, then every tile. */
bool
encodeInMemory (const TileSettings& o, pcl_ppss::codec::ContainerIndex& header,
                std::vector<pcl_ppss::codec::EncodedTile>& tiles)
{
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl_ppss::codec::TilePlan plan;
  std::string error;
  if (!loadInputs (o.inputs, cloud))
    return false;
  if (!pcl_ppss::codec::planTiles (cloud, o.tiling, plan, error))
  {
    print_error ("%s.\n", error.c_str ());
    return false;
  }
  header = pcl_ppss::io::containerHeader (cloud, o.encoder.error_bound, plan.halo);
  if (!hasExtent (header))
    return false;
  print_info (stderr, "%zu tiles, halo %g.\n", plan.boxes.size (), plan.halo);
  std::vector<std::vector<std::uint32_t>> own, halo;
  pcl_ppss::codec::tileMembers (cloud, plan, own, halo);
  return encodeTiles (
    plan.boxes.size (), o.jobs,
    [&] (std::uint32_t t, pcl_ppss::codec::EncodedTile& tile, std::string& message) {
      return withRemedy (
        pcl_ppss::codec::encodeTile (cloud, plan, t, own[t], halo[t], header.diagonal, o.encoder, tile, message),
        message);
    },
    tiles);
}

/** \brief Out of core: the inputs binned into scratch files (three passes in chunks), then every tile
 * read back with its halo. */
bool
encodeOutOfCore (const TileSettings& o, pcl_ppss::codec::ContainerIndex& header,
                 std::vector<pcl_ppss::codec::EncodedTile>& tiles)
{
  pcl_ppss::io::FileChunks chunks (o.inputs);
  std::string directory = o.scratch.empty () ? o.out_path + ".scratch.XXXXXX" : o.scratch;
  if (o.scratch.empty () && !mkdtemp (directory.data ()))
  {
    print_error ("%s: cannot make a scratch directory.\n", directory.c_str ());
    return false;
  }
  pcl_ppss::codec::BinnedTiles binned;
  std::string error;
  const bool binned_ok =
    pcl_ppss::codec::binTiles (chunks, o.tiling.tile_size, o.tiling.halo, directory, binned, error);
  if (binned_ok)
    header = pcl_ppss::io::containerHeader (binned, o.encoder.error_bound);
  bool ok = binned_ok && hasExtent (header);
  if (ok)
  {
    print_info (stderr, "Read %llu points in chunks%s; %zu tiles, halo %g, scratch files in %s.\n",
                static_cast<unsigned long long> (binned.points), chunks.streamed () ? "" : " (some files whole)",
                binned.plan.boxes.size (), binned.plan.halo, directory.c_str ());
    ok = encodeTiles (
      binned.plan.boxes.size (), o.jobs,
      [&] (std::uint32_t t, pcl_ppss::codec::EncodedTile& tile, std::string& message) {
        pcl::PointCloud<pcl::PointXYZ> points;
        std::size_t own_count = 0;
        if (!pcl_ppss::codec::loadTile (binned, t, points, own_count, message))
          return false;
        return withRemedy (
          pcl_ppss::codec::encodeTile (points, own_count, binned.plan, t, header.diagonal, o.encoder, tile, message),
          message);
      },
      tiles);
  }
  else if (!binned_ok)
    print_error ("%s.\n", error.c_str ());
  pcl_ppss::codec::removeTileFiles (binned);
  if (o.scratch.empty ())
    rmdir (directory.c_str ());
  return ok;
}

} // namespace

int
main (int argc, char** argv)
{
  if (int exit_code = 0; pcl_ppss::tools::helpRequested (argc, argv, printHelp, exit_code))
    return exit_code;
  TileSettings o;
  if (!parseSettings (argc, argv, o))
    return EXIT_FAILURE;
  for (const auto& path : o.inputs) // every file readable before any is read
    if (!pcl_ppss::tools::checkInputFile (path))
      return EXIT_FAILURE;
  TicToc timer;
  timer.tic ();
  pcl_ppss::codec::ContainerIndex header; // io::containerHeader, by either encoder
  std::vector<pcl_ppss::codec::EncodedTile> tiles;
  const bool out_of_core = o.tiling.tile_size > 0.0 && !o.in_memory;
  if (!(out_of_core ? encodeOutOfCore (o, header, tiles) : encodeInMemory (o, header, tiles)))
    return EXIT_FAILURE;
  const std::vector<std::uint8_t> bytes = pcl_ppss::codec::writeContainer (header, tiles);
  if (!pcl_ppss::tools::saveBytesAtomically (o.out_path, bytes))
    return EXIT_FAILURE;
  std::size_t halo_points = 0, stream_bytes = 0;
  for (const auto& t : tiles)
    halo_points += t.entry.halo_points, stream_bytes += t.stream.size ();
  const double seconds = timer.toc () / 1000.0;
  const double n = static_cast<double> (header.input_points);
  const double bits = 8.0 * static_cast<double> (bytes.size ()) / n;
  print_info (
    stderr, "Wrote %s: %zu tiles, %zu bytes, %.3f bits per input point, halos %.1f%% of the points, %.2f s.\n",
    o.out_path.c_str (), tiles.size (), bytes.size (), bits, 100.0 * static_cast<double> (halo_points) / n, seconds);
  std::printf ("tiles=%zu input_points=%llu halo_points=%zu bytes=%zu index_bytes=%zu bits_per_input_point=%.4f "
               "halo_fraction=%.4f out_of_core=%d encode_seconds=%.3f\n",
               tiles.size (), static_cast<unsigned long long> (header.input_points), halo_points, bytes.size (),
               bytes.size () - stream_bytes - pcl_ppss::codec::container_header_bytes, bits,
               static_cast<double> (halo_points) / n, out_of_core ? 1 : 0, seconds);
  return EXIT_SUCCESS;
}
