// SPDX-License-Identifier: BSD-3-Clause
// ppss_base: the base point set P_0 of a progressive point set surface (Fleishman et al. 2003,
// Sec. 4.2): a subset of the input, no two points within h, the input covered to h.
#include "tool_common.h"

#include <pcl_ppss/ppss_base_sampler.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

using namespace pcl::console;

namespace {

constexpr std::uint64_t default_seed = 0x5eed;

void
printHelp (const char* name)
{
  print_info ("Usage: %s IN OUT [options]\n"
              "  Writes the base point set P_0 of IN (.pcd or .ply): the points of IN whose local reference\n"
              "  plane barely changes when their h-ball is removed, no two closer than h (Sec. 4.2 of the\n"
              "  PPSS paper), in the format of OUT's extension.\n"
              "Options:\n"
              "  -width h       Gaussian width h of the planes, also the exclusion radius of the base\n"
              "                 points (default: derived by the schedule, printed; old name -radius)\n"
              "  -schedule s    local (default): the encoder's base set (ppss_encode's, without its\n"
              "                 quantization): h = 3.4 x IN's spacing x a base scale, finer (0.79, 0.63)\n"
              "                 while the levels ppss_refine -reference IN builds from it fall short of IN\n"
              "                 (fewer than 95%% of its points, or over 2%% of them in holes);\n"
              "                 uniform: h = %g x the mean point spacing, one sampling\n"
              "  -epsilon e     maximum normal deviation 1 - |<n_R, n_Q>|, in [0, 1] (default 0.01)\n"
              "  -seed s        seed of the visiting order, a decimal or 0x-hex 64-bit integer (default 0x%llx)\n"
              "  -no_coverage   skip the coverage pass (which admits every point farther than h from the\n"
              "                 base set, so that the whole input is covered)\n"
              "  -threads n     worker threads, 0 = all cores (default 0); the output does not depend on it\n"
              "  -h, --help     this text\n",
              name, pcl_ppss::default_base_h_over_spacing, static_cast<unsigned long long> (default_seed));
}

/** \brief -seed: a decimal or 0x-prefixed hexadecimal unsigned 64-bit integer. */
bool
parseSeedOption (int argc, char** argv, std::uint64_t& seed)
{
  const int at = find_argument (argc, argv, "-seed");
  if (at < 0)
    return true;
  if (at + 1 >= argc)
  {
    print_error ("-seed needs a value.\n");
    return false;
  }
  const std::string text = argv[at + 1];
  const bool hex = text.size () > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X');
  const std::string digits = hex ? text.substr (2) : text;
  const char* allowed = hex ? "0123456789abcdefABCDEF" : "0123456789";
  if (digits.empty () || digits.find_first_not_of (allowed) != std::string::npos)
  {
    print_error ("-seed %s: expected a non-negative integer (decimal or 0x-hex).\n", text.c_str ());
    return false;
  }
  errno = 0;
  const unsigned long long parsed = std::strtoull (digits.c_str (), nullptr, hex ? 16 : 10);
  if (errno == ERANGE)
  {
    print_error ("-seed %s: larger than 64 bits.\n", text.c_str ());
    return false;
  }
  seed = static_cast<std::uint64_t> (parsed);
  return true;
}

} // namespace

