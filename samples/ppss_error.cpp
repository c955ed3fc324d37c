// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file ppss_error.cpp
 * \brief ppss_error TEST REF [-mesh MESH.ply] ...: the error measures of docs/DESIGN.md 6.
 *
 * - Metro-style (the paper's Sec. 6): points near TEST projected onto the MLS surfaces of TEST and
 *   of REF; statistics of the distance between the two projections.
 * - With -mesh: accuracy (TEST points to the triangles) and coverage (dense mesh samples to the
 *   nearest TEST point).
 * - MPEG's geometry distortion, as its pc_error defines it (eval/point_distortion.h): D1 (point to
 *   point) and D2 (point to plane), symmetric MSE, RMS and PSNR, and the tail of TEST's point-to-plane
 *   distances to REF.
 * - When both clouds carry them: the colour and intensity PSNR, MPEG style (eval/attribute_psnr.h).
 * Every distance is printed relative to REF's bounding-box diagonal, in units of 1e-4 of it, as one
 * line of key=value pairs on stdout; everything else goes to stderr.
 */
#include "attribute_fields.h"
#include "tool_common.h"

#include <pcl_ppss/eval/error_measures.h>
#include <pcl_ppss/eval/point_distortion.h>
#include <pcl_ppss/eval/triangle_mesh.h>
#include <pcl_ppss/point_spacing.h>

#include <pcl/console/time.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

using namespace pcl::console;

namespace {

constexpr int default_samples = 30000;
constexpr int default_seed = 1;
constexpr int default_normals_k = 12;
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
  double peak = 0.0;        ///< PSNR peak, absolute; 0: REF's bounding-box diagonal
  double psnr_factor = 1.0; ///< PSNR = 10 log10 (factor peak^2 / MSE)
  int normals_k = default_normals_k;
  bool normals_k_given = false; ///< -normals_k on the command line: estimate even when REF has normals
  bool metro = true;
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
  print_info ("    -peak P         = PSNR peak, absolute (default: REF's bounding-box diagonal)\n");
  print_info ("    -psnr_factor F  = PSNR = 10 log10 (F P^2 / MSE) (default: 1; pc_error's geometry\n"
              "                      PSNR with -r R is -peak R -psnr_factor 3)\n");
  print_info ("    -normals_k k    = REF's normals for D2 by PCA of k nearest neighbours (default: %d; REF's\n"
              "                      own normal_x/y/z fields when it has them and -normals_k is not given)\n",
              default_normals_k);
  print_info ("    -no_metro       = skip the Metro-style measure (slow on big clouds) and its keys\n");
  print_info ("  output keys: [metro_mean metro_rms metro_max] [accuracy_mean accuracy_rms accuracy_max\n"
              "  coverage_mean coverage_max] [color_psnr_y color_psnr_r color_psnr_g color_psnr_b]\n"
              "  [intensity_psnr intensity_peak] d1_mse d1_rms d1_psnr d2_mse d2_rms d2_psnr d2_p50 d2_p90\n"
              "  d2_p99 d2_max psnr_peak normals duplicates_merged test_points ref_points non_finite_skipped\n"
              "  diagonal [width test_width metro_samples metro_failed]\n");
  print_info ("  D1/D2 (MPEG pc_error's definitions): each TEST point against its nearest REF point and each\n"
              "  REF point against its nearest TEST point, the squared distance (D1) or its square along the\n"
              "  normal (D2; REF's normals, handed on to TEST's points as pc_error does), the larger of the\n"
              "  two mean squares: *_mse absolute (units squared), *_rms its root and d2_p50/p90/p99/max the\n"
              "  TEST->REF point-to-plane distances, in 1e-4 of the diagonal; *_psnr in dB (inf: no error).\n"
              "  normals=ref|pca says where REF's normals came from. Duplicate points are merged first.\n");
  print_info ("  Colour PSNR (when both clouds have rgb or rgba): BT.709 luma and R, G, B, peak 255, each point\n"
              "  against its nearest neighbour in the other cloud, both ways, the worse of the two (in dB).\n"
              "  Intensity PSNR the same, with REF's largest intensity as the peak.\n");
}

