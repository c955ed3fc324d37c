// SPDX-License-Identifier: BSD-3-Clause
// ppss_info: what a .ppss stream holds (header and a per-level table), without decoding it.
#include "tool_common.h"

#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/codec/container_reader.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <string>

using namespace pcl::console;

namespace {

/** \brief The stream's header lines; false (error printed) when describeStream refuses it. */
bool
printStreamHeader (const std::string& path, const std::vector<std::uint8_t>& bytes,
                   pcl_ppss::codec::StreamHeader& header, pcl_ppss::codec::CodecStatistics& s)
{
  std::string error;
  if (!pcl_ppss::codec::describeStream (bytes.data (), bytes.size (), header, s, error))
  {
    print_error ("%s: %s.\n", path.c_str (), error.c_str ());
    return false;
  }
  const double d = header.diagonal ();
  std::printf ("%s: ppss stream, format version %u, %zu bytes\n", path.c_str (), header.version, bytes.size ());
  std::printf ("  input points       %llu\n", static_cast<unsigned long long> (header.input_points));
  std::printf ("  bounding box       [%g %g %g] .. [%g %g %g], diagonal D = %g\n", header.box_min.x (),
               header.box_min.y (), header.box_min.z (), header.box_max.x (), header.box_max.y (), header.box_max.z (),
               d);
  std::printf ("  error bound        %g x D: displacement step %g (error <= %g)\n", header.error_bound,
               header.displacement_step, 0.5 * header.displacement_step);
  std::printf ("  base set grid      step %g, %u bits per axis (error <= %g)\n", header.grid_step, header.grid_depth,
               s.base_guaranteed_error);
  const std::string support = header.kernel () == pcl_ppss::mls::WeightKernel::Compact
                                ? "support sqrt(6) h"
                                : "cutoff " + std::to_string (header.cutoff) + " h";
  std::printf ("  fits               degree %u, %s kernel, %s, %u plane rounds; contexts: %s\n",
               header.polynomial_order, pcl_ppss::mls::toString (header.kernel ()), support.c_str (), header.max_rounds,
               header.context_mode == pcl_ppss::codec::ContextMode::PerLevel ? "one model per level" : "neighbourhood");
  std::printf ("  header             %zu bytes\n", s.header_bytes);
  if (s.local_schedule)
    std::printf ("  level schedule     local: a spacing chunk of %zu bytes (R's density at every base point)\n",
                 s.spacing_bytes);
  else
    std::printf ("  level schedule     uniform\n");
  if (header.hasRefineRegion ())
    std::printf (
      "  refine region      [%g %g] .. [%g %g] in x and y, each step within %g rho of it (a tile's own box)\n",
      header.region.min.x (), header.region.min.y (), header.region.max.x (), header.region.max.y (),
      header.region.margin);
  return true;
}

/** \brief The attribute line and the level table of a described stream. */
void
printStreamLevels (const pcl_ppss::codec::StreamHeader& header, const pcl_ppss::codec::CodecStatistics& s)
{
  const auto kind = static_cast<pcl_ppss::codec::AttributeKind> (header.attributeFlags ());
  if (kind == pcl_ppss::codec::AttributeKind::Color)
    std::printf ("  colour             YCoCg-R, luma within %u, chroma within %u levels: %zu bytes (%zu in the base "
                 "set's chunk), %.3f bits per input point\n",
                 header.luma_error, header.chroma_error, s.attribute_bytes, s.base_attribute_bytes,
                 8.0 * static_cast<double> (s.attribute_bytes) /
                   static_cast<double> (std::max<std::uint64_t> (header.input_points, 1)));
  else if (kind == pcl_ppss::codec::AttributeKind::Intensity)
    std::printf ("  intensity          within %g: %zu bytes (%zu in the base set's chunk), %.3f bits per input point\n",
                 header.intensity_error, s.attribute_bytes, s.base_attribute_bytes,
                 8.0 * static_cast<double> (s.attribute_bytes) /
                   static_cast<double> (std::max<std::uint64_t> (header.input_points, 1)));
  const bool attributes = kind != pcl_ppss::codec::AttributeKind::None;
  std::printf ("\n  level  points     bytes      bits/displacement  step        rho         h%s\n",
               attributes ? "           attribute bytes" : "");
  const auto attribute_column = [attributes] (std::size_t bytes) {
    return attributes ? " " + std::to_string (bytes) : std::string ();
  };
  std::printf ("  0      %-10zu %-10zu %-18s -           -           -%s%s\n", s.base_points, s.base_bytes,
               (std::to_string (8.0 * static_cast<double> (s.base_bytes) /
                                static_cast<double> (std::max<std::size_t> (s.base_points, 1)))
                  .substr (0, 6) +
                " /base pt")
                 .c_str (),
               attributes ? "          " : "", attribute_column (s.base_attribute_bytes).c_str ());
  for (std::size_t i = 0; i < s.levels.size (); ++i)
  {
    const auto& l = s.levels[i];
    std::printf (attributes ? "  %-6zu %-10zu %-10zu %-18.3f %-11.4g %-11.4g %-11.4g%s\n"
                            : "  %-6zu %-10zu %-10zu %-18.3f %-11.4g %-11.4g %.4g%s\n",
                 i + 1, l.points, l.bytes, l.bits_per_displacement, header.displacement_step, l.rho, l.h,
                 attribute_column (l.attribute_bytes).c_str ());
  }
  const double input = static_cast<double> (header.input_points);
  if (s.points_bytes > 0)
  {
    std::printf ("  points %-10zu %-10zu %.3f per input point: IN %s of step %g (each point within %g), "
                 "%zu cells\n",
                 s.points_count, s.points_bytes, 8.0 * static_cast<double> (s.points_bytes) / input,
                 s.points_image ? "as its depth image, for a grid" : "on a grid", s.point_step, 0.5 * s.point_step,
                 s.points_cells);
    std::printf ("  off the surface    %zu of IN's points (%.2f%%): farther from IN's own MLS surface than 3 x its "
                 "noise, where the MLS fit does not represent them\n",
                 s.off_surface_points, 100.0 * static_cast<double> (s.off_surface_points) / input);
    std::printf ("\n  total: %zu points (%zu on the surface) in %zu bytes: %.3f bits per input point, %.3f per point\n",
                 s.points_count, s.output_points, s.total_bytes, s.bits_per_input_point,
                 8.0 * static_cast<double> (s.total_bytes) / static_cast<double> (s.points_count));
  }
  else
  {
    if (header.hasPointsLayer () && s.truncated)
      std::printf ("  points             the stream is cut before its points chunk ends: it decodes to its surface\n");
    std::printf ("\n  total: %zu points in %zu bytes: %.3f bits per input point, %.3f per point, %.3f per "
                 "displacement\n",
                 s.output_points, s.total_bytes, s.bits_per_input_point, s.bits_per_output_point,
                 s.mean_bits_per_displacement);
  }
  if (s.truncated)
    std::printf ("  the stream is cut short: %zu of its %d levels are complete\n", s.levels.size (),
                 s.levels_in_stream);
}

/** \brief Whether every tile's stream is whole and sound: each chunk's CRC-32 (describeStream), and
 * its levels those its entry names (codec::matchesEntry); false (\a error set) at the first that is not. */
bool
checkTileStreams (const pcl_ppss::codec::ContainerIndex& index, const std::vector<std::uint8_t>& bytes,
                  std::string& error)
{
  for (std::uint32_t t = 0; t < index.tiles.size (); ++t)
  {
    const auto& e = index.tiles[t];
    pcl_ppss::codec::StreamHeader header;
    pcl_ppss::codec::CodecStatistics s;
    if (!pcl_ppss::codec::describeStream (bytes.data () + e.offset, e.size, header, s, error))
    {
      error = "tile " + std::to_string (t) + ": " + error;
      return false;
    }
    if (!pcl_ppss::codec::matchesEntry (e, t, e.levels.size () - 1, s, error))
      return false;
    if (s.total_bytes != e.size)
    {
      error = "tile " + std::to_string (t) + ": its stream reads as " + std::to_string (s.total_bytes) +
              " bytes, its entry gives it " + std::to_string (e.size);
      return false;
    }
  }
  return true;
}

/** \brief A tiled container's header and a table of its tiles (the index's CRCs checked, and every
 * tile's stream: its chunks' CRCs and its levels against its entry). */
bool
printContainer (const std::string& path, const std::vector<std::uint8_t>& bytes)
{
  pcl_ppss::codec::ContainerReader reader;
  std::string error;
  if (!reader.open (pcl_ppss::codec::bufferBytes (bytes), bytes.size (), error) || !reader.readEntries (error) ||
      !checkTileStreams (reader.index (), bytes, error))
  {
    print_error ("%s: %s.\n", path.c_str (), error.c_str ());
    return false;
  }
  const auto& index = reader.index ();
  const std::uint64_t index_end =
    index.version == 1 ? pcl_ppss::codec::container_header_bytes + index.index_bytes : index.entry_offsets.back ();
  std::printf ("%s: tiled ppss container, version %u, %zu bytes, %zu tiles\n", path.c_str (), index.version,
               bytes.size (), index.tiles.size ());
  std::printf ("  input points       %llu\n", static_cast<unsigned long long> (index.input_points));
  std::printf ("  bounding box       [%g %g %g] .. [%g %g %g], diagonal D = %g\n", index.box_min.x (),
               index.box_min.y (), index.box_min.z (), index.box_max.x (), index.box_max.y (), index.box_max.z (),
               index.diagonal);
  std::printf ("  error bound        %g x D; halo %g\n", index.error_bound, index.halo);
  std::printf ("  header and index   %llu bytes", static_cast<unsigned long long> (index_end));
  if (index.version > 1)
    std::printf (" (directory %llu, entries %llu)", static_cast<unsigned long long> (index.index_bytes),
                 static_cast<unsigned long long> (index.entry_offsets.back () - index.entry_offsets.front ()));
  std::printf ("\n");
  std::printf ("\n  tile  box (x, y)                              points     halo       levels  bytes      "
               "bytes by level\n");
  for (std::size_t t = 0; t < index.tiles.size (); ++t)
  {
    const auto& e = index.tiles[t];
    std::string prefixes;
    for (const auto& l : e.levels)
      prefixes += (prefixes.empty () ? "" : ",") + std::to_string (l.prefix_bytes);
    char box[96];
    std::snprintf (box, sizeof box, "[%.9g %.9g]..[%.9g %.9g]", e.box.min.x (), e.box.min.y (), e.box.max.x (),
                   e.box.max.y ());
    std::printf ("  %-5zu %-41s %-10llu %-10llu %-7zu %-10llu %s\n", t, box,
                 static_cast<unsigned long long> (e.input_points), static_cast<unsigned long long> (e.halo_points),
                 e.levels.size () - 1, static_cast<unsigned long long> (e.size), prefixes.c_str ());
  }
  return true;
}

} // namespace

