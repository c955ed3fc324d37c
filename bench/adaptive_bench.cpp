// SPDX-License-Identifier: BSD-3-Clause
// Adaptive refinement benchmark: the bunny encoded with PPSSCodec's defaults, decoded
// (a) plain, (b) with two view-dependent levels for an eye close to its head, (c) with two uniform
// levels (the anchor: the density (b) reaches near the eye, everywhere). Reported: points, decode
// time (medians of --repeats), the density near the eye against far from it, and the largest spacing
// ratio between touching cells (a seam between regions k levels apart shows as about 2^k).
#include "bench_common.h"

#include <pcl_ppss/eval/spacing_field.h>
#include <pcl_ppss/ppss_codec.h>
#include <pcl_ppss/refine/target_spacing.h>

#include <pcl/io/pcd_io.h>
#include <pcl/pcl_config.h>

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

using namespace pcl_ppss_bench;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

struct Options
{
  std::string data_dir = PCL_PPSS_BENCH_DATA_DIR;
  int repeats = 3;
  int threads = 2;
  double angle = 0.005;
  double cell_factor = 8.0;               // cells of the spacing measure, in units of the last coded rho
  Eigen::Vector3d eye{-0.13, 0.14, 0.06}; // in front of the bunny's face (its head is near x = -0.065)
};

void
printHelp (const char* name)
{
  std::printf ("Usage: %s [--data-dir D] [--repeats N] [--threads N] [--view-angle a] [--eye x,y,z] [--cell c]\n"
               "  Decodes the bunny's stream plain, with 2 view-dependent levels (spacing = a x distance to the\n"
               "  eye; default a = 0.005, eye -0.13,0.14,0.06: close to the head) and with 2 uniform levels;\n"
               "  the spacing is measured on cells of c x the last coded rho (default 8).\n",
               name);
}

bool
parseOptions (int argc, char** argv, Options& o)
{
  for (int i = 1; i < argc; i += 2)
  {
    const std::string flag = argv[i];
    if (i + 1 >= argc)
    {
      std::fprintf (stderr, "Error: %s needs a value.\n", flag.c_str ());
      return false;
    }
    const std::string value = argv[i + 1];
    char* end = nullptr;
    if (flag == "--data-dir")
      o.data_dir = value;
    else if (flag == "--repeats" && (o.repeats = static_cast<int> (std::strtol (value.c_str (), &end, 10))) >= 1 &&
             !*end)
      continue;
    else if (flag == "--threads" && (o.threads = static_cast<int> (std::strtol (value.c_str (), &end, 10))) >= 0 &&
             !*end)
      continue;
    else if (flag == "--view-angle" && (o.angle = std::strtod (value.c_str (), &end)) > 0.0 && !*end)
      continue;
    else if (flag == "--cell" && (o.cell_factor = std::strtod (value.c_str (), &end)) > 0.0 && !*end)
      continue;
    else if (flag == "--eye" && std::sscanf (value.c_str (), "%lf,%lf,%lf", &o.eye.x (), &o.eye.y (), &o.eye.z ()) == 3)
      continue;
    else
    {
      std::fprintf (stderr, "Error: bad argument %s %s (see --help).\n", flag.c_str (), value.c_str ());
      return false;
    }
  }
  return true;
}

struct Run
{
  std::string name;
  std::size_t points = 0;
  std::vector<double> seconds;
  pcl_ppss::eval::SpacingField field;
  double near_far = 0.0;
  double near_spacing = 0.0;
  bool prefix_identical = false;
};

} // namespace

