// SPDX-License-Identifier: BSD-3-Clause
// ppss_refine: refine a base point set level by level (Fleishman et al. 2003, Sec. 4.1), each
// inserted point displaced towards a reference cloud's MLS surface, or a plain MLS upsampling.
#include "stage_options.h"
#include "tool_common.h"

#include <pcl_ppss/point_spacing.h>
#include <pcl_ppss/ppss_refiner.h>

#include <pcl/common/io.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>
#include <pcl/conversions.h>

#include <algorithm>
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
  print_info ("Usage: %s IN OUT [options]\n"
              "  Refines the point set IN (.pcd or .ply; typically ppss_base's output) level by level and\n"
              "  writes P_L to OUT with normals, curvature and two extra fields: level (0 = IN's points)\n"
              "  and displacement (the scalar each inserted point was lifted by, Eq. 4).\n"
              "Options:\n"
              "  -reference REF   the cloud whose MLS surface the levels approach (usually the cloud IN\n"
              "                   was sampled from); without it the levels are a plain MLS upsampling\n"
              "  -schedule s      local (default; with -reference): the levels ppss_encode builds, without\n"
              "                   its quantization: each region stops refining at REF's own local density,\n"
              "                   rho_0 = 3.2 x REF's spacing x IN's base scale (ppss_base's), REF's fits\n"
              "                   as wide as REF's local spacing asks; uniform: every level everywhere\n"
              "  -levels L        refinement steps (default: derived; 3 with -schedule uniform or without\n"
              "                   -reference); a uniform level has about 4x the points of the last\n"
              "  -rho r           rho_0, the sampling interval of the first step (default: local as above,\n"
              "                   uniform h_0 / 4)\n"
              "  -width h         h_0, the Gaussian width of IN's MLS surface (default 2 x IN's point\n"
              "                   spacing; old name -radius); rho and h are halved at every level\n"
              "  -reference_width h  width of the fits to REF: the h of REF's MLS surface (default: local\n"
              "                   REF's local spacing there, uniform 2 x REF's point spacing, as ppss_smooth;\n"
              "                   old name -reference_radius)\n"
              "  -order m         degree of the local polynomials, 1..4 (default 2)\n"
              "  -gains g0,g1,... the band filter's level gains: scale the displacements of level i + 1 by g_i\n"
              "                   (0 smooths that band away, 2 doubles it; missing entries 1)\n"
              "  adaptive refinement (every level inserts points only where the target spacing asks):\n"
              "%s"
              "  -threads n       worker threads, 0 = all cores (default 0); the output does not depend on it\n"
              "  -save_levels P   also write every level P_k to P_level<k>.pcd (same fields)\n"
              "  -displacement_colors F.ply  also write OUT's points coloured by displacement magnitude\n"
              "                   (the paper's Fig. 4: blue = 0, red = the 99th percentile or more)\n"
              "  -h, --help       this text\n",
              name, pcl_ppss::tools::targetSpacingHelp ());
}

/** Blue (0) - cyan - green - yellow - red (1). */
void
magnitudeColor (double t, std::uint8_t& r, std::uint8_t& g, std::uint8_t& b)
{
  t = std::clamp (t, 0.0, 1.0);
  const double stops[5][3] = {{0, 0, 255}, {0, 255, 255}, {0, 255, 0}, {255, 255, 0}, {255, 0, 0}};
  const double x = t * 4.0;
  const int i = std::min (3, static_cast<int> (x));
  const double f = x - i;
  r = static_cast<std::uint8_t> (std::lround (stops[i][0] + f * (stops[i + 1][0] - stops[i][0])));
  g = static_cast<std::uint8_t> (std::lround (stops[i][1] + f * (stops[i + 1][1] - stops[i][1])));
  b = static_cast<std::uint8_t> (std::lround (stops[i][2] + f * (stops[i + 1][2] - stops[i][2])));
}

/** \brief The command line after IN OUT. */
struct RefineOptions
{
  std::string in_path, out_path, reference_path, levels_prefix, colors_path, schedule = "local";
  int levels = -1, order = 2, threads = 0;
  double rho = 0.0, width = 0.0, reference_width = 0.0;
  std::vector<double> gains;
  pcl_ppss::refine::TargetSpacing target;
  std::string target_text;
};

