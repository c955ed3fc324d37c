// SPDX-License-Identifier: BSD-3-Clause
// ppss_encode: compress a point cloud into a progressive point set surface stream (.ppss):
// a coded base set plus one quantized, entropy-coded displacement per inserted point (Sec. 5).
// The report goes to stderr; stdout gets one line of key=value pairs (for scripts).
#include "tool_common.h"

#include <pcl_ppss/point_spacing.h>
#include <pcl_ppss/ppss_codec.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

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
              "  -levels L       refinement levels, 0..16 (default: derived; 3 with -schedule uniform)\n"
              "  -schedule s     local (default): each region stops refining at IN's own local density\n"
              "                  (format 3); uniform: every level everywhere (format 2)\n"
              "  -reference_width w  h of IN's MLS surface, the one the levels are displaced towards\n"
              "                  (default: derived from -error and IN's spacing, see docs/DESIGN.md)\n"
              "  -base_width h   Gaussian width h of the base-set sampler (default %.1f x IN's point\n"
              "                  spacing; old name -radius)\n"
              "  -rho r          rho_0, the first level's sampling interval (default %.1f x IN's spacing)\n"
              "  -order m        degree of the local polynomials, 1..4 (default 2)\n"
              "  -contexts c     entropy-coder contexts: neighbourhood (default) or level (one model per\n"
              "                  level, as in the paper)\n"
              "  -kernel k       weight of every fit: compact (default; format 3 or 2) or gaussian (the\n"
              "                  paper's; format 1, what release 0.1 wrote; uniform schedule only)\n"
              "  -threads n      worker threads, 0 = all cores (default 0); the stream does not depend on it\n"
              "  -h, --help      this text\n"
              "stdout: input_points output_points bytes header_bytes base_points base_bytes levels\n"
              "  level_points level_bytes bits_per_displacement (lists, one entry per level)\n"
              "  mean_bits_per_displacement bits_per_input_point bits_per_output_point error_bound\n"
              "  error_bound_abs base_error_abs displacement_step schedule spacing_bytes reference_width\n"
              "  relative_noise rho0 width0 encode_seconds\n",
              name, pcl_ppss::codec::default_base_width_over_spacing, pcl_ppss::codec::default_rho0_over_spacing);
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
      scale = std::pow (pcl_ppss::codec::default_rho0_over_spacing * spacing / rho, 2.0);
  }
  const double n = static_cast<double> (cloud.size ());
  return pcl_ppss::tools::checkLevelsFitMemory (
    "-levels", levels, [&] (int l) { return n + scale * n * std::pow (4.0, l - 3) * 4.0 / 3.0; }, 300.0);
}

} // namespace