int
main (int argc, char** argv)
{
  if (int exit_code = 0; pcl_ppss::tools::helpRequested (argc, argv, printHelp, exit_code))
    return exit_code;
  std::string in_path, out_path;
  if (!pcl_ppss::tools::acceptRenamedFlags (argc, argv, {{"-radius", "-width"}}) ||
      !pcl_ppss::tools::inputAndOutputPaths (argc, argv, {"-width", "-epsilon", "-seed", "-threads", "-schedule"},
                                             {"-no_coverage"}, in_path, out_path))
    return EXIT_FAILURE;
  std::string schedule = "local";
  if (!pcl_ppss::tools::parseChoiceOption (argc, argv, "-schedule", {"local", "uniform"}, schedule))
    return EXIT_FAILURE;
  const bool local = schedule == "local";

  double width = 0.0, epsilon = 0.01;
  int threads = 0;
  std::uint64_t seed = default_seed;
  if (!pcl_ppss::tools::parseWidthOption (argc, argv, "-width", width) ||
      !pcl_ppss::tools::parseDoubleOption (argc, argv, "-epsilon", epsilon, 0.0, 1.0) ||
      !parseSeedOption (argc, argv, seed) || !pcl_ppss::tools::parseThreadsOption (argc, argv, threads))
    return EXIT_FAILURE;
  const bool coverage = !find_switch (argc, argv, "-no_coverage");

  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  std::size_t non_finite = 0;
  pcl::console::TicToc timer;
  timer.tic ();
  if (!pcl_ppss::tools::loadCloud (in_path, *cloud, non_finite))
    return EXIT_FAILURE;
  print_info ("Loaded %s: %zu points (%zu non-finite skipped) in %.0f ms.\n", in_path.c_str (), cloud->size (),
              non_finite, timer.toc ());

  if (!local && width == 0.0 &&
      !pcl_ppss::tools::deriveWidth (*cloud, pcl_ppss::default_base_h_over_spacing, in_path, width))
    return EXIT_FAILURE;

  pcl_ppss::PPSSBaseSampler<pcl::PointXYZ> sampler;
  sampler.setInputCloud (cloud);
  sampler.setGaussianWidth (width);
  sampler.setLevelSchedule (local ? pcl_ppss::codec::LevelSchedule::Local : pcl_ppss::codec::LevelSchedule::Uniform);
  sampler.setMaxNormalDeviation (epsilon);
  sampler.setSeed (seed);
  sampler.setCoveragePass (coverage);
  sampler.setNumberOfThreads (static_cast<unsigned int> (threads));
  sampler.setProgressCallback (pcl_ppss::tools::makeProgressPrinter ("ppss_base"));
  pcl::PointCloud<pcl::PointXYZ> output;
  timer.tic ();
  {
    const pcl_ppss::tools::ScopedQuietConsole quiet; // the error is printed below, once
    sampler.filter (output);
  }
  const double ms = timer.toc ();
  if (output.empty ())
  {
    const std::string reason = sampler.getErrorMessage ().empty ()
                                 ? "no base point was selected"
                                 : pcl_ppss::tools::withoutClassTag (sampler.getErrorMessage ());
    print_error ("%s: %s (h = %g).\n", in_path.c_str (), reason.c_str (), width);
    return EXIT_FAILURE;
  }
  const auto& stats = sampler.getStatistics ();
  if (local && width == 0.0)
    print_info ("Derived -width %g (the local schedule's: %g x the point spacing x the base scale %g).\n", stats.h,
                pcl_ppss::codec::default_base_width_over_spacing, sampler.getUsedBaseScale ());
  const double percent = 100.0 * static_cast<double> (output.size ()) / static_cast<double> (stats.reference_points);
  print_info ("Base set: %zu of %zu points (%.2f%%) in %.0f ms, h = %g, epsilon = %g, seed = 0x%llx.\n", output.size (),
              stats.reference_points, percent, ms, stats.h, epsilon, static_cast<unsigned long long> (seed));
  print_info ("  selection: %zu tested, %zu accepted, %zu rejected (normals), %zu rejected (degenerate); "
              "coverage pass: %s%zu added; %zu plane tests run.\n",
              stats.tested, stats.accepted, stats.rejected_deviation, stats.rejected_degenerate,
              coverage ? "" : "off, ", stats.coverage_added, stats.speculative_tests);
  const auto& check = sampler.getBaseScaleCoverage ();
  print_info ("  schedule: %s, base scale %g%s", schedule.c_str (), sampler.getUsedBaseScale (),
              check.measured > 0 ? "" : ".\n");
  if (check.measured > 0)
    print_info (" (its levels without quantization: %.4f of IN's points, %.4f of them in holes).\n", check.point_ratio,
                check.hole_share);
  if (!pcl_ppss::tools::saveCloudAtomically (out_path, output))
    return EXIT_FAILURE;
  print_info ("Wrote %s (%zu points).\n", out_path.c_str (), output.size ());
  return EXIT_SUCCESS;
}
