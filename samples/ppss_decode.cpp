// SPDX-License-Identifier: BSD-3-Clause
// ppss_decode: decode a .ppss stream (ppss_encode's output), or any prefix of one, to a point cloud.
// The report goes to stderr; stdout gets one line of key=value pairs (for scripts).
#include "attribute_fields.h"
#include "stage_options.h"
#include "tool_common.h"

#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/ppss_codec.h>

#include <pcl/common/io.h>
#include <pcl/conversions.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

using namespace pcl::console;

namespace {

void
printHelp (const char* name)
{
  print_info ("Usage: %s IN.ppss OUT [options]\n"
              "  Decodes the stream IN.ppss to the point cloud OUT (.pcd or .ply) with normals, curvature\n"
              "  and the fields level (0 = base set) and displacement. A stream cut short decodes to the\n"
              "  complete levels it holds (the report says how many). A stream with colour or intensity\n"
              "  (ppss_encode of a cloud with rgb/rgba or intensity) adds the field rgb or intensity.\n"
              "Options:\n"
              "  -level k      decode levels 0..k only (default: all)\n"
              "  -gains g0,g1,...  the band filter's level gains: scale the displacements of level i + 1 by g_i\n"
              "                (0 smooths that band away, 2 doubles it; missing entries 1)\n"
              "  -adaptive L   L more levels after the decoded ones, by MLS upsampling, only where the\n"
              "                target spacing below asks (default 2 when one is given, else 0; without\n"
              "                a target: everywhere)\n"
              "%s"
              "  -max_points N at most N points in all: the last adaptive level that does not fit keeps\n"
              "                the points the target wants most (never drops a coded point)\n"
              "  -plane_normals  no normals of the surface: each point's insertion plane's, curvature 0\n"
              "                (formats 1-7: skips the final pass, about a fifth of the decoding)\n"
              "  -final_pass   format 8: normals and curvature from one more projection of every point\n"
              "                onto the decoded surface, as formats 1-7 (default: from the levels' own\n"
              "                projections, which costs nothing); positions are the same\n"
              "  -geometry_only  skip the stream's colour or intensity (not decoded, not checked)\n"
              "  -surface      a stream with a bound on its points (ppss_encode -bound points): decode its\n"
              "                surface levels, not its points (default: the points, with the field level\n"
              "                = levels + 1, their normals and colour those of their nearest surface point)\n"
              "  -threads n    worker threads, 0 = all cores (default 0); the output does not depend on it\n"
              "  -h, --help    this text\n"
              "stdout: levels_decoded levels_in_stream truncated adaptive_levels points bytes_read attribute\n"
              "  attribute_levels points_layer decode_seconds\n",
              name, pcl_ppss::tools::targetSpacingHelp ());
}

/** \brief -adaptive L without a target or -max_points refines everywhere: about 4x the stream's
 * points per level (300 bytes each, as ppss_encode's estimate); refused before the work when that
 * exceeds the memory budget. An unreadable stream is left to the decoder's own message. */
bool
adaptiveLevelsFit (const std::string& path, int adaptive)
{
  std::vector<std::uint8_t> bytes;
  pcl_ppss::codec::StreamHeader header;
  pcl_ppss::codec::CodecStatistics s;
  std::string error;
  if (!pcl_ppss::tools::readFileBytes (path, bytes))
    return false;
  if (!pcl_ppss::codec::describeStream (bytes.data (), bytes.size (), header, s, error))
    return true;
  const double n = static_cast<double> (s.output_points);
  return pcl_ppss::tools::checkLevelsFitMemory ({"-adaptive", "", 0.0}, adaptive,
                                                [n] (int l) { return pcl_ppss::refinedPoints (n, l, 1.0); });
}

/** \brief A format-7 stream's decoded points as a cloud: xyz, normals, curvature 0, the field level
 * (\a level for all) and displacement (0), and their colour or intensity. */
pcl::PCLPointCloud2
pointsCloud (const pcl_ppss::PPSSCodec<pcl::PointXYZ>& codec, int level)
{
  const auto& points = codec.getDecodedPoints ();
  pcl::PointCloud<pcl::PointNormal> cloud;
  pcl_ppss::decodedPointsToCloud (points, pcl_ppss::codec::AttributeKind::None, cloud);
  std::vector<float> levels (cloud.size (), static_cast<float> (level)), displacements (cloud.size (), 0.0f);
  return pcl_ppss::tools::cloudWithFloatFields (cloud, {"level", "displacement"}, {&levels, &displacements});
}

/** \brief Writes what was decoded: the points of a format-7 stream, else the levels (\a count points). */
bool
writeDecoded (const std::string& out_path, const pcl_ppss::PPSSCodec<pcl::PointXYZ>& codec, std::size_t count)
{
  const auto& points = codec.getDecodedPoints ();
  pcl_ppss::codec::DecodedAttributes attributes = codec.getDecodedAttributes ();
  pcl::PCLPointCloud2 out;
  if (points.present)
  {
    out = pointsCloud (codec, codec.getStatistics ().levels_in_stream + 1);
    attributes.values = points.attributes;
  }
  else
    out = pcl_ppss::tools::levelCloud (codec.getHierarchy (), count);
  return pcl_ppss::tools::appendDecodedAttributes (out, attributes) &&
         pcl_ppss::tools::saveCloudAtomically (out_path, out);
}

} // namespace

