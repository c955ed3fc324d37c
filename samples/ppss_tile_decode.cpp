// SPDX-License-Identifier: BSD-3-Clause
// ppss_tile_decode: decode a tiled container (ppss_tile_encode's output), all of it, a box region or
// a view, reading only the directory, and the entries and stream prefixes of the tiles and levels it needs.
// The report goes to stderr; stdout gets one line of key=value pairs (for scripts).
#include "stage_options.h"
#include "tool_common.h"

#include <pcl_ppss/codec/container_reader.h>

#include <pcl/common/io.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

using namespace pcl::console;

namespace {

void
printHelp (const char* name)
{
  print_info ("Usage: %s IN.ppsst OUT [options]\n"
              "  Decodes the tiled container IN.ppsst to the point cloud OUT (.pcd or .ply) with normals,\n"
              "  curvature and the fields level and tile. Reads the header and the tiles' directory, then of\n"
              "  every tile it needs its entry and the stream prefix that holds the level it needs.\n"
              "Options:\n"
              "  -level k        levels 0..k of every tile (default: all)\n"
              "  -roi x0,y0,z0,x1,y1,z1  only the points in this box (and only the tiles that reach it)\n"
              "  -view_point x,y,z  each tile's level from its distance d to the eye: the coarsest whose\n"
              "                  spacing is at most a d (-view_angle a, default 0.002 rad)\n"
              "  -threads n      worker threads, 0 = all cores (default 0); the output does not depend on it\n"
              "  -h, --help      this text\n"
              "stdout: tiles tiles_read points bytes_read container_bytes decode_seconds\n",
              name);
}

struct DecodeSettings
{
  std::string in_path, out_path;
  int level = -1;
  unsigned int threads = 0;
  bool has_roi = false, has_eye = false;
  std::vector<double> roi, eye;
  double view_angle = 0.002;
};

bool
parseSettings (int argc, char** argv, DecodeSettings& o)
{
  if (!pcl_ppss::tools::inputAndOutputPaths (argc, argv, {"-level", "-roi", "-view_point", "-view_angle", "-threads"},
                                             {}, o.in_path, o.out_path))
    return false;
  int threads = 0;
  if (!pcl_ppss::tools::parseIntOption (argc, argv, "-level", o.level, 0, pcl_ppss::tools::maxStreamLevel ()) ||
      !pcl_ppss::tools::parseThreadsOption (argc, argv, threads) ||
      !pcl_ppss::tools::parseDoubleOption (argc, argv, "-view_angle", o.view_angle, 1e-9, 1.0) ||
      !pcl_ppss::tools::parseNumberListOption (argc, argv, "-roi", 6, o.roi, o.has_roi) ||
      !pcl_ppss::tools::parseNumberListOption (argc, argv, "-view_point", 3, o.eye, o.has_eye))
    return false;
  o.threads = static_cast<unsigned int> (threads);
  if (!o.has_eye && pcl::console::find_argument (argc, argv, "-view_angle") >= 0)
  {
    print_error ("-view_angle needs -view_point.\n");
    return false;
  }
  if (o.has_eye && o.level >= 0)
  {
    print_error ("-view_point chooses each tile's level: give it or -level, not both.\n");
    return false;
  }
  if (o.has_roi && !(o.roi[0] <= o.roi[3] && o.roi[1] <= o.roi[4] && o.roi[2] <= o.roi[5]))
  {
    print_error ("-roi x0,y0,z0,x1,y1,z1: expected x0 <= x1, y0 <= y1 and z0 <= z1.\n");
    return false;
  }
  return true;
}

/** \brief The byte ranges of the file \a in, counted in \a bytes_read. */
pcl_ppss::codec::ContainerReader::ReadBytes
countedFileBytes (std::ifstream& in, std::uint64_t& bytes_read)
{
  return [&in, &bytes_read] (std::uint64_t offset, std::uint64_t size, std::vector<std::uint8_t>& out) {
    out.resize (size);
    in.clear ();
    in.seekg (static_cast<std::streamoff> (offset));
    in.read (reinterpret_cast<char*> (out.data ()), static_cast<std::streamsize> (size));
    bytes_read += size;
    return static_cast<std::uint64_t> (in.gcount ()) == size;
  };
}

/** \brief The level to decode of tile \a t (-1: not needed); false (\a error set) when its entry
 * cannot be read. A region reads the entries of the tiles that own part of it; a view, every entry. */
bool
levelOf (pcl_ppss::codec::ContainerReader& reader, std::uint32_t t, const DecodeSettings& o, int& level,
         std::string& error)
{
  level = -1;
  if (o.has_roi)
  {
    bool reached = false;
    if (!reader.reaches (t, Eigen::Vector3d (o.roi[0], o.roi[1], o.roi[2]),
                         Eigen::Vector3d (o.roi[3], o.roi[4], o.roi[5]), reached, error))
      return false;
    if (!reached)
      return true;
  }
  if (!reader.readEntry (t, error))
    return false;
  const auto& tile = reader.index ().tiles[t];
  const int last = static_cast<int> (tile.levels.size ()) - 1;
  if (!o.has_eye)
  {
    level = o.level < 0 ? last : std::min (o.level, last);
    return true;
  }
  const double dx = std::max ({0.0, tile.box.min.x () - o.eye[0], o.eye[0] - tile.box.max.x ()});
  const double dy = std::max ({0.0, tile.box.min.y () - o.eye[1], o.eye[1] - tile.box.max.y ()});
  const double dz = std::max ({0.0, tile.z_min - o.eye[2], o.eye[2] - tile.z_max});
  const double wanted = o.view_angle * std::sqrt (dx * dx + dy * dy + dz * dz);
  level = 0;
  while (level < last && tile.levels[static_cast<std::size_t> (level)].spacing > wanted)
    ++level;
  return true;
}

struct Decoded
{
  pcl::PointCloud<pcl::PointNormal> points;
  std::vector<float> level, tile;
};

/** \brief Tile \a t's owned points of levels 0..\a level (within the ROI, when given) into \a out. */
bool
decodeTile (pcl_ppss::codec::ContainerReader& reader, std::uint32_t t, int level, const DecodeSettings& o, Decoded& out)
{
  std::vector<std::uint8_t> stream;
  std::string error;
  if (!reader.readPrefix (t, static_cast<std::size_t> (level), stream, error))
  {
    print_error ("%s: %s.\n", o.in_path.c_str (), error.c_str ());
    return false;
  }
  pcl_ppss::codec::DecoderOptions options;
  options.max_level = level;
  options.threads = o.threads;
  pcl_ppss::refine::Hierarchy hierarchy;
  pcl_ppss::codec::CodecStatistics statistics;
  if (!pcl_ppss::codec::decodePointSet (stream.data (), stream.size (), options, hierarchy, statistics, error))
  {
    print_error ("%s: tile %u: %s.\n", o.in_path.c_str (), t, error.c_str ());
    return false;
  }
  // A stream read as cut short, or of other level sizes or point counts than its entry's, is corrupt or
  // forged: refused, never decoded to fewer points in silence.
  const auto& entry = reader.index ().tiles[t];
  if (!pcl_ppss::codec::matchesEntry (entry, t, static_cast<std::size_t> (level), statistics, error))
  {
    print_error ("%s: %s.\n", o.in_path.c_str (), error.c_str ());
    return false;
  }
  pcl::PointCloud<pcl::PointNormal> decoded;
  pcl_ppss::hierarchyToCloud (hierarchy, decoded);
  const auto owned = pcl_ppss::codec::ownedPoints (reader.plan (), t, hierarchy, decoded.size ());
  if (owned.size () != entry.levels[static_cast<std::size_t> (level)].points)
  {
    print_error ("%s: tile %u: %zu of its points decode at level %d, its entry says %llu (corrupt).\n",
                 o.in_path.c_str (), t, owned.size (), level,
                 static_cast<unsigned long long> (entry.levels[static_cast<std::size_t> (level)].points));
    return false;
  }
  for (const std::uint32_t i : owned)
  {
    const auto& p = decoded[i];
    if (o.has_roi && !(p.x >= o.roi[0] && p.x <= o.roi[3] && p.y >= o.roi[1] && p.y <= o.roi[4] && p.z >= o.roi[2] &&
                       p.z <= o.roi[5]))
      continue;
    out.points.push_back (p);
    out.level.push_back (static_cast<float> (hierarchy.levelOf (i)));
    out.tile.push_back (static_cast<float> (t));
  }
  return true;
}

} // namespace