int
main (int argc, char** argv)
{
  if (argc != 2 || find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help"))
  {
    print_info ("Usage: %s IN.ppss | IN.ppsst\n"
                "  Prints the header of the stream IN.ppss and a table of its levels: points, bytes, bits\n"
                "  per displacement, sampling interval rho and width h. Checks every chunk's CRC-32; does\n"
                "  not decode. For a tiled container (ppss_tile_encode), its header and a table of its\n"
                "  tiles: box, points, halo points, levels and the bytes of each level's stream prefix;\n"
                "  checks the index and every tile's stream (each chunk's CRC-32, its levels' sizes).\n",
                argv[0]);
    return argc == 2 ? EXIT_SUCCESS : EXIT_FAILURE;
  }
  const std::string path = argv[1];
  std::vector<std::uint8_t> bytes;
  if (!pcl_ppss::tools::readFileBytes (path, bytes))
    return EXIT_FAILURE;
  if (bytes.size () >= 4 && std::memcmp (bytes.data (), "PPST", 4) == 0)
    return printContainer (path, bytes) ? EXIT_SUCCESS : EXIT_FAILURE;
  pcl_ppss::codec::StreamHeader header;
  pcl_ppss::codec::CodecStatistics s;
  if (!printStreamHeader (path, bytes, header, s))
    return EXIT_FAILURE;
  printStreamLevels (header, s);
  return EXIT_SUCCESS;
}