/** \brief Every option checked, and every output's place, before any work. */
bool
parseRefineOptions (int argc, char** argv, RefineOptions& o)
{
  std::vector<std::string> flags = {"-reference",           "-levels", "-rho",     "-width",
                                    "-reference_width",     "-order",  "-threads", "-save_levels",
                                    "-displacement_colors", "-gains",  "-schedule"};
  flags.insert (flags.end (), pcl_ppss::tools::targetSpacingFlags ().begin (),
                pcl_ppss::tools::targetSpacingFlags ().end ());
  const std::vector<pcl_ppss::tools::RenamedFlag> renamed = {{"-radius", "-width"},
                                                             {"-reference_radius", "-reference_width"}};
  if (!pcl_ppss::tools::acceptRenamedFlags (argc, argv, renamed) ||
      !pcl_ppss::tools::inputAndOutputPaths (argc, argv, flags, {}, o.in_path, o.out_path))
    return false;
  parse_argument (argc, argv, "-reference", o.reference_path);
  parse_argument (argc, argv, "-save_levels", o.levels_prefix);
  parse_argument (argc, argv, "-displacement_colors", o.colors_path);
  if (!o.colors_path.empty () && pcl_ppss::tools::extensionOf (o.colors_path) != ".ply")
  {
    print_error ("-displacement_colors %s: expected a .ply file.\n", o.colors_path.c_str ());
    return false;
  }
  std::vector<std::string> outputs = {o.out_path};
  if (!o.levels_prefix.empty ())
    outputs.push_back (o.levels_prefix + "_level0.pcd");
  if (!o.colors_path.empty ())
    outputs.push_back (o.colors_path);
  std::vector<std::string> inputs = {o.in_path};
  if (!o.reference_path.empty ())
    inputs.push_back (o.reference_path);
  return pcl_ppss::tools::checkOutputPaths (outputs, inputs) &&
         pcl_ppss::tools::parseChoiceOption (argc, argv, "-schedule", {"local", "uniform"}, o.schedule) &&
         pcl_ppss::tools::parseLevelsOption (argc, argv, "-levels", o.levels, 0, pcl_ppss::max_refine_levels) &&
         pcl_ppss::tools::parseIntOption (argc, argv, "-order", o.order, 1, 4) &&
         pcl_ppss::tools::parseThreadsOption (argc, argv, o.threads) &&
         pcl_ppss::tools::parseWidthOption (argc, argv, "-rho", o.rho) &&
         pcl_ppss::tools::parseWidthOption (argc, argv, "-width", o.width) &&
         pcl_ppss::tools::parseWidthOption (argc, argv, "-reference_width", o.reference_width) &&
         pcl_ppss::tools::parseGainsOption (argc, argv, o.gains) &&
         pcl_ppss::tools::parseTargetSpacingOptions (argc, argv, o.target, o.target_text);
}

/** \brief IN, and REF when given, and the estimate of the output against the memory budget, all
 * checked before anything is reported. */
bool
loadInputs (const RefineOptions& o, pcl::PointCloud<pcl::PointXYZ>::Ptr& base,
            pcl::PointCloud<pcl::PointXYZ>::Ptr& reference)
{
  base = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  std::size_t non_finite = 0, reference_non_finite = 0;
  if (!pcl_ppss::tools::loadCloud (o.in_path, *base, non_finite))
    return false;
  if (!o.reference_path.empty ())
  {
    reference = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
    if (!pcl_ppss::tools::loadCloud (o.reference_path, *reference, reference_non_finite))
      return false;
  }
  // Each level has about 4x the points of the last, denser still for a -rho below the default
  // (about 300 bytes per point while refining): refuse before the work what cannot fit.
  const double n = static_cast<double> (base->size ());
  const double density =
    o.rho > 0.0 ? pcl_ppss::refineDensityScale (pcl_ppss::estimatePointSpacing (*base), o.width, o.rho) : 1.0;
  // The local schedule's derived levels end near REF's density: about REF's points.
  const bool derived = o.levels < 0;
  const int levels = derived ? 3 : o.levels;
  if (!(derived && reference && o.schedule == "local") &&
      !pcl_ppss::tools::checkLevelsFitMemory ({"-levels", o.rho > 0.0 ? "-rho" : "", o.rho}, levels,
                                              [&] (int l) { return pcl_ppss::refinedPoints (n, l, density); }))
    return false;
  print_info ("Loaded %s: %zu points (%zu non-finite skipped).\n", o.in_path.c_str (), base->size (), non_finite);
  if (reference)
    print_info ("Loaded reference %s: %zu points (%zu non-finite skipped).\n", o.reference_path.c_str (),
                reference->size (), reference_non_finite);
  return true;
}