int
main (int argc, char** argv)
{
  if (helpRequested (argc, argv))
  {
    printHelp (argv[0]);
    return EXIT_SUCCESS;
  }
  Options o;
  if (!parseOptions (argc, argv, o))
    return EXIT_FAILURE;
  const std::string load_at_start = readLoadAverage ();
  Cloud bunny;
  if (pcl::io::loadPCDFile (o.data_dir + "/bunny.pcd", bunny) != 0)
  {
    std::fprintf (stderr, "Error: cannot read %s/bunny.pcd.\n", o.data_dir.c_str ());
    return EXIT_FAILURE;
  }
  pcl_ppss::PPSSCodec<pcl::PointXYZ> encoder;
  encoder.setNumberOfThreads (static_cast<unsigned int> (o.threads));
  std::ostringstream encoded;
  if (!encoder.encode (bunny, encoded))
  {
    std::fprintf (stderr, "Error: encoding failed: %s.\n", encoder.getErrorMessage ().c_str ());
    return EXIT_FAILURE;
  }
  const std::string stream = encoded.str ();
  const auto& coded = encoder.getHierarchy ();
  const double rho_last = coded.statistics.back ().parameters.rho;
  const double cell = o.cell_factor * rho_last;

  std::vector<Run> runs (3);
  runs[0].name = "decoded levels 0-3";
  runs[1].name = "+ 2 view-dependent levels";
  runs[2].name = "+ 2 uniform levels (anchor)";
  for (int r = 0; r < o.repeats; ++r)
    for (std::size_t k = 0; k < runs.size (); ++k)
    {
      pcl_ppss::PPSSCodec<pcl::PointXYZ> decoder;
      decoder.setNumberOfThreads (static_cast<unsigned int> (o.threads));
      if (k == 1)
        decoder.setAdaptiveRefinement (2, pcl_ppss::refine::viewDistanceSpacing (o.eye, o.angle));
      if (k == 2)
        decoder.setAdaptiveRefinement (2, {});
      std::istringstream in (stream);
      Cloud out;
      const auto start = std::chrono::steady_clock::now ();
      if (!decoder.decode (in, out))
      {
        std::fprintf (stderr, "Error: decoding failed: %s.\n", decoder.getErrorMessage ().c_str ());
        return EXIT_FAILURE;
      }
      runs[k].seconds.push_back (secondsSince (start));
      std::fprintf (stderr, "repeat %d, %s: %zu points, %.2f s\n", r + 1, runs[k].name.c_str (), out.size (),
                    runs[k].seconds.back ());
      if (r > 0)
        continue;
      const auto& h = decoder.getHierarchy ();
      runs[k].points = h.points.size ();
      runs[k].prefix_identical =
        h.points.size () >= coded.points.size () &&
        std::memcmp (h.points.data (), coded.points.data (), coded.points.size () * sizeof (pcl::PointXYZ)) == 0;
      runs[k].field = pcl_ppss::eval::measureSpacingField (h.points, cell);
      runs[k].near_far = pcl_ppss::eval::nearFarDensityRatio (runs[k].field, o.eye);
      runs[k].near_spacing = pcl_ppss::eval::nearFarSpacing (runs[k].field, o.eye).near;
    }
  const std::string load_at_end = readLoadAverage ();

  std::printf ("\n## Adaptive refinement benchmark (issue 5)\n\n");
  printRunContext (argc, argv, load_at_start, load_at_end);
  std::printf ("- build: %s, compiler %s, PCL %s; %d threads, %d repeats (medians)\n", PCL_PPSS_BENCH_BUILD_TYPE,
               __VERSION__, PCL_VERSION_PRETTY, o.threads, o.repeats);
  std::printf ("- stream: bunny.pcd (%zu points) by PPSSCodec's defaults (e = 1e-4, 3 levels): %zu bytes, %zu "
               "points; last coded rho %.4g\n",
               bunny.size (), stream.size (), coded.points.size (), rho_last);
  std::printf ("- target: viewDistanceSpacing, eye (%g, %g, %g), angle %g (spacing = angle x distance)\n", o.eye.x (),
               o.eye.y (), o.eye.z (), o.angle);
  std::printf (
    "- measure: eval::measureSpacingField, cells of %.4g (%g x last coded rho), >= 8 interior points; spacing = "
    "median sqrt(pi r_8^2 / 8); near/far = (far / near spacing)^2 over the 10%% of cells nearest / "
    "farthest from the eye; seam = largest spacing ratio of touching cells\n\n",
    cell, o.cell_factor);
  std::printf (
    "| decode | points | seconds | near/far density | near spacing | largest neighbour ratio (where) | coded "
    "levels bit-identical |\n|---|---|---|---|---|---|---|\n");
  for (const auto& run : runs)
    std::printf ("| %s | %zu | %.2f | %.2f | %.4g | %.2f (%.3f, %.3f, %.3f) | %s |\n", run.name.c_str (), run.points,
                 median (run.seconds), run.near_far, run.near_spacing, run.field.max_neighbour_ratio,
                 run.field.worst_place.x (), run.field.worst_place.y (), run.field.worst_place.z (),
                 run.prefix_identical ? "yes" : "NO");
  std::printf ("\nview-dependent vs uniform: %.2fx the points, %.2fx the decode time, near spacing %.2fx\n",
               static_cast<double> (runs[1].points) / static_cast<double> (runs[2].points),
               median (runs[1].seconds) / median (runs[2].seconds), runs[1].near_spacing / runs[2].near_spacing);
  return EXIT_SUCCESS;
}
