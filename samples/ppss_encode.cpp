// SPDX-License-Identifier: BSD-3-Clause
// ppss_encode: compress a point cloud into a progressive point set surface stream (.ppss):
// a coded base set plus one quantized, entropy-coded displacement per inserted point (Sec. 5).
// The report goes to stderr; stdout gets one line of key=value pairs (for scripts).
#include "attribute_fields.h"
#include "stage_options.h"
#include "tool_common.h"

#include <pcl_ppss/io/point_attributes.h>
#include <pcl_ppss/point_spacing.h>
#include <pcl_ppss/ppss_codec.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

using namespace pcl::console;

namespace {

void
printHelp (const char* name)
{
  print_info ("Usage: %s IN OUT.ppss [options]\n"
              "  Encodes the point cloud IN (.pcd or .ply) as a progressive point set surface: a base set\n"
              "  (a subset of IN, quantized) and levels of inserted points, each coded as one scalar\n"
              "  displacement. Decode with ppss_decode, inspect with ppss_info.\n"
              "Options:\n"
              "  -error e        error bound, a fraction of the bounding-box diagonal D: every displacement\n"
              "                  is within e D of its exact value (default 1e-4)\n"
              "  -base_error e   every base point within e D of its input point (default: -error)\n"
              "  -levels L       refinement levels, 0..16 (default: derived; 3 with -schedule uniform, 1 with\n"
              "                  -bound points)\n"
              "  -schedule s     local (default): each region stops refining at IN's own local density\n"
              "                  (format 6); uniform: every level everywhere (format 2)\n"
              "  -reference_width w  h of IN's MLS surface, the one the levels are displaced towards\n"
              "                  (default: derived from -error and IN's spacing, see docs/DESIGN.md)\n"
              "  -reference_surface s  what the levels are displaced towards: mls (default: IN's MLS\n"
              "                  surface, for a scan of a smooth surface) or points (IN's points, linearly\n"
              "                  interpolated: for IN that is a mesh's vertices)\n"
              "  -base_width h   Gaussian width h of the base-set sampler (default %.1f x IN's point\n"
              "                  spacing; old name -radius)\n"
              "  -rho r          rho_0, the first level's sampling interval (default %.1f x IN's spacing)\n"
              "                  Derived ones are made up to 2/3 octave finer while the decoded levels\n"
              "                  fall short of IN's points or leave holes (base_scale; docs/DESIGN.md)\n"
              "  -base_scale s   the derived base width and rho_0 are s x their defaults, 0.05..16\n"
              "                  (default: chosen by the encoder as above; a given scale is encoded once)\n"
              "  -order m        degree of the local polynomials, 1..4 (default 2)\n"
              "  -rounds k       Newton rounds of every reference plane, 0..64 (default 16: to convergence;\n"
              "                  1: one step from the weighted covariance plane, fewer instructions)\n"
              "  -contexts c     entropy-coder contexts: neighbourhood (default) or level (one model per\n"
              "                  level, as in the paper)\n"
              "  -kernel k       weight of every fit: compact (default; format 6 or 2) or gaussian (the\n"
              "                  paper's; format 1, what release 0.1 wrote; uniform schedule only)\n"
              "  -color_error y[,c]  colour bounds in 8-bit levels, whole numbers 0..127: luma, then chroma\n"
              "                  (c defaults to 2 y; 0,0 is lossless; default: chosen per cloud, -color_loss).\n"
              "                  IN's rgb or rgba is coded (alpha is not); else its intensity\n"
              "  -color_loss d   the coarsest colour bounds, from 8,16 down to 2,4, whose luma PSNR stays\n"
              "                  within d dB of what the decoded points allow (IN's colours moved onto them;\n"
              "                  default %g; 0..20)\n"
              "  -intensity_error e  bound on every decoded intensity, in its units (default 1/1000 of IN's\n"
              "                  intensity range)\n"
              "  -geometry_only  code xyz only\n"
              "  -bound b        what -error bounds: surface (default: the levels' displacements, so the\n"
              "                  decoded surface is within e D of IN's MLS surface) or points (every point\n"
              "                  of IN within e D of a decoded point in x, y and z: after the surface levels\n"
              "                  a points chunk codes IN on a grid of step 2 e D, format 7; ppss_decode\n"
              "                  then returns those points). An organized IN (an RGB-D frame: height > 1)\n"
              "                  is coded as its depth image instead where that is smaller (docs/DESIGN.md 5.8)\n"
              "  -point_step s   -bound points: the grid step, absolute (default 2 e D); IN's points that\n"
              "                  are multiples of s from its box's corner decode exactly\n"
              "  -surface_error e  -bound points: the surface levels' own bound (default max(e, %g))\n"
              "  -keep_duplicates  -bound points: one decoded point per point of IN (default: one per\n"
              "                  occupied grid cell)\n"
              "  -threads n      worker threads, 0 = all cores (default 0); the stream does not depend on it\n"
              "  -h, --help      this text\n"
              "stdout: input_points output_points bytes header_bytes base_points base_bytes levels\n"
              "  level_points level_bytes bits_per_displacement (lists, one entry per level)\n"
              "  mean_bits_per_displacement bits_per_input_point bits_per_output_point error_bound\n"
              "  error_bound_abs base_error_abs displacement_step schedule spacing_bytes reference_width\n"
              "  relative_noise rho0 width0 attribute (color, intensity or none) attribute_bytes\n"
              "  attribute_bits_per_input_point color_error intensity_error base_scale\n"
              "  hole_share (of IN's points, with no decoded point within 1.5 spacings; 0 when the\n"
              "  base scale was given)\n"
              "  reference_surface bound point_step points_bytes points_cells points_count\n"
              "  points_coding (image: an organized IN's depth image; octree; none)\n"
              "  points_bits_per_input_point off_surface_points (IN's points farther from the decoded\n"
              "  surface than 3 x its noise plus the surface's bound; -bound points only, else 0)\n"
              "  encode_seconds\n"
              "Fields of IN other than x, y, z and the coded attribute are dropped, with a note on stderr.\n",
              name, pcl_ppss::codec::default_base_width_over_spacing, pcl_ppss::codec::default_rho0_over_spacing,
              pcl_ppss::codec::default_color_loss, pcl_ppss::codec::default_points_surface_error_bound);
}

template <typename F>
std::string
joined (const pcl_ppss::codec::CodecStatistics& s, F value)
{
  std::string out;
  for (const auto& level : s.levels)
    out += (out.empty () ? "" : ",") + value (level);
  return out.empty () ? "-" : out;
}

/** \brief The uniform schedule refines every level everywhere: level k holds about N 4^(k-3) points
 * at the default rho_0 (measured on fandisk: 0.74 N 3.5^(k-3) for k = 3..6), (3.2 s / rho_0)^2 times
 * that for a given -rho; about 240 bytes per point while encoding (fandisk, -levels 5 to 6: 48 MB
 * more for 202,000 points more), counted as 300. Refuses before the work when that exceeds the
 * memory budget. */
bool
uniformLevelsFit (const pcl::PointCloud<pcl::PointXYZ>& cloud, int levels, double rho)
{
  double scale = 1.0;
  if (rho > 0.0)
  {
    const double spacing = pcl_ppss::estimatePointSpacing (cloud);
    if (spacing > 0.0)
      scale = pcl_ppss::densityScale (pcl_ppss::codec::default_rho0_over_spacing * spacing, rho);
  }
  const double n = static_cast<double> (cloud.size ());
  pcl_ppss::MemoryCheckNames names{"-levels", rho > 0.0 ? "-rho" : "", rho};
  return pcl_ppss::tools::checkLevelsFitMemory (names, levels,
                                                [&] (int l) { return pcl_ppss::encodedPoints (n, l, scale); });
}

/** \brief Everything the command line sets. */
struct EncodeSettings
{
  std::string in_path, out_path;
  double error = 1e-4, base_error = 0.0, base_width = 0.0, rho = 0.0, reference_width = 0.0, base_scale = 0.0;
  std::string bound = "surface";
  double point_step = 0.0, surface_error = 0.0;
  bool keep_duplicates = false;
  int levels = -1, order = 2, threads = 0, rounds = pcl_ppss::codec::EncoderOptions ().max_rounds;
  std::string contexts = "neighbourhood", schedule, reference_surface = "mls";
  pcl_ppss::mls::WeightKernel kernel = pcl_ppss::mls::WeightKernel::Compact;
  int luma_error = 0, chroma_error = 0;
  double color_loss = pcl_ppss::codec::default_color_loss;
  bool color_given = false, intensity_given = false, geometry_only = false;
  double intensity_error = 0.0;
  std::shared_ptr<const pcl_ppss::codec::PixelGrid> pixels; ///< IN's pixels, when it is organized
};

bool
parseSettings (int argc, char** argv, EncodeSettings& o)
{
  if (!pcl_ppss::tools::acceptRenamedFlags (argc, argv, {{"-radius", "-base_width"}}) ||
      !pcl_ppss::tools::inputAndOutputPaths (
        argc, argv, {"-error",           "-base_error", "-levels",        "-base_width",      "-rho",
                     "-reference_width", "-order",      "-rounds",        "-contexts",        "-kernel",
                     "-schedule",        "-threads",    "-color_error",   "-intensity_error", "-reference_surface",
                     "-bound",           "-point_step", "-surface_error", "-base_scale",      "-color_loss"},
        {"-geometry_only", "-keep_duplicates"}, o.in_path, o.out_path, ".ppss"))
    return false;
  if (!pcl_ppss::tools::parseDoubleOption (argc, argv, "-error", o.error, pcl_ppss::min_error_bound,
                                           pcl_ppss::max_error_bound) ||
      !pcl_ppss::tools::parseDoubleOption (argc, argv, "-base_error", o.base_error, 0.0, 0.5) ||
      !pcl_ppss::tools::parseLevelsOption (argc, argv, "-levels", o.levels, 0, pcl_ppss::max_encode_levels) ||
      !pcl_ppss::tools::parseIntOption (argc, argv, "-order", o.order, 1, 4) ||
      !pcl_ppss::tools::parseIntOption (argc, argv, "-rounds", o.rounds, 0, 64) ||
      !pcl_ppss::tools::parseThreadsOption (argc, argv, o.threads) ||
      !pcl_ppss::tools::parseWidthOption (argc, argv, "-base_width", o.base_width) ||
      !pcl_ppss::tools::parseWidthOption (argc, argv, "-rho", o.rho) ||
      !pcl_ppss::tools::parseDoubleOption (argc, argv, "-base_scale", o.base_scale, 0.05, 16.0) ||
      !pcl_ppss::tools::parseWidthOption (argc, argv, "-reference_width", o.reference_width) ||
      !pcl_ppss::tools::parseChoiceOption (argc, argv, "-contexts", {"neighbourhood", "level"}, o.contexts) ||
      !pcl_ppss::tools::parseChoiceOption (argc, argv, "-reference_surface", {"mls", "points"}, o.reference_surface) ||
      !pcl_ppss::tools::parseKernelOption (argc, argv, o.kernel) ||
      !pcl_ppss::tools::parseChoiceOption (argc, argv, "-bound", {"surface", "points"}, o.bound) ||
      !pcl_ppss::tools::parseDoubleOption (argc, argv, "-point_step", o.point_step, 1e-30, 1e30) ||
      !pcl_ppss::tools::parseDoubleOption (argc, argv, "-surface_error", o.surface_error, 1e-9, 0.5) ||
      !pcl_ppss::tools::parseDoubleOption (argc, argv, "-color_loss", o.color_loss, 0.0, 20.0) ||
      !pcl_ppss::tools::parseAttributeErrorOptions (argc, argv, o.luma_error, o.chroma_error, o.color_given,
                                                    o.intensity_error, o.intensity_given))
    return false;
  o.geometry_only = find_switch (argc, argv, "-geometry_only") != 0;
  o.keep_duplicates = find_switch (argc, argv, "-keep_duplicates") != 0;
  // The Gaussian kernel writes format 1, which has only the uniform schedule.
  o.schedule = o.kernel == pcl_ppss::mls::WeightKernel::Compact ? "local" : "uniform";
  if (!pcl_ppss::tools::parseChoiceOption (argc, argv, "-schedule", {"local", "uniform"}, o.schedule))
    return false;
  if (o.color_given && find_argument (argc, argv, "-color_loss") >= 0)
  {
    print_error ("-color_error gives the colour bounds and -color_loss chooses them: give one of the two.\n");
    return false;
  }
  if ((o.color_given || o.intensity_given) &&
      (o.schedule != "local" || o.kernel != pcl_ppss::mls::WeightKernel::Compact))
  {
    print_error ("-color_error and -intensity_error need the local schedule and the compact kernel (format 6).\n");
    return false;
  }
  if (o.schedule == "local" && o.kernel != pcl_ppss::mls::WeightKernel::Compact)
  {
    print_error ("-schedule local needs -kernel compact (format 1, the Gaussian's, has only the uniform schedule).\n");
    return false;
  }
  return true;
}

template <typename PointT>
void
configure (pcl_ppss::PPSSCodec<PointT>& codec, const EncodeSettings& o)
{
  codec.setErrorBound (o.error);
  codec.setBaseErrorBound (o.base_error);
  codec.setNumberOfLevels (o.levels);
  codec.setBaseGaussianWidth (o.base_width);
  codec.setSamplingInterval (o.rho);
  codec.setBaseScale (o.base_scale);
  codec.setPixelGrid (o.pixels);
  codec.setReferenceGaussianWidth (o.reference_width);
  codec.setReferenceSurface (o.reference_surface == "points" ? pcl_ppss::codec::ReferenceSurface::Points
                                                             : pcl_ppss::codec::ReferenceSurface::Mls);
  codec.setPolynomialOrder (o.order);
  codec.setMaxRounds (o.rounds);
  codec.setWeightKernel (o.kernel);
  codec.setLevelSchedule (o.schedule == "local" ? pcl_ppss::codec::LevelSchedule::Local
                                                : pcl_ppss::codec::LevelSchedule::Uniform);
  codec.setContextMode (o.contexts == "level" ? pcl_ppss::codec::ContextMode::PerLevel
                                              : pcl_ppss::codec::ContextMode::Neighbourhood);
  codec.setNumberOfThreads (static_cast<unsigned int> (o.threads));
  codec.setErrorTarget (o.bound == "points" ? pcl_ppss::codec::ErrorBound::Points
                                            : pcl_ppss::codec::ErrorBound::Surface);
  codec.setPointStep (o.point_step);
  codec.setSurfaceErrorBound (o.surface_error);
  codec.setKeepDuplicates (o.keep_duplicates);
  if (o.color_given)
    codec.setColorError (o.luma_error, o.chroma_error);
  else
    codec.setColorLoss (o.color_loss);
  if (o.intensity_given)
    codec.setIntensityError (o.intensity_error);
}

/** \brief Encodes \a cloud with PPSSCodec<PointT> into \a bytes; prints the error and returns false on failure. */
template <typename PointT>
bool
encodeCloud (const EncodeSettings& o, const pcl::PointCloud<PointT>& cloud, std::string& bytes,
             pcl_ppss::codec::CodecStatistics& statistics)
{
  pcl_ppss::PPSSCodec<PointT> codec;
  configure (codec, o);
  const pcl_ppss::tools::ProgressPrinter progress ("ppss_encode");
  codec.setProgressCallback (progress.callback ());
  std::ostringstream stream;
  bool ok;
  {
    const pcl_ppss::tools::ScopedQuietConsole quiet; // the error is printed below, once
    ok = codec.encode (cloud, stream);
  }
  if (!ok)
  {
    print_error ("%s: %s.\n", o.in_path.c_str (), pcl_ppss::tools::withoutClassTag (codec.getErrorMessage ()).c_str ());
    return false;
  }
  bytes = stream.str ();
  statistics = codec.getStatistics ();
  return true;
}

/** \brief The attribute to code (none with -geometry_only), with one stderr line for every field the
 * stream loses: never dropped silently. */
pcl_ppss::codec::AttributeKind
chooseAttribute (const EncodeSettings& o, const pcl::PCLPointCloud2& blob)
{
  auto kind = o.geometry_only ? pcl_ppss::codec::AttributeKind::None : pcl_ppss::tools::codedAttributeOf (blob);
  // Attributes need format 6: the local schedule and the compact kernel.
  if (kind != pcl_ppss::codec::AttributeKind::None &&
      (o.schedule != "local" || o.kernel != pcl_ppss::mls::WeightKernel::Compact))
  {
    print_warn (stderr, "%s: %s is coded with the local schedule and the compact kernel only: coding xyz.\n",
                o.in_path.c_str (), pcl_ppss::tools::attributeKindName (kind));
    kind = pcl_ppss::codec::AttributeKind::None;
  }
  const auto lost = pcl_ppss::tools::uncodedFields (blob, kind);
  std::string names;
  for (const auto& name : lost)
    names += (names.empty () ? "" : ", ") + name;
  const bool normals = std::find (lost.begin (), lost.end (), "normal_x") != lost.end ();
  if (!lost.empty ())
    print_warn (stderr, "%s: fields not coded, dropped from the stream: %s%s.\n", o.in_path.c_str (), names.c_str (),
                normals ? " (a decoder computes normals and curvature of its own)" : "");
  if (kind == pcl_ppss::codec::AttributeKind::Color && pcl_ppss::tools::hasTranslucentPoints (blob))
    print_warn (stderr, "%s: alpha is not coded: decoded points are opaque (alpha 255).\n", o.in_path.c_str ());
  return kind;
}

/** \brief Encodes \a cloud with the attribute \a kind of \a blob, through PPSSCodec of the point type
 * that holds it. */
bool
encodeWithAttribute (const EncodeSettings& o, const pcl::PointCloud<pcl::PointXYZ>& cloud,
                     const pcl::PCLPointCloud2& blob, pcl_ppss::codec::AttributeKind kind, std::string& bytes,
                     pcl_ppss::codec::CodecStatistics& statistics)
{
  using pcl_ppss::codec::AttributeKind;
  if (kind == AttributeKind::None)
    return encodeCloud (o, cloud, bytes, statistics);
  const auto rows = pcl_ppss::tools::attributeRowsOf (blob, kind);
  if (rows.size () != cloud.size ())
  {
    print_error ("%s: %zu attribute rows for %zu finite points.\n", o.in_path.c_str (), rows.size (), cloud.size ());
    return false;
  }
  if (kind == AttributeKind::Color)
    return encodeCloud (o, pcl_ppss::io::withAttributes<pcl::PointXYZRGBA> (cloud, rows), bytes, statistics);
  return encodeCloud (o, pcl_ppss::io::withAttributes<pcl::PointXYZI> (cloud, rows), bytes, statistics);
}

void
printReport (const EncodeSettings& o, const std::string& bytes, const pcl_ppss::codec::CodecStatistics& s)
{
  print_info (stderr,
              "Wrote %s: %zu bytes, %.3f bits per input point, %zu points decoded (%zu in the base set), %.2f s.\n",
              o.out_path.c_str (), s.total_bytes, s.bits_per_input_point, s.output_points, s.base_points, s.seconds);
  print_info (stderr, "  error bound %g x D = %g (step %g); base grid step %g\n", s.error_bound, s.guaranteed_error,
              s.displacement_step, s.grid_step);
  print_info (stderr, "  level  points    bytes     bits/displacement\n");
  print_info (stderr, "  0      %-9zu %-9zu %.2f per base point\n", s.base_points, s.base_bytes,
              8.0 * static_cast<double> (s.base_bytes) / static_cast<double> (s.base_points));
  for (std::size_t i = 0; i < s.levels.size (); ++i)
    print_info (stderr, "  %-6zu %-9zu %-9zu %.3f\n", i + 1, s.levels[i].points, s.levels[i].bytes,
                s.levels[i].bits_per_displacement);
  pcl_ppss::codec::StreamHeader header;
  pcl_ppss::codec::CodecStatistics described;
  std::string error;
  const auto* data = reinterpret_cast<const std::uint8_t*> (bytes.data ());
  pcl_ppss::codec::describeStream (data, bytes.size (), header, described, error);
  const auto kind = static_cast<pcl_ppss::codec::AttributeKind> (header.attributeFlags ());
  const double attribute_bits = 8.0 * static_cast<double> (s.attribute_bytes) / static_cast<double> (s.input_points);
  if (kind == pcl_ppss::codec::AttributeKind::Color)
    print_info (stderr, "  colour: %zu bytes, %.3f bits per input point (luma within %u, chroma within %u levels)\n",
                s.attribute_bytes, attribute_bits, header.luma_error, header.chroma_error);
  else if (kind == pcl_ppss::codec::AttributeKind::Intensity)
    print_info (stderr, "  intensity: %zu bytes, %.3f bits per input point (within %g)\n", s.attribute_bytes,
                attribute_bits, header.intensity_error);
  std::printf (
    "input_points=%zu output_points=%zu bytes=%zu header_bytes=%zu base_points=%zu base_bytes=%zu levels=%zu "
    "level_points=%s level_bytes=%s bits_per_displacement=%s mean_bits_per_displacement=%.4f "
    "bits_per_input_point=%.4f bits_per_output_point=%.4f error_bound=%g error_bound_abs=%.9g "
    "base_error_abs=%.9g displacement_step=%.9g schedule=%s spacing_bytes=%zu reference_width=%.9g relative_noise=%.4f "
    "rho0=%.9g width0=%.9g attribute=%s attribute_bytes=%zu attribute_bits_per_input_point=%.4f color_error=%u,%u "
    "intensity_error=%g base_scale=%.17g hole_share=%.4f reference_surface=%s ",
    s.input_points, s.output_points, s.total_bytes, s.header_bytes, s.base_points, s.base_bytes, s.levels.size (),
    joined (s, [] (const auto& l) { return std::to_string (l.points); }).c_str (),
    joined (s, [] (const auto& l) { return std::to_string (l.bytes); }).c_str (),
    joined (s,
            [] (const auto& l) {
              char buffer[32];
              std::snprintf (buffer, sizeof buffer, "%.4f", l.bits_per_displacement);
              return std::string (buffer);
            })
      .c_str (),
    s.mean_bits_per_displacement, s.bits_per_input_point, s.bits_per_output_point, s.error_bound, s.guaranteed_error,
    s.base_guaranteed_error, s.displacement_step, s.local_schedule ? "local" : "uniform", s.spacing_bytes,
    s.reference_width, s.relative_noise, s.levels.empty () ? 0.0 : s.levels.front ().rho,
    s.levels.empty () ? 0.0 : s.levels.front ().h, pcl_ppss::tools::attributeKindName (kind), s.attribute_bytes,
    attribute_bits, header.luma_error, header.chroma_error, header.intensity_error, s.base_scale, s.hole_share,
    s.interpolated_reference ? "points" : "mls");
  std::printf ("bound=%s point_step=%.9g points_bytes=%zu points_cells=%zu points_count=%zu points_coding=%s "
               "points_bits_per_input_point=%.4f off_surface_points=%zu encode_seconds=%.3f\n",
               s.points_bytes > 0 ? "points" : "surface", s.point_step, s.points_bytes, s.points_cells, s.points_count,
               s.points_bytes == 0 ? "none" : (s.points_image ? "image" : "octree"),
               8.0 * static_cast<double> (s.points_bytes) / static_cast<double> (s.input_points), s.off_surface_points,
               s.seconds);
  if (s.points_bytes > 0)
    print_info (stderr,
                "  points: %zu bytes (%.3f bits per input point), %s %zu cells of step %g, %zu points; %zu of IN's "
                "points off the surface\n",
                s.points_bytes, 8.0 * static_cast<double> (s.points_bytes) / static_cast<double> (s.input_points),
                s.points_image ? "a depth image, within half of" : "an octree of", s.points_cells, s.point_step,
                s.points_count, s.off_surface_points);
}

} // namespace