/** \brief The per-level table and the per-level candidate counts, on stderr. */
void
printReport (const pcl_ppss::PPSSRefiner<pcl::PointXYZ, pcl::PointNormal>& refiner,
             const pcl_ppss::refine::Hierarchy& hierarchy)
{
  print_info ("  level  rho        h          points   inserted  mean|delta|  max|delta|  seconds\n");
  print_info ("  0      -          %-10.4g %-8zu -\n", refiner.getUsedGaussianWidth (), hierarchy.prefixSize (0));
  for (std::size_t i = 0; i < hierarchy.statistics.size (); ++i)
  {
    const auto& s = hierarchy.statistics[i];
    print_info ("  %-6zu %-10.4g %-10.4g %-8zu %-9zu %-12.4g %-11.4g %.2f\n", i + 1, s.parameters.rho, s.parameters.h,
                hierarchy.prefixSize (static_cast<int> (i) + 1), s.inserted, s.mean_abs_displacement,
                s.max_abs_displacement, s.seconds);
  }
  print_info ("  level  candidates  too-close  outside-hull  runaway  not-wanted  accepted  no-projection  "
              "no-surface-in-REF\n");
  for (std::size_t i = 0; i < hierarchy.statistics.size (); ++i)
  {
    const auto& s = hierarchy.statistics[i];
    print_info ("  %-6zu %-11zu %-10zu %-13zu %-8zu %-11zu %-9zu %-14zu %zu\n", i + 1, s.candidates,
                s.rejected_distance, s.rejected_hull, s.rejected_lift, s.rejected_density, s.accepted,
                s.projection_failures, s.rejected_reference);
  }
}

/** \brief OUT's points coloured by |displacement| (Fig. 4), scaled to the 99th percentile. */
pcl::PointCloud<pcl::PointXYZRGB>
coloredByDisplacement (const pcl::PointCloud<pcl::PointNormal>& output, const pcl_ppss::refine::Hierarchy& hierarchy,
                       double& scale)
{
  std::vector<double> magnitudes;
  for (const double d : hierarchy.displacements)
    magnitudes.push_back (std::abs (d));
  std::vector<double> sorted = magnitudes;
  const std::size_t p99 = sorted.empty () ? 0 : (sorted.size () - 1) * 99 / 100;
  if (!sorted.empty ())
    std::nth_element (sorted.begin (), sorted.begin () + static_cast<std::ptrdiff_t> (p99), sorted.end ());
  scale = sorted.empty () || !(sorted[p99] > 0.0) ? 1.0 : sorted[p99];
  pcl::PointCloud<pcl::PointXYZRGB> colored;
  colored.resize (output.size ());
  for (std::size_t i = 0; i < output.size (); ++i)
  {
    auto& c = colored[i];
    c.x = output[i].x;
    c.y = output[i].y;
    c.z = output[i].z;
    magnitudeColor (magnitudes[i] / scale, c.r, c.g, c.b);
  }
  return colored;
}

