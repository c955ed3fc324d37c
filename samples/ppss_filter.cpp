// SPDX-License-Identifier: BSD-3-Clause
// ppss_filter: the band filter (Fleishman et al. 2003, Sec. 7: levels are bands of the shape's
// spectrum): a level gain per level on the displacements of a .ppss stream or of a cloud's levels.
// The report goes to stderr; stdout gets one line of key=value pairs (for scripts).
#include "stage_options.h"
#include "tool_common.h"

#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/point_spacing.h>
#include <pcl_ppss/ppss_base_sampler.h>
#include <pcl_ppss/ppss_codec.h>
#include <pcl_ppss/ppss_refiner.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace pcl::console;

namespace {

void
printHelp (const char* name)
{
  print_info ("Usage: %s IN OUT -gains g0,g1,... [options]\n"
              "  Scales the displacements of level i + 1 by g_i (0 removes that band of detail, 1 keeps\n"
              "  it, 2 doubles it; missing entries 1) and writes the filtered surface to OUT (.pcd or .ply)\n"
              "  with normals, the mean curvature in the curvature field, and the fields level and\n"
              "  displacement (the scaled one). IN is a .ppss stream (decoded, then filtered) or a point\n"
              "  cloud (.pcd/.ply: its levels are built first, as ppss_encode builds them, without\n"
              "  quantization). Gains 0 from some level on rebuild those levels by plain MLS upsampling.\n"
              "Options:\n"
              "  -gains g0,g1,...  the gains (required)\n"
              "  -level k      a stream: filter levels 0..k only (default: all)\n"
              "  -levels L     a cloud: refinement steps (default 3)\n"
              "  -threads n    worker threads, 0 = all cores (default 0); the output does not depend on it\n"
              "  -h, --help    this text\n"
              "stdout: points levels mean_abs_curvature (of levels 2.., 1/length) seconds\n",
              name);
}

/** \brief The options after IN OUT; false (error printed) on a bad one. */
struct FilterOptions
{
  std::vector<double> gains;
  int level = -1, levels = 3, threads = 0;
};

bool
parseFilterOptions (int argc, char** argv, const std::string& in_path, FilterOptions& o)
{
  if (!pcl_ppss::tools::parseGainsOption (argc, argv, o.gains) ||
      !pcl_ppss::tools::parseIntOption (argc, argv, "-level", o.level, 0, pcl_ppss::tools::maxStreamLevel ()) ||
      !pcl_ppss::tools::parseLevelsOption (argc, argv, "-levels", o.levels, 1, pcl_ppss::max_refine_levels) ||
      !pcl_ppss::tools::parseThreadsOption (argc, argv, o.threads))
    return false;
  if (o.gains.empty ())
  {
    print_error ("-gains g0,g1,... is required (see %s -h).\n", argv[0]);
    return false;
  }
  const bool is_stream = pcl_ppss::tools::extensionOf (in_path) == ".ppss";
  if (!is_stream && !pcl_ppss::tools::isCloudExtension (in_path))
  {
    print_error ("%s: expected a .ppss stream or a .pcd/.ply cloud.\n", in_path.c_str ());
    return false;
  }
  if (!is_stream && find_argument (argc, argv, "-level") >= 0)
  {
    print_error ("-level applies to a .ppss input; for a cloud use -levels.\n");
    return false;
  }
  return true;
}

/** \brief A stream: decoded with the gains applied. */
bool
filterStream (const std::string& in_path, const FilterOptions& o, pcl::PointCloud<pcl::PointNormal>& output,
              pcl_ppss::refine::Hierarchy& hierarchy)
{
  pcl_ppss::PPSSCodec<pcl::PointXYZ> codec;
  codec.setNumberOfThreads (static_cast<unsigned int> (o.threads));
  codec.setProgressCallback (pcl_ppss::tools::makeProgressPrinter ("ppss_filter"));
  codec.setLevelGains (o.gains);
  codec.setCurvatureField (pcl_ppss::CurvatureField::MeanCurvature);
  if (!pcl_ppss::tools::decodeStreamFile (in_path, codec, output, o.level))
    return false;
  hierarchy = codec.getHierarchy ();
  return true;
}

/** \brief A cloud: its base set and levels built as ppss_encode builds them, with the gains applied. */
bool
filterCloud (const std::string& in_path, const FilterOptions& o, pcl::PointCloud<pcl::PointNormal>& output,
             pcl_ppss::refine::Hierarchy& hierarchy)
{
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  std::size_t non_finite = 0;
  if (!pcl_ppss::tools::loadCloud (in_path, *cloud, non_finite))
    return false;
  // The levels as ppss_encode's uniform schedule: about N 4^(L-3) points at level L, 300 bytes each.
  const double n = static_cast<double> (cloud->size ());
  if (!pcl_ppss::tools::checkLevelsFitMemory ({"-levels", "", 0.0}, o.levels,
                                              [n] (int l) { return pcl_ppss::encodedPoints (n, l, 1.0); }))
    return false;
  const double spacing = pcl_ppss::estimatePointSpacing (*cloud);
  if (!(spacing > 0.0))
  {
    print_error ("%s: cannot estimate its point spacing (fewer than 9 points, or no extent).\n", in_path.c_str ());
    return false;
  }
  pcl_ppss::PPSSBaseSampler<pcl::PointXYZ> sampler;
  sampler.setInputCloud (cloud);
  sampler.setGaussianWidth (pcl_ppss::codec::default_base_width_over_spacing * spacing);
  sampler.setNumberOfThreads (static_cast<unsigned int> (o.threads));
  auto base = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  {
    const pcl_ppss::tools::ScopedQuietConsole quiet;
    sampler.filter (*base);
  }
  if (base->empty ())
  {
    print_error ("%s: no base point was selected (h = %g).\n", in_path.c_str (), sampler.getUsedGaussianWidth ());
    return false;
  }
  pcl_ppss::PPSSRefiner<pcl::PointXYZ, pcl::PointNormal> refiner;
  refiner.setInputCloud (base);
  refiner.setReferenceCloud (cloud);
  refiner.setLevelSchedule (pcl_ppss::codec::LevelSchedule::Uniform); // the uniform schedule's levels, as above
  refiner.setNumberOfLevels (o.levels);
  refiner.setSamplingInterval (pcl_ppss::codec::default_rho0_over_spacing * spacing);
  refiner.setLevelGains (o.gains);
  refiner.setCurvatureField (pcl_ppss::CurvatureField::MeanCurvature);
  refiner.setNumberOfThreads (static_cast<unsigned int> (o.threads));
  refiner.setProgressCallback (pcl_ppss::tools::makeProgressPrinter ("ppss_filter"));
  {
    const pcl_ppss::tools::ScopedQuietConsole quiet;
    refiner.process (output);
  }
  if (output.empty ())
  {
    print_error ("%s: %s.\n", in_path.c_str (), pcl_ppss::tools::withoutClassTag (refiner.getErrorMessage ()).c_str ());
    return false;
  }
  hierarchy = refiner.getHierarchy ();
  return true;
}

/** \brief Mean |H| per level on stderr; \return the mean over the fine levels (2..L), what the gains
 * change. */
double
reportLevels (const pcl::PointCloud<pcl::PointNormal>& output, const pcl_ppss::refine::Hierarchy& hierarchy,
              const std::vector<double>& gains)
{
  print_info (stderr, "  level  points   gain   mean|displacement|  mean|H|\n");
  double fine_sum = 0.0;
  std::size_t fine_count = 0;
  for (int k = 0; k < hierarchy.levelCount (); ++k)
  {
    double sum_h = 0.0, sum_d = 0.0;
    const std::size_t begin = hierarchy.level_offsets[static_cast<std::size_t> (k)];
    const std::size_t end = hierarchy.level_offsets[static_cast<std::size_t> (k) + 1];
    for (std::size_t i = begin; i < end; ++i)
    {
      sum_h += std::abs (output[i].curvature);
      sum_d += std::abs (hierarchy.displacements[i]);
    }
    if (k >= 2)
    {
      fine_sum += sum_h;
      fine_count += end - begin;
    }
    const std::size_t n = std::max<std::size_t> (1, end - begin);
    const double gain =
      k == 0 ? 1.0 : (static_cast<std::size_t> (k) <= gains.size () ? gains[static_cast<std::size_t> (k) - 1] : 1.0);
    print_info (stderr, "  %-6d %-8zu %-6g %-19.4g %.4g\n", k, end - begin, gain, sum_d / static_cast<double> (n),
                sum_h / static_cast<double> (n));
  }
  return fine_count > 0 ? fine_sum / static_cast<double> (fine_count) : 0.0;
}

} // namespace