int
main (int argc, char** argv)
{
  if (int exit_code = 0; pcl_ppss::tools::helpRequested (argc, argv, printHelp, exit_code))
    return exit_code;
  std::string in_path, out_path;
  if (!pcl_ppss::tools::acceptRenamedFlags (argc, argv, {{"-radius", "-base_width"}}) ||
      !pcl_ppss::tools::inputAndOutputPaths (argc, argv,
                                             {"-error", "-base_error", "-levels", "-base_width", "-rho",
                                              "-reference_width", "-order", "-contexts", "-kernel", "-schedule",
                                              "-threads"},
                                             {}, in_path, out_path, ".ppss"))
    return EXIT_FAILURE;
  double error = 1e-4, base_error = 0.0, base_width = 0.0, rho = 0.0, reference_width = 0.0;
  int levels = -1, order = 2, threads = 0;
  if (!pcl_ppss::tools::parseDoubleOption (argc, argv, "-error", error, 1e-9, 0.5) ||
      !pcl_ppss::tools::parseDoubleOption (argc, argv, "-base_error", base_error, 0.0, 0.5) ||
      !pcl_ppss::tools::parseIntOption (argc, argv, "-levels", levels, 0, 16) ||
      !pcl_ppss::tools::parseIntOption (argc, argv, "-order", order, 1, 4) ||
      !pcl_ppss::tools::parseIntOption (argc, argv, "-threads", threads, 0, 1024) ||
      !pcl_ppss::tools::parseWidthOption (argc, argv, "-base_width", base_width) ||
      !pcl_ppss::tools::parseWidthOption (argc, argv, "-rho", rho) ||
      !pcl_ppss::tools::parseWidthOption (argc, argv, "-reference_width", reference_width))
    return EXIT_FAILURE;
  std::string contexts = "neighbourhood";
  pcl_ppss::mls::WeightKernel kernel = pcl_ppss::mls::WeightKernel::Compact;
  if (!pcl_ppss::tools::parseChoiceOption (argc, argv, "-contexts", {"neighbourhood", "level"}, contexts) ||
      !pcl_ppss::tools::parseKernelOption (argc, argv, kernel))
    return EXIT_FAILURE;
  // The Gaussian kernel writes format 1, which has only the uniform schedule.
  std::string schedule = kernel == pcl_ppss::mls::WeightKernel::Compact ? "local" : "uniform";
  if (!pcl_ppss::tools::parseChoiceOption (argc, argv, "-schedule", {"local", "uniform"}, schedule))
    return EXIT_FAILURE;
  if (schedule == "local" && kernel != pcl_ppss::mls::WeightKernel::Compact)
  {
    print_error ("-schedule local needs -kernel compact (format 1, the Gaussian's, has only the uniform schedule).\n");
    return EXIT_FAILURE;
  }

  pcl::PointCloud<pcl::PointXYZ> cloud;
  std::size_t non_finite = 0;
  if (!pcl_ppss::tools::loadCloud (in_path, cloud, non_finite))
    return EXIT_FAILURE;

  if (schedule == "uniform" && !uniformLevelsFit (cloud, levels < 0 ? 3 : levels, rho))
    return EXIT_FAILURE;
  print_info (stderr, "Loaded %s: %zu points (%zu non-finite skipped).\n", in_path.c_str (), cloud.size (), non_finite);

  pcl_ppss::PPSSCodec<pcl::PointXYZ> codec;
  codec.setErrorBound (error);
  codec.setBaseErrorBound (base_error);
  codec.setNumberOfLevels (levels);
  codec.setBaseGaussianWidth (base_width);
  codec.setSamplingInterval (rho);
  codec.setReferenceGaussianWidth (reference_width);
  codec.setPolynomialOrder (order);
  codec.setWeightKernel (kernel);
  codec.setLevelSchedule (schedule == "local" ? pcl_ppss::codec::LevelSchedule::Local
                                              : pcl_ppss::codec::LevelSchedule::Uniform);
  codec.setContextMode (contexts == "level" ? pcl_ppss::codec::ContextMode::PerLevel
                                            : pcl_ppss::codec::ContextMode::Neighbourhood);
  codec.setNumberOfThreads (static_cast<unsigned int> (threads));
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
    print_error ("%s: %s.\n", in_path.c_str (), pcl_ppss::tools::withoutClassTag (codec.getErrorMessage ()).c_str ());
    return EXIT_FAILURE;
  }
  const std::string bytes = stream.str ();
  if (!pcl_ppss::tools::saveBytesAtomically (out_path, std::vector<std::uint8_t> (bytes.begin (), bytes.end ())))
    return EXIT_FAILURE;

  const auto& s = codec.getStatistics ();
  print_info (stderr,
              "Wrote %s: %zu bytes, %.3f bits per input point, %zu points decoded (%zu in the base set), %.2f s.\n",
              out_path.c_str (), s.total_bytes, s.bits_per_input_point, s.output_points, s.base_points, s.seconds);
  print_info (stderr, "  error bound %g x D = %g (step %g); base grid step %g\n", s.error_bound, s.guaranteed_error,
              s.displacement_step, s.grid_step);
  print_info (stderr, "  level  points    bytes     bits/displacement\n");
  print_info (stderr, "  0      %-9zu %-9zu %.2f per base point\n", s.base_points, s.base_bytes,
              8.0 * static_cast<double> (s.base_bytes) / static_cast<double> (s.base_points));
  for (std::size_t i = 0; i < s.levels.size (); ++i)
    print_info (stderr, "  %-6zu %-9zu %-9zu %.3f\n", i + 1, s.levels[i].points, s.levels[i].bytes,
                s.levels[i].bits_per_displacement);
  std::printf (
    "input_points=%zu output_points=%zu bytes=%zu header_bytes=%zu base_points=%zu base_bytes=%zu levels=%zu "
    "level_points=%s level_bytes=%s bits_per_displacement=%s mean_bits_per_displacement=%.4f "
    "bits_per_input_point=%.4f bits_per_output_point=%.4f error_bound=%g error_bound_abs=%.9g "
    "base_error_abs=%.9g displacement_step=%.9g schedule=%s spacing_bytes=%zu reference_width=%.9g relative_noise=%.4f "
    "rho0=%.9g width0=%.9g encode_seconds=%.3f\n",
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
    s.levels.empty () ? 0.0 : s.levels.front ().h, s.seconds);
  return EXIT_SUCCESS;
}