int
main (int argc, char** argv)
{
  if (int exit_code = 0; pcl_ppss::tools::helpRequested (argc, argv, printHelp, exit_code))
    return exit_code;
  EncodeSettings o;
  if (!parseSettings (argc, argv, o))
    return EXIT_FAILURE;
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl::PCLPointCloud2 blob;
  std::size_t non_finite = 0;
  std::vector<std::uint32_t> pixels;
  if (!pcl_ppss::tools::loadCloud (o.in_path, cloud, non_finite, &blob, &pixels))
    return EXIT_FAILURE;
  if (blob.height > 1 && pixels.size () == cloud.size ())
    o.pixels = std::make_shared<pcl_ppss::codec::PixelGrid> (
      pcl_ppss::codec::PixelGrid{blob.width, blob.height, std::move (pixels)});
  if (o.schedule == "uniform" && !uniformLevelsFit (cloud, o.levels < 0 ? 3 : o.levels, o.rho))
    return EXIT_FAILURE;
  print_info (stderr, "Loaded %s: %zu points (%zu non-finite skipped).\n", o.in_path.c_str (), cloud.size (),
              non_finite);
  const auto kind = chooseAttribute (o, blob);
  std::string bytes;
  pcl_ppss::codec::CodecStatistics statistics;
  if (!encodeWithAttribute (o, cloud, blob, kind, bytes, statistics))
    return EXIT_FAILURE;
  blob = {};
  if (!pcl_ppss::tools::saveBytesAtomically (o.out_path, std::vector<std::uint8_t> (bytes.begin (), bytes.end ())))
    return EXIT_FAILURE;
  printReport (o, bytes, statistics);
  return EXIT_SUCCESS;
}