int
main (int argc, char** argv)
{
  if (int exit_code = 0; pcl_ppss::tools::helpRequested (argc, argv, printHelp, exit_code))
    return exit_code;
  std::string in_path, out_path;
  FilterOptions options;
  if (!pcl_ppss::tools::inputAndOutputPaths (argc, argv, {"-gains", "-level", "-levels", "-threads"}, {}, in_path,
                                             out_path) ||
      !parseFilterOptions (argc, argv, in_path, options))
    return EXIT_FAILURE;
  TicToc timer;
  timer.tic ();
  pcl::PointCloud<pcl::PointNormal> output;
  pcl_ppss::refine::Hierarchy hierarchy;
  const bool is_stream = pcl_ppss::tools::extensionOf (in_path) == ".ppss";
  if (!(is_stream ? filterStream (in_path, options, output, hierarchy)
                  : filterCloud (in_path, options, output, hierarchy)))
    return EXIT_FAILURE;
  if (!pcl_ppss::tools::checkFinitePoints (in_path, output))
    return EXIT_FAILURE;
  const double seconds = timer.toc () / 1000.0;
  const double fine_mean = reportLevels (output, hierarchy, options.gains);
  if (!pcl_ppss::tools::saveCloudAtomically (out_path, pcl_ppss::tools::levelCloud (hierarchy, output.size ())))
    return EXIT_FAILURE;
  print_info (stderr, "Filtered %s: %d levels, %zu points, %.2f s; wrote %s.\n", in_path.c_str (),
              hierarchy.levelCount () - 1, output.size (), seconds, out_path.c_str ());
  std::printf ("points=%zu levels=%d mean_abs_curvature=%.6g seconds=%.3f\n", output.size (),
               hierarchy.levelCount () - 1, fine_mean, seconds);
  return EXIT_SUCCESS;
}