/** \brief OUT, the levels and the coloured cloud: all written, or none. */
bool
writeOutputs (const RefineOptions& o, const pcl::PointCloud<pcl::PointNormal>& output,
              const pcl_ppss::refine::Hierarchy& hierarchy)
{
  pcl_ppss::tools::OutputFiles files;
  if (!files.addCloud (o.out_path, pcl_ppss::tools::levelCloud (hierarchy, output.size ())))
    return false;
  std::vector<std::string> lines = {o.out_path + " (" + std::to_string (output.size ()) + " points)"};
  if (!o.levels_prefix.empty ())
    for (int k = 0; k < hierarchy.levelCount (); ++k)
    {
      const std::string path = o.levels_prefix + "_level" + std::to_string (k) + ".pcd";
      if (!files.addCloud (path, pcl_ppss::tools::levelCloud (hierarchy, hierarchy.prefixSize (k))))
        return false;
      lines.push_back (path + " (" + std::to_string (hierarchy.prefixSize (k)) + " points)");
    }
  if (!o.colors_path.empty ())
  {
    double scale = 1.0;
    pcl::PCLPointCloud2 blob;
    pcl::toPCLPointCloud2 (coloredByDisplacement (output, hierarchy, scale), blob);
    if (!files.addCloud (o.colors_path, blob))
      return false;
    char text[160];
    std::snprintf (text, sizeof text, " (colour scale: blue = 0 .. red = %g, the 99th percentile of |delta|)", scale);
    lines.push_back (o.colors_path + text);
  }
  if (!files.commit ())
    return false;
  for (const auto& line : lines)
    print_info ("Wrote %s.\n", line.c_str ());
  return true;
}

} // namespace

int
main (int argc, char** argv)
{
  if (int exit_code = 0; pcl_ppss::tools::helpRequested (argc, argv, printHelp, exit_code))
    return exit_code;
  RefineOptions o;
  if (!parseRefineOptions (argc, argv, o))
    return EXIT_FAILURE;
  pcl::PointCloud<pcl::PointXYZ>::Ptr base, reference;
  if (!loadInputs (o, base, reference))
    return EXIT_FAILURE;

  pcl_ppss::PPSSRefiner<pcl::PointXYZ, pcl::PointNormal> refiner;
  refiner.setInputCloud (base);
  refiner.setReferenceCloud (reference);
  refiner.setLevelSchedule (o.schedule == "local" ? pcl_ppss::codec::LevelSchedule::Local
                                                  : pcl_ppss::codec::LevelSchedule::Uniform);
  refiner.setNumberOfLevels (o.levels);
  refiner.setSamplingInterval (o.rho);
  refiner.setGaussianWidth (o.width);
  refiner.setReferenceGaussianWidth (o.reference_width);
  refiner.setPolynomialOrder (o.order);
  refiner.setNumberOfThreads (static_cast<unsigned int> (o.threads));
  refiner.setLevelGains (o.gains);
  refiner.setTargetSpacing (o.target);
  if (!o.target_text.empty ())
    print_info ("Adaptive refinement, target spacing: %s.\n", o.target_text.c_str ());
  refiner.setProgressCallback (pcl_ppss::tools::makeProgressPrinter ("ppss_refine"));
  pcl::PointCloud<pcl::PointNormal> output;
  TicToc timer;
  timer.tic ();
  {
    const pcl_ppss::tools::ScopedQuietConsole quiet; // the error is printed below, once
    refiner.process (output);
  }
  const double ms = timer.toc ();
  if (output.empty ())
  {
    const std::string reason = pcl_ppss::tools::withoutClassTag (refiner.getErrorMessage ());
    print_error ("%s: %s.\n", o.in_path.c_str (), reason.c_str ());
    return EXIT_FAILURE;
  }
  if (!pcl_ppss::tools::checkFinitePoints (o.in_path, output))
    return EXIT_FAILURE;
  const auto& hierarchy = refiner.getHierarchy ();
  print_info ("Refined %zu -> %zu points in %.0f ms%s:\n", base->size (), output.size (), ms,
              reference ? "" : " (no reference: MLS upsampling)");
  if (refiner.getUsedBaseScale () > 0.0)
    print_info ("Local schedule: base scale %g, %d levels, width of REF's fits %g at its mean spacing.\n",
                refiner.getUsedBaseScale (), hierarchy.levelCount () - 1, refiner.getUsedReferenceGaussianWidth ());
  printReport (refiner, hierarchy);
  return writeOutputs (o, output, hierarchy) ? EXIT_SUCCESS : EXIT_FAILURE;
}