int
main (int argc, char** argv)
{
  if (int exit_code = 0; pcl_ppss::tools::helpRequested (argc, argv, printHelp, exit_code))
    return exit_code;
  DecodeSettings o;
  std::size_t file_size = 0;
  if (!parseSettings (argc, argv, o) || !pcl_ppss::tools::checkInputFile (o.in_path, &file_size))
    return EXIT_FAILURE;
  TicToc timer;
  timer.tic ();
  std::ifstream in (o.in_path, std::ios::binary);
  std::uint64_t bytes_read = 0;
  pcl_ppss::codec::ContainerReader reader;
  std::string error;
  if (!reader.open (countedFileBytes (in, bytes_read), file_size, error))
  {
    print_error ("%s: %s.\n", o.in_path.c_str (), error.c_str ());
    return EXIT_FAILURE;
  }
  const auto& index = reader.index ();
  Decoded out;
  std::size_t tiles_read = 0;
  for (std::uint32_t t = 0; t < index.tiles.size (); ++t)
  {
    int level = -1;
    if (!levelOf (reader, t, o, level, error))
    {
      print_error ("%s: %s.\n", o.in_path.c_str (), error.c_str ());
      return EXIT_FAILURE;
    }
    if (level < 0)
      continue;
    if (!decodeTile (reader, t, level, o, out))
      return EXIT_FAILURE;
    ++tiles_read;
  }
  pcl::PCLPointCloud2 cloud;
  out.points.width = static_cast<std::uint32_t> (out.points.size ());
  out.points.height = 1;
  pcl::toPCLPointCloud2 (out.points, cloud);
  pcl_ppss::tools::appendFloatFields (cloud, {"level", "tile"}, {&out.level, &out.tile});
  if (!pcl_ppss::tools::saveCloudAtomically (o.out_path, cloud))
    return EXIT_FAILURE;
  const double seconds = timer.toc () / 1000.0;
  print_info (stderr, "Decoded %s: %zu of %zu tiles, %zu points, %llu of %zu bytes read, %.2f s; wrote %s.\n",
              o.in_path.c_str (), tiles_read, index.tiles.size (), out.points.size (),
              static_cast<unsigned long long> (bytes_read), file_size, seconds, o.out_path.c_str ());
  std::printf ("tiles=%zu tiles_read=%zu points=%zu bytes_read=%llu container_bytes=%zu decode_seconds=%.3f\n",
               index.tiles.size (), tiles_read, out.points.size (), static_cast<unsigned long long> (bytes_read),
               file_size, seconds);
  return EXIT_SUCCESS;
}