/** \brief Parse and validate the whole command line before anything is loaded. One message on error. */
bool
parseCommandLine (int argc, char** argv, Options& options)
{
  std::vector<std::string> positional;
  const std::vector<std::string> value_flags = {"-mesh",    "-width",       "-test_width", "-samples", "-seed",
                                                "-threads", "-psnr_factor", "-normals_k",  "-peak"};
  if (!pcl_ppss::tools::acceptRenamedFlags (argc, argv, {{"-radius", "-width"}, {"-test_radius", "-test_width"}}) ||
      !pcl_ppss::tools::splitArguments (argc, argv, value_flags, {"-no_metro"}, positional))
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
      !pcl_ppss::tools::parseThreadsOption (argc, argv, options.threads) ||
      !pcl_ppss::tools::parseDoubleOption (argc, argv, "-peak", options.peak, std::numeric_limits<double>::min (),
                                           std::numeric_limits<double>::max ()) ||
      !pcl_ppss::tools::parseDoubleOption (argc, argv, "-psnr_factor", options.psnr_factor,
                                           std::numeric_limits<double>::min (), std::numeric_limits<double>::max ()) ||
      !pcl_ppss::tools::parseIntOption (argc, argv, "-normals_k", options.normals_k, 3, 1000))
    return false;
  options.normals_k_given = find_argument (argc, argv, "-normals_k") >= 0;
  options.metro = find_switch (argc, argv, "-no_metro") == 0;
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
           pcl_ppss::tools::CloudAttributes& attributes, std::vector<Eigen::Vector3d>* normals = nullptr)
{
  pcl::console::TicToc tt;
  tt.tic ();
  pcl::PCLPointCloud2 blob;
  if (!pcl_ppss::tools::loadCloud (path, cloud, non_finite, &blob))
    return false;
  attributes = pcl_ppss::tools::attributesOf (blob);
  if (normals)
    *normals = pcl_ppss::tools::normalsOf (blob);
  print_info (stderr, "> Loaded %s [%g ms : %zu points, %zu non-finite skipped]\n", path.c_str (), tt.toc (),
              cloud.size (), non_finite);
  return true;
}

