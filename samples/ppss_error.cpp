// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file ppss_error.cpp
 * \brief ppss_error TEST REF [-mesh MESH.ply] ...: the error measures of docs/DESIGN.md 6.
 *
 * - Metro-style (the paper's Sec. 6): points near TEST projected onto the MLS surfaces of TEST and
 *   of REF; statistics of the distance between the two projections.
 * - With -mesh: accuracy (TEST points to the triangles) and coverage (dense mesh samples to the
 *   nearest TEST point).
 * - When both clouds carry them: the colour and intensity PSNR, MPEG style (eval/attribute_psnr.h).
 * Every distance is printed relative to REF's bounding-box diagonal, in units of 1e-4 of it, as one
 * line of key=value pairs on stdout; everything else goes to stderr.
 */
#include "attribute_fields.h"
#include "tool_common.h"

#include <pcl_ppss/eval/error_measures.h>
#include <pcl_ppss/eval/triangle_mesh.h>
#include <pcl_ppss/point_spacing.h>

#include <pcl/console/time.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

using namespace pcl::console;

namespace {

constexpr int default_samples = 30000;
constexpr int default_seed = 1;
constexpr std::size_t min_coverage_samples = 200000;
constexpr double relative_unit = 1e-4; // figures are printed in units of 1e-4 of the diagonal

/** \brief The command line, with its defaults (0 width: derive from the data). */
struct Options
{
  std::string test_path;
  std::string ref_path;
  std::string mesh_path;
  double width = 0.0;
  double test_width = 0.0;
  int samples = default_samples;
  int seed = default_seed;
  int threads = 0;
};

void
printHelp (const char* program)
{
  print_info ("Syntax is: %s TEST REF <options>\n", program);
  print_info ("The error of the point set TEST against the reference point set REF (.pcd or .ply):\n"
              "the Metro-style MLS distance of Fleishman et al. 2003, Sec. 6, and with -mesh the\n"
              "point-to-triangle accuracy and the coverage of a ground-truth mesh. Prints one line of\n"
              "key=value pairs on stdout, in units of 1e-4 of REF's bounding-box diagonal.\n");
  print_info ("  where options are:\n");
  print_info ("    -mesh MESH.ply  = ground-truth triangle mesh for accuracy and coverage\n");
  print_info ("    -width h        = Gaussian width h of REF's MLS surface (default: %g x REF's point spacing;\n"
              "                      old name -radius)\n",
              pcl_ppss::default_h_over_spacing);
  print_info ("    -test_width h   = Gaussian width h of TEST's MLS surface (default: %g x TEST's point spacing;\n"
              "                      old name -test_radius)\n",
              pcl_ppss::default_h_over_spacing);
  print_info ("    -samples n      = number of Metro samples near TEST (default: %d)\n", default_samples);
  print_info ("    -seed s         = seed of the samples (default: %d)\n", default_seed);
  print_info ("    -threads n      = threads, 0 for all cores (default: 0); results do not depend on it\n");
  print_info ("  output keys: metro_mean metro_rms metro_max [accuracy_mean accuracy_rms accuracy_max\n"
              "  coverage_mean coverage_max] [color_psnr_y color_psnr_r color_psnr_g color_psnr_b]\n"
              "  [intensity_psnr intensity_peak] test_points ref_points non_finite_skipped diagonal width\n"
              "  test_width metro_samples metro_failed\n");
  print_info ("  Colour PSNR (when both clouds have rgb or rgba): BT.709 luma and R, G, B, peak 255, each point\n"
              "  against its nearest neighbour in the other cloud, both ways, the worse of the two (in dB).\n"
              "  Intensity PSNR the same, with REF's largest intensity as the peak.\n");
}

/** \brief Parse and validate the whole command line before anything is loaded. One message on error. */
bool
parseCommandLine (int argc, char** argv, Options& options)
{
  std::vector<std::string> positional;
  const std::vector<std::string> value_flags = {"-mesh", "-width", "-test_width", "-samples", "-seed", "-threads"};
  if (!pcl_ppss::tools::acceptRenamedFlags (argc, argv, {{"-radius", "-width"}, {"-test_radius", "-test_width"}}) ||
      !pcl_ppss::tools::splitArguments (argc, argv, value_flags, {}, positional))
    return false;
  if (positional.size () != 2)
  {
    print_error ("Need exactly two point sets, TEST and REF (got %zu; see %s -h).\n", positional.size (), argv[0]);
    return false;
  }
  options.test_path = positional[0];
  options.ref_path = positional[1];
  if (!pcl_ppss::tools::parseWidthOption (argc, argv, "-width", options.width) ||
      !pcl_ppss::tools::parseWidthOption (argc, argv, "-test_width", options.test_width) ||
      !pcl_ppss::tools::parseIntOption (argc, argv, "-samples", options.samples, 1, 1000000000) ||
      !pcl_ppss::tools::parseIntOption (argc, argv, "-seed", options.seed, 0, std::numeric_limits<int>::max ()) ||
      !pcl_ppss::tools::parseIntOption (argc, argv, "-threads", options.threads, 0, 1024))
    return false;
  const int mesh_at = find_argument (argc, argv, "-mesh");
  if (mesh_at >= 0)
  {
    if (mesh_at + 1 >= argc)
    {
      print_error ("-mesh needs a value.\n");
      return false;
    }
    options.mesh_path = argv[mesh_at + 1];
    if (pcl_ppss::tools::extensionOf (options.mesh_path) != ".ply")
    {
      print_error ("%s: unsupported mesh type (expected .ply).\n", options.mesh_path.c_str ());
      return false;
    }
  }
  for (const std::string& path : {options.test_path, options.ref_path})
    if (!pcl_ppss::tools::isCloudExtension (path))
    {
      print_error ("%s: unsupported file type (expected .pcd or .ply).\n", path.c_str ());
      return false;
    }
  return true;
}

bool
loadCloud (const std::string& path, pcl::PointCloud<pcl::PointXYZ>& cloud, std::size_t& non_finite,
           pcl_ppss::tools::CloudAttributes& attributes)
{
  pcl::console::TicToc tt;
  tt.tic ();
  pcl::PCLPointCloud2 blob;
  if (!pcl_ppss::tools::loadCloud (path, cloud, non_finite, &blob))
    return false;
  attributes = pcl_ppss::tools::attributesOf (blob);
  print_info (stderr, "> Loaded %s [%g ms : %zu points, %zu non-finite skipped]\n", path.c_str (), tt.toc (),
              cloud.size (), non_finite);
  return true;
}

bool
loadMesh (const std::string& path, pcl_ppss::eval::TriangleMesh& mesh)
{
  pcl::console::TicToc tt;
  tt.tic ();
  if (!pcl_ppss::tools::checkDeclaredSize (path))
    return false;
  pcl::PolygonMesh polygon_mesh;
  bool converted = false;
  {
    const pcl_ppss::tools::ScopedQuietConsole quiet;
    try
    {
      converted =
        pcl::io::loadPLYFile (path, polygon_mesh) >= 0 && pcl_ppss::eval::fromPolygonMesh (polygon_mesh, mesh);
    }
    catch (const std::exception&)
    {
      converted = false;
    }
  }
  if (!converted)
  {
    print_error ("%s: not a readable triangle mesh (a PLY file with vertices and faces).\n", path.c_str ());
    return false;
  }
  print_info (stderr, "> Loaded mesh %s [%g ms : %zu vertices, %zu triangles]\n", path.c_str (), tt.toc (),
              mesh.vertices.size (), mesh.triangles.size ());
  return true;
}

/** \brief h from the option, or default_h_over_spacing times the cloud's point spacing. */
bool
gaussianWidth (const pcl::PointCloud<pcl::PointXYZ>& cloud, double given, const char* name, const char* flag, double& h)
{
  if (given > 0.0)
  {
    h = given;
    return true;
  }
  const double spacing = pcl_ppss::estimatePointSpacing (cloud);
  if (!(spacing > 0.0))
  {
    print_error ("Cannot derive h from %s (%zu points, too few or without extent); give %s.\n", name, cloud.size (),
                 flag);
    return false;
  }
  h = pcl_ppss::default_h_over_spacing * spacing;
  print_info (stderr, "> Derived %s %g for %s (%g x point spacing %g)\n", flag, h, name,
              pcl_ppss::default_h_over_spacing, spacing);
  return true;
}

/** \brief The colour and intensity PSNR of TEST against REF, for the attributes both carry. */
template <typename Add>
void
addAttributeMeasures (const pcl_ppss::tools::CloudAttributes& test, const pcl_ppss::tools::CloudAttributes& ref,
                      Add&& add)
{
  if (test.has_color && ref.has_color)
  {
    const auto psnr = pcl_ppss::eval::attributePsnr (test.color, ref.color, 255.0);
    const char* keys[4] = {"color_psnr_y", "color_psnr_r", "color_psnr_g", "color_psnr_b"};
    for (std::size_t c = 0; c < psnr.symmetric.size (); ++c)
      add (keys[c], "%.4f", psnr.symmetric[c]);
  }
  if (test.has_intensity && ref.has_intensity && !ref.intensity.values.empty ())
  {
    const double peak = *std::max_element (ref.intensity.values.begin (), ref.intensity.values.end ());
    const auto psnr = pcl_ppss::eval::attributePsnr (test.intensity, ref.intensity, peak);
    if (!psnr.symmetric.empty ())
    {
      add ("intensity_psnr", "%.4f", psnr.symmetric[0]);
      add ("intensity_peak", "%.9g", peak);
    }
  }
}

} // namespace

int
main (int argc, char** argv)
{
  if (find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help"))
  {
    printHelp (argv[0]);
    return EXIT_SUCCESS;
  }
  Options options;
  if (!parseCommandLine (argc, argv, options))
    return EXIT_FAILURE;
  const auto threads = static_cast<unsigned int> (options.threads);
  pcl::console::TicToc total_time;
  total_time.tic ();

  auto test = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  auto ref = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  std::size_t test_non_finite = 0;
  std::size_t ref_non_finite = 0;
  pcl_ppss::tools::CloudAttributes test_attributes, ref_attributes;
  if (!loadCloud (options.test_path, *test, test_non_finite, test_attributes) ||
      !loadCloud (options.ref_path, *ref, ref_non_finite, ref_attributes))
    return EXIT_FAILURE;
  pcl_ppss::eval::TriangleMesh mesh;
  if (!options.mesh_path.empty () && !loadMesh (options.mesh_path, mesh))
    return EXIT_FAILURE;

  const double diagonal = pcl_ppss::tools::boundingBoxDiagonal (*ref);
  if (!(diagonal > 0.0))
  {
    print_error ("%s: the reference has no extent (bounding-box diagonal 0).\n", options.ref_path.c_str ());
    return EXIT_FAILURE;
  }
  double h_ref = 0.0;
  double h_test = 0.0;
  if (!gaussianWidth (*ref, options.width, "REF", "-width", h_ref) ||
      !gaussianWidth (*test, options.test_width, "TEST", "-test_width", h_test))
    return EXIT_FAILURE;
  // Samples within half the smaller width of a TEST point (see metroErrorOfClouds).
  pcl::console::TicToc tt;
  tt.tic ();
  print_info (stderr, "> Metro: %d samples within %g of TEST, projected onto both MLS surfaces\n", options.samples,
              0.5 * std::min (h_test, h_ref));
  const pcl_ppss::eval::DistanceStats metro = pcl_ppss::eval::metroErrorOfClouds (
    test, ref, h_test, h_ref, static_cast<std::size_t> (options.samples), static_cast<std::uint64_t> (options.seed),
    threads, pcl_ppss::tools::makeProgressPrinter ("metro"));
  print_info (stderr, "> Metro [%g ms : %zu measured, %zu failed]\n", tt.toc (), metro.count, metro.failed);
  if (metro.count == 0)
  {
    print_error ("No Metro sample could be projected onto both MLS surfaces (-test_width %g, -width %g too small?).\n",
                 h_test, h_ref);
    return EXIT_FAILURE;
  }

  auto relative = [&] (double d) { return d / diagonal / relative_unit; };
  std::string line;
  char buffer[256];
  auto add = [&] (const char* key, const char* format, auto value) {
    std::snprintf (buffer, sizeof (buffer), format, value);
    line += (line.empty () ? "" : " ") + std::string (key) + "=" + buffer;
  };
  add ("metro_mean", "%.6g", relative (metro.mean));
  add ("metro_rms", "%.6g", relative (metro.rms));
  add ("metro_max", "%.6g", relative (metro.max));

  if (!mesh.triangles.empty ())
  {
    tt.tic ();
    const std::vector<Eigen::Vector3d> points = pcl_ppss::eval::positionsOf (*test);
    const pcl_ppss::eval::TriangleMeshDistance distance (mesh);
    const pcl_ppss::eval::DistanceStats accuracy =
      pcl_ppss::eval::meshAccuracy (points, distance, threads, pcl_ppss::tools::makeProgressPrinter ("accuracy"));
    const std::size_t coverage_samples = std::max (min_coverage_samples, 4 * points.size ());
    const pcl_ppss::eval::DistanceStats coverage =
      pcl_ppss::eval::meshCoverage (points, mesh, coverage_samples, static_cast<std::uint64_t> (options.seed), threads,
                                    pcl_ppss::tools::makeProgressPrinter ("coverage"));
    print_info (stderr, "> Accuracy of %zu points and coverage of %zu mesh samples [%g ms]\n", points.size (),
                coverage_samples, tt.toc ());
    add ("accuracy_mean", "%.6g", relative (accuracy.mean));
    add ("accuracy_rms", "%.6g", relative (accuracy.rms));
    add ("accuracy_max", "%.6g", relative (accuracy.max));
    add ("coverage_mean", "%.6g", relative (coverage.mean));
    add ("coverage_max", "%.6g", relative (coverage.max));
  }
  addAttributeMeasures (test_attributes, ref_attributes, add);
  add ("test_points", "%zu", test->size ());
  add ("ref_points", "%zu", ref->size ());
  add ("non_finite_skipped", "%zu", test_non_finite + ref_non_finite);
  add ("diagonal", "%.9g", diagonal);
  add ("width", "%.9g", h_ref);
  add ("test_width", "%.9g", h_test);
  add ("metro_samples", "%zu", metro.count + metro.failed);
  add ("metro_failed", "%zu", metro.failed);
  std::printf ("%s\n", line.c_str ());
  std::fflush (stdout);
  print_info (stderr, "> Done [%g ms]\n", total_time.toc ());
  return EXIT_SUCCESS;
}