int
main (int argc, char** argv)
{
  if (int exit_code = 0; pcl_ppss::tools::helpRequested (argc, argv, printHelp, exit_code))
    return exit_code;
  std::string in_path, out_path;
  std::vector<std::string> flags = {"-level", "-threads", "-gains", "-adaptive", "-max_points"};
  flags.insert (flags.end (), pcl_ppss::tools::targetSpacingFlags ().begin (),
                pcl_ppss::tools::targetSpacingFlags ().end ());
  if (!pcl_ppss::tools::inputAndOutputPaths (
        argc, argv, flags, {"-plane_normals", "-final_pass", "-geometry_only", "-surface"}, in_path, out_path))
    return EXIT_FAILURE;
  int level = -1, threads = 0, adaptive = -1;
  double max_points = 0.0;
  std::vector<double> gains;
  pcl_ppss::refine::TargetSpacing target;
  std::string target_text;
  if (!pcl_ppss::tools::parseIntOption (argc, argv, "-level", level, 0, pcl_ppss::tools::maxStreamLevel ()) ||
      !pcl_ppss::tools::parseThreadsOption (argc, argv, threads) ||
      !pcl_ppss::tools::parseIntOption (argc, argv, "-adaptive", adaptive, 0, 8) ||
      !pcl_ppss::tools::parseDoubleOption (argc, argv, "-max_points", max_points, 1.0, 1e12) ||
      !pcl_ppss::tools::parseGainsOption (argc, argv, gains) ||
      !pcl_ppss::tools::parseTargetSpacingOptions (argc, argv, target, target_text))
    return EXIT_FAILURE;
  if (adaptive < 0)
    adaptive = target ? 2 : 0;
  pcl_ppss::PPSSCodec<pcl::PointXYZ> codec;
  codec.setNumberOfThreads (static_cast<unsigned int> (threads));
  codec.setProgressCallback (pcl_ppss::tools::makeProgressPrinter ("ppss_decode"));
  codec.setLevelGains (gains);
  codec.setComputeNormals (find_switch (argc, argv, "-plane_normals") == 0);
  codec.setFinalPass (find_switch (argc, argv, "-final_pass") != 0);
  codec.setKeepAttributes (find_switch (argc, argv, "-geometry_only") == 0);
  codec.setDecodePoints (find_switch (argc, argv, "-surface") == 0);
  if (max_points > 0.0 && std::floor (max_points) != max_points)
  {
    print_error ("-max_points %g: expected a whole number.\n", max_points);
    return EXIT_FAILURE;
  }
  if (max_points > 0.0 && adaptive == 0)
  {
    print_error ("-max_points bounds the adaptive levels: give -adaptive L or a target spacing.\n");
    return EXIT_FAILURE;
  }
  if (adaptive > 0 && !target && max_points == 0.0 && !adaptiveLevelsFit (in_path, adaptive))
    return EXIT_FAILURE;
  codec.setAdaptiveRefinement (adaptive, target, static_cast<std::size_t> (max_points));
  if (!target_text.empty ())
    print_info (stderr, "Adaptive refinement: %d levels, target spacing: %s.\n", adaptive, target_text.c_str ());
  pcl::PointCloud<pcl::PointNormal> cloud;
  if (!pcl_ppss::tools::decodeStreamFile (in_path, codec, cloud, level) ||
      !pcl_ppss::tools::checkFinitePoints (in_path, cloud))
    return EXIT_FAILURE;
  const auto& s = codec.getStatistics ();
  const auto& hierarchy = codec.getHierarchy ();
  if (s.truncated)
    print_warn (stderr, "%s is cut short: it holds %zu of its %d levels completely; decoded those.\n", in_path.c_str (),
                s.levels.size (), s.levels_in_stream);
  const auto& attributes = codec.getDecodedAttributes ();
  if (attributes.kind != pcl_ppss::codec::AttributeKind::None && attributes.values.size () < hierarchy.points.size ())
    print_warn (stderr, "%s is cut inside an attribute chunk: %s for the first %zu points (levels 0..%d), 0 after.\n",
                in_path.c_str (), pcl_ppss::tools::attributeKindName (attributes.kind), attributes.values.size (),
                attributes.levels);
  const std::size_t decoded_points = cloud.size ();
  pcl::PointCloud<pcl::PointNormal> ().swap (cloud); // written from the codec's hierarchy: not held twice
  if (!writeDecoded (out_path, codec, decoded_points))
    return EXIT_FAILURE;
  const std::size_t coded_levels = s.levels.size ();
  for (std::size_t i = coded_levels; i < hierarchy.statistics.size (); ++i)
  {
    const auto& step = hierarchy.statistics[i];
    print_info (stderr,
                "  adaptive level %zu: rho %.4g, %zu points inserted, %zu candidates not wanted there, %zu beyond "
                "the point budget, %.2f s\n",
                i + 1, step.parameters.rho, step.inserted, step.rejected_density, step.rejected_budget, step.seconds);
  }
  print_info (stderr, "Decoded %s: levels 0..%zu of %d%s, %zu points (%zu in the base set), %.2f s; wrote %s.\n",
              in_path.c_str (), coded_levels, s.levels_in_stream,
              adaptive > 0 ? (" + " + std::to_string (adaptive) + " adaptive").c_str () : "", decoded_points,
              s.base_points, s.seconds, out_path.c_str ());
  std::printf ("levels_decoded=%zu levels_in_stream=%d truncated=%d adaptive_levels=%d points=%zu bytes_read=%zu "
               "attribute=%s attribute_levels=%d points_layer=%d decode_seconds=%.3f\n",
               coded_levels, s.levels_in_stream, s.truncated ? 1 : 0, adaptive, decoded_points, s.total_bytes,
               pcl_ppss::tools::attributeKindName (attributes.kind), attributes.levels,
               codec.getDecodedPoints ().present ? 1 : 0, s.seconds);
  return EXIT_SUCCESS;
}