bool
loadMesh (const std::string& path, pcl_ppss::eval::TriangleMesh& mesh)
{
  pcl::console::TicToc tt;
  tt.tic ();
  pcl::PolygonMesh polygon_mesh;
  std::string error;
  if (!pcl_ppss::tools::printedIfFailed (pcl_ppss::io::readPlyMesh (path, polygon_mesh, error), error))
    return false;
  bool converted = false;
  {
    const pcl_ppss::tools::ScopedQuietConsole quiet; // fromPolygonMesh's PCL_ERROR: one message of ours
    converted = pcl_ppss::eval::fromPolygonMesh (polygon_mesh, mesh);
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

/** \brief One line of key=value pairs, added to in order. */
class KeyLine
{
public:
  template <typename T>
  void operator() (const char* key, const char* format, T value)
  {
    char buffer[256];
    std::snprintf (buffer, sizeof (buffer), format, value);
    line_ += (line_.empty () ? "" : " ") + std::string (key) + "=" + buffer;
  }

  const std::string& str () const { return line_; }

private:
  std::string line_;
};

/** \brief The Metro-style measure with the widths it used. */
struct Metro
{
  pcl_ppss::eval::DistanceStats stats;
  double h_ref = 0.0;
  double h_test = 0.0;
};

bool
measureMetro (const Options& options, const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& test,
              const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& ref, Metro& metro)
{
  if (!gaussianWidth (*ref, options.width, "REF", "-width", metro.h_ref) ||
      !gaussianWidth (*test, options.test_width, "TEST", "-test_width", metro.h_test))
    return false;
  // Samples within half the smaller width of a TEST point (see metroErrorOfClouds).
  pcl::console::TicToc tt;
  tt.tic ();
  print_info (stderr, "> Metro: %d samples within %g of TEST, projected onto both MLS surfaces\n", options.samples,
              0.5 * std::min (metro.h_test, metro.h_ref));
  metro.stats = pcl_ppss::eval::metroErrorOfClouds (
    test, ref, metro.h_test, metro.h_ref, static_cast<std::size_t> (options.samples),
    static_cast<std::uint64_t> (options.seed), static_cast<unsigned int> (options.threads),
    pcl_ppss::tools::makeProgressPrinter ("metro"));
  print_info (stderr, "> Metro [%g ms : %zu measured, %zu failed]\n", tt.toc (), metro.stats.count, metro.stats.failed);
  if (metro.stats.count == 0)
  {
    print_error ("No Metro sample could be projected onto both MLS surfaces (-test_width %g, -width %g too small?).\n",
                 metro.h_test, metro.h_ref);
    return false;
  }
  return true;
}

/** \brief Accuracy of TEST's points against the mesh and coverage of the mesh by them. */
void
addMeshMeasures (const pcl::PointCloud<pcl::PointXYZ>& test, const pcl_ppss::eval::TriangleMesh& mesh,
                 const Options& options, double diagonal, KeyLine& line)
{
  const auto threads = static_cast<unsigned int> (options.threads);
  pcl::console::TicToc tt;
  tt.tic ();
  const std::vector<Eigen::Vector3d> points = pcl_ppss::eval::positionsOf (test);
  const pcl_ppss::eval::TriangleMeshDistance distance (mesh);
  const pcl_ppss::eval::DistanceStats accuracy =
    pcl_ppss::eval::meshAccuracy (points, distance, threads, pcl_ppss::tools::makeProgressPrinter ("accuracy"));
  const std::size_t coverage_samples = std::max (min_coverage_samples, 4 * points.size ());
  const pcl_ppss::eval::DistanceStats coverage =
    pcl_ppss::eval::meshCoverage (points, mesh, coverage_samples, static_cast<std::uint64_t> (options.seed), threads,
                                  pcl_ppss::tools::makeProgressPrinter ("coverage"));
  print_info (stderr, "> Accuracy of %zu points and coverage of %zu mesh samples [%g ms]\n", points.size (),
              coverage_samples, tt.toc ());
  const double unit = diagonal * relative_unit;
  line ("accuracy_mean", "%.6g", accuracy.mean / unit);
  line ("accuracy_rms", "%.6g", accuracy.rms / unit);
  line ("accuracy_max", "%.6g", accuracy.max / unit);
  line ("coverage_mean", "%.6g", coverage.mean / unit);
  line ("coverage_max", "%.6g", coverage.max / unit);
}

/** \brief MPEG's D1 and D2 of TEST against REF (eval/point_distortion.h), with REF's own normals when
 * it has them and -normals_k is not given. */
bool
addDistortionMeasures (const pcl::PointCloud<pcl::PointXYZ>& test, const pcl::PointCloud<pcl::PointXYZ>& ref,
                       const std::vector<Eigen::Vector3d>& ref_normals, const Options& options, double diagonal,
                       KeyLine& line)
{
  pcl::console::TicToc tt;
  tt.tic ();
  pcl_ppss::eval::PointDistortionOptions distortion_options;
  distortion_options.normals_k = options.normals_k;
  distortion_options.threads = static_cast<unsigned int> (options.threads);
  const bool own_normals = !options.normals_k_given && !ref_normals.empty () && ref_normals.size () == ref.size ();
  const pcl_ppss::eval::PointDistortion d =
    pcl_ppss::eval::pointDistortion (pcl_ppss::eval::positionsOf (ref), pcl_ppss::eval::positionsOf (test),
                                     own_normals ? &ref_normals : nullptr, distortion_options);
  if (!d.error.empty ())
  {
    print_error ("D1/D2: %s.\n", d.error.c_str ());
    return false;
  }
  print_info (stderr, "> D1/D2 [%g ms : REF's normals %s, %zu duplicates merged]\n", tt.toc (),
              own_normals ? "from its fields"
                          : ("by PCA of " + std::to_string (options.normals_k) + " neighbours").c_str (),
              d.duplicates_merged);
  const double peak = options.peak > 0.0 ? options.peak : diagonal;
  const double unit = diagonal * relative_unit;
  line ("d1_mse", "%.9g", d.d1_mse);
  line ("d1_rms", "%.6g", std::sqrt (d.d1_mse) / unit);
  line ("d1_psnr", "%.4f", pcl_ppss::eval::distortionPsnr (d.d1_mse, peak, options.psnr_factor));
  line ("d2_mse", "%.9g", d.d2_mse);
  line ("d2_rms", "%.6g", std::sqrt (d.d2_mse) / unit);
  line ("d2_psnr", "%.4f", pcl_ppss::eval::distortionPsnr (d.d2_mse, peak, options.psnr_factor));
  line ("d2_p50", "%.6g", d.d2_p50 / unit);
  line ("d2_p90", "%.6g", d.d2_p90 / unit);
  line ("d2_p99", "%.6g", d.d2_p99 / unit);
  line ("d2_max", "%.6g", d.d2_max / unit);
  line ("psnr_peak", "%.9g", peak);
  line ("normals", "%s", own_normals ? "ref" : "pca");
  line ("duplicates_merged", "%zu", d.duplicates_merged);
  return true;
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
  pcl::console::TicToc total_time;
  total_time.tic ();

  auto test = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  auto ref = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  std::size_t test_non_finite = 0;
  std::size_t ref_non_finite = 0;
  pcl_ppss::tools::CloudAttributes test_attributes, ref_attributes;
  std::vector<Eigen::Vector3d> ref_normals;
  if (!loadCloud (options.test_path, *test, test_non_finite, test_attributes) ||
      !loadCloud (options.ref_path, *ref, ref_non_finite, ref_attributes, &ref_normals))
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
  KeyLine line;
  Metro metro;
  if (options.metro)
  {
    if (!measureMetro (options, test, ref, metro))
      return EXIT_FAILURE;
    const double unit = diagonal * relative_unit;
    line ("metro_mean", "%.6g", metro.stats.mean / unit);
    line ("metro_rms", "%.6g", metro.stats.rms / unit);
    line ("metro_max", "%.6g", metro.stats.max / unit);
  }
  if (!mesh.triangles.empty ())
    addMeshMeasures (*test, mesh, options, diagonal, line);
  addAttributeMeasures (test_attributes, ref_attributes, line);
  if (!addDistortionMeasures (*test, *ref, ref_normals, options, diagonal, line))
    return EXIT_FAILURE;
  line ("test_points", "%zu", test->size ());
  line ("ref_points", "%zu", ref->size ());
  line ("non_finite_skipped", "%zu", test_non_finite + ref_non_finite);
  line ("diagonal", "%.9g", diagonal);
  if (options.metro)
  {
    line ("width", "%.9g", metro.h_ref);
    line ("test_width", "%.9g", metro.h_test);
    line ("metro_samples", "%zu", metro.stats.count + metro.stats.failed);
    line ("metro_failed", "%zu", metro.stats.failed);
  }
  std::printf ("%s\n", line.str ().c_str ());
  std::fflush (stdout);
  print_info (stderr, "> Done [%g ms]\n", total_time.toc ());
  return EXIT_SUCCESS;
}
