// SPDX-License-Identifier: BSD-3-Clause
// ppss_smooth: project every point of a cloud onto its own MLS surface (Fleishman et al. 2003, Eq. 3)
// and write the points with analytic normals and curvature.
#include "tool_common.h"

#include <pcl_ppss/mls_smoothing.h>
#include <pcl_ppss/point_spacing.h>

#include <pcl/console/time.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include <cstdlib>
#include <string>
#include <vector>

using namespace pcl::console;

namespace {

void
printHelp (const char* name)
{
  print_info ("Usage: %s IN OUT [options]\n"
              "  Projects every point of IN (.pcd or .ply) onto the MLS surface of IN and writes a\n"
              "  pcl::PointNormal cloud (normals and curvature) in the format of OUT's extension.\n"
              "Options:\n"
              "  -width h       Gaussian width h of the weights exp(-d^2/h^2) (default: 2 x the mean point\n"
              "                 spacing, printed; old name -radius); neighbours within 3h are used\n"
              "  -order m       degree of the local polynomial, 1..4 (default 2)\n"
              "  -kernel k      weight: compact (default: (1 - d^2/6h^2)^4, no exp) or gaussian (the paper's)\n"
              "  -rounds k      cap on the reference-plane rounds, 0 = linear plane (default 16)\n"
              "  -settle k      project each result k more times, onto a fixed point of the operator\n"
              "                 (default 0: the paper's single step; 1 makes the output idempotent)\n"
              "  -curvature c   what the curvature field holds: variation (PCL's surface variation,\n"
              "                 default), mean or gaussian (analytic, from the polynomial)\n"
              "  -threads n     worker threads, 0 = all cores (default 0); the output does not depend on it\n"
              "  -h, --help     this text\n",
              name);
}

} // namespace

int
main (int argc, char** argv)
{
  if (int exit_code = 0; pcl_ppss::tools::helpRequested (argc, argv, printHelp, exit_code))
    return exit_code;
  std::string in_path, out_path;
  if (!pcl_ppss::tools::acceptRenamedFlags (argc, argv, {{"-radius", "-width"}}) ||
      !pcl_ppss::tools::inputAndOutputPaths (
        argc, argv, {"-width", "-order", "-rounds", "-settle", "-curvature", "-kernel", "-threads"}, {}, in_path,
        out_path))
    return EXIT_FAILURE;

  double width = 0.0;
  int order = 2, rounds = pcl_ppss::mls::MLSParameters ().max_rounds, settle = 0, threads = 0;
  std::string curvature = "variation";
  pcl_ppss::mls::WeightKernel kernel = pcl_ppss::mls::WeightKernel::Compact;
  if (!pcl_ppss::tools::parseWidthOption (argc, argv, "-width", width) ||
      !pcl_ppss::tools::parseIntOption (argc, argv, "-order", order, 1, 4) ||
      !pcl_ppss::tools::parseIntOption (argc, argv, "-rounds", rounds, 0, 1000) ||
      !pcl_ppss::tools::parseIntOption (argc, argv, "-settle", settle, 0, 10) ||
      !pcl_ppss::tools::parseThreadsOption (argc, argv, threads) ||
      !pcl_ppss::tools::parseKernelOption (argc, argv, kernel))
    return EXIT_FAILURE;
  parse_argument (argc, argv, "-curvature", curvature);
  pcl_ppss::CurvatureField field = pcl_ppss::CurvatureField::SurfaceVariation;
  if (curvature == "mean")
    field = pcl_ppss::CurvatureField::MeanCurvature;
  else if (curvature == "gaussian")
    field = pcl_ppss::CurvatureField::GaussianCurvature;
  else if (curvature != "variation")
  {
    print_error ("-curvature %s: expected variation, mean or gaussian.\n", curvature.c_str ());
    return EXIT_FAILURE;
  }

  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  std::size_t non_finite = 0;
  pcl::console::TicToc timer;
  timer.tic ();
  if (!pcl_ppss::tools::loadCloud (in_path, *cloud, non_finite))
    return EXIT_FAILURE;
  print_info ("Loaded %s: %zu points (%zu non-finite skipped) in %.0f ms.\n", in_path.c_str (), cloud->size (),
              non_finite, timer.toc ());

  if (width == 0.0 && !pcl_ppss::tools::deriveWidth (*cloud, pcl_ppss::default_h_over_spacing, in_path, width))
    return EXIT_FAILURE;

  pcl_ppss::MLSSmoothing<pcl::PointXYZ, pcl::PointNormal> smoothing;
  smoothing.setInputCloud (cloud);
  smoothing.setGaussianWidth (width);
  smoothing.setPolynomialOrder (order);
  smoothing.setWeightKernel (kernel);
  smoothing.setMaxRounds (rounds);
  smoothing.setMaxSettleSteps (settle);
  smoothing.setCurvatureField (field);
  smoothing.setNumberOfThreads (static_cast<unsigned int> (threads));
  smoothing.setProgressCallback (pcl_ppss::tools::makeProgressPrinter ("ppss_smooth"));
  pcl::PointCloud<pcl::PointNormal> output;
  timer.tic ();
  smoothing.process (output);
  const double ms = timer.toc ();
  const auto& counts = smoothing.getStatusCounts ();
  std::size_t processed = 0;
  for (const auto c : counts)
    processed += c;
  if (output.empty ())
  {
    print_error ("%s: no point could be projected (h = %g may be too small for this cloud).\n", in_path.c_str (),
                 width);
    return EXIT_FAILURE;
  }
  print_info ("Projected %zu of %zu points in %.0f ms (h = %g, order %d):", output.size (), processed, ms, width,
              order);
  for (std::size_t s = 0; s < counts.size (); ++s)
    if (counts[s] > 0)
      print_info (" %s %zu,", pcl_ppss::mls::toString (static_cast<pcl_ppss::mls::ProjectionStatus> (s)), counts[s]);
  print_info ("\n");
  if (!pcl_ppss::tools::saveCloudAtomically (out_path, output))
    return EXIT_FAILURE;
  print_info ("Wrote %s (%zu points).\n", out_path.c_str (), output.size ());
  return EXIT_SUCCESS;
}
