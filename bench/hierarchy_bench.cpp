// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file hierarchy_bench.cpp
 * \brief Progressive hierarchy benchmark: PPSSBaseSampler + PPSSRefiner on the bundled
 * bunny and horse and on a synthetic 1,000,000-point height field, with the fidelity and
 * speed targets checked in the same run.
 *
 * Per model: R is loaded (or generated); the hierarchy (base set, then the refiner with R as its
 * reference) is built --repeats times with --threads threads (timed: std::chrono::steady_clock
 * around filter() and around process(), nothing else), and once with 1 thread, whose points must be
 * bit-identical. The first timed run is evaluated level by level with the library's error measures:
 * - Metro: eval::metroErrorOfClouds (P_k, R) exactly as ppss_error reports metro_mean (h_test =
 *   2 x spacing(P_k), h_ref = 2 x spacing(R), 30,000 samples, seed 1);
 * - with a mesh: eval::meshAccuracy (P_k to the triangles) and eval::meshCoverage (area-uniform mesh
 *   samples to the nearest point of P_k; ppss_error's sample count max(200000, 4 |P_k|), seed 1);
 * - the synthetic surface: the Euclidean distance of P_k to z = f(x, y) (Newton on the closest point).
 * Anchors: R itself and R smoothed by MLSSmoothing (what ppss_smooth does: h = 2 x spacing(R)).
 * All distances are in units of 1e-4 of R's bounding-box diagonal, as ppss_error prints them.
 * Everything runs in this one process (no forks, no tools); progress goes to stderr, the Markdown
 * report to stdout.
 */

#include "hierarchy_report.h"
#include "synthetic_surface.h"

#include <pcl_ppss/eval/error_measures.h>
#include <pcl_ppss/eval/triangle_mesh.h>
#include <pcl_ppss/mls_smoothing.h>
#include <pcl_ppss/point_spacing.h>
#include <pcl_ppss/ppss_base_sampler.h>
#include <pcl_ppss/ppss_refiner.h>

#include <pcl/PolygonMesh.h>
#include <pcl/common/common.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/pcl_config.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using namespace pcl_ppss_bench;

/** \brief Seed of the Metro and coverage samples (ppss_error's default). */
constexpr std::uint64_t eval_seed = 1;
/** \brief Newton steps of the closest point on the synthetic surface. */
constexpr int newton_steps = 4;

/** \brief Command-line options; the defaults are the configuration of the targets. */
struct Options
{
  int repeats = 3;
  std::vector<Dataset> datasets = {Dataset::Bunny, Dataset::Horse, Dataset::Synthetic};
  int points = 1000000; ///< synthetic size
  double noise = 0.1;   ///< synthetic z noise, standard deviation in grid spacings
  int seed = 1;         ///< synthetic jitter and noise
  std::string data_dir = PCL_PPSS_BENCH_DATA_DIR;
  double base_width_factor = 3.4; ///< sampler h = this x spacing(R)
  int levels = 3;
  double rho0_factor = 3.2; ///< rho_0 = this x spacing(R) (4 x 0.8: the last of 3 levels gets 0.8)
  double h0_factor = 0.0;   ///< h_0 = this x spacing(base set); 0: the refiner's default (2)
  int threads = 2;          ///< timed runs (and evaluation); the check run uses 1
  int metro_samples = 30000;
  int coverage_samples = 0; ///< 0: ppss_error's rule max(200000, 4 |P|)
};

// ------------------------------------------------------------------------------------------ model

/** \brief One model: R, its spacing and diagonal, and the ground-truth mesh when there is one. */
struct Model
{
  Dataset dataset = Dataset::Bunny;
  std::string cloud_path, mesh_path;
  Cloud::Ptr reference{new Cloud};
  double spacing = 0.0;  ///< estimatePointSpacing (R)
  double diagonal = 0.0; ///< R's bounding-box diagonal: the distance unit is 1e-4 of it
  pcl_ppss::eval::TriangleMesh mesh;
  std::unique_ptr<pcl_ppss::eval::TriangleMeshDistance> mesh_distance; ///< null without a mesh

  double unit () const { return distance_unit * diagonal; }
};

/** \brief Load or generate R (and the mesh); false with a message on failure. */
bool
loadModel (const Options& options, Dataset dataset, Model& model, std::string& error)
{
  model.dataset = dataset;
  if (dataset == Dataset::Synthetic)
    pcl_ppss_bench::generateSynthetic (static_cast<std::size_t> (options.points), options.noise,
                                       static_cast<unsigned int> (options.seed), *model.reference);
  else
  {
    model.cloud_path = options.data_dir + "/" + datasetName (dataset) + ".pcd";
    model.mesh_path = options.data_dir + "/" + datasetName (dataset) + ".ply";
    pcl::PolygonMesh polygon_mesh;
    if (pcl::io::loadPCDFile<pcl::PointXYZ> (model.cloud_path, *model.reference) < 0 || model.reference->empty ())
    {
      error = "cannot read " + model.cloud_path;
      return false;
    }
    if (pcl::io::loadPLYFile (model.mesh_path, polygon_mesh) < 0 ||
        !pcl_ppss::eval::fromPolygonMesh (polygon_mesh, model.mesh))
    {
      error = "cannot read the mesh " + model.mesh_path;
      return false;
    }
    model.mesh_distance = std::make_unique<pcl_ppss::eval::TriangleMeshDistance> (model.mesh);
  }
  model.spacing = pcl_ppss::estimatePointSpacing (*model.reference);
  pcl::PointXYZ min_p, max_p;
  pcl::getMinMax3D (*model.reference, min_p, max_p);
  model.diagonal = (max_p.getVector3fMap ().cast<double> () - min_p.getVector3fMap ().cast<double> ()).norm ();
  if (!(model.spacing > 0.0) || !(model.diagonal > 0.0))
  {
    error = "R has no usable spacing or extent";
    return false;
  }
  return true;
}

// ------------------------------------------------------------------------------------------ hierarchy

/** \brief Build the hierarchy of R with the benchmark's configuration on \a threads threads. */
Run
buildHierarchy (const Options& options, const Model& model, unsigned int threads)
{
  Run run;
  run.threads = threads;
  auto base = pcl::make_shared<Cloud> ();
  pcl_ppss::PPSSBaseSampler<pcl::PointXYZ> sampler;
  sampler.setInputCloud (model.reference);
  sampler.setGaussianWidth (options.base_width_factor * model.spacing);
  sampler.setNumberOfThreads (threads);
  auto start = std::chrono::steady_clock::now ();
  sampler.filter (*base);
  run.sampler_seconds = secondsSince (start);
  run.sampler_statistics = sampler.getStatistics ();
  run.base_size = base->size ();
  if (base->size () < 9)
  {
    run.error = format ("the base set has %zu points", base->size ());
    return run;
  }
  run.base_spacing = pcl_ppss::estimatePointSpacing (*base);

  pcl_ppss::PPSSRefiner<pcl::PointXYZ, pcl::PointNormal> refiner;
  refiner.setInputCloud (base);
  refiner.setReferenceCloud (model.reference);
  // The bench's configuration: the global halving schedule its figures were measured with.
  refiner.setLevelSchedule (pcl_ppss::codec::LevelSchedule::Uniform);
  refiner.setNumberOfLevels (options.levels);
  refiner.setSamplingInterval (options.rho0_factor * model.spacing);
  refiner.setGaussianWidth (options.h0_factor > 0.0 ? options.h0_factor * run.base_spacing : 0.0);
  refiner.setNumberOfThreads (threads);
  pcl::PointCloud<pcl::PointNormal> output;
  start = std::chrono::steady_clock::now ();
  refiner.process (output);
  run.refiner_seconds = secondsSince (start);
  if (output.empty ())
  {
    run.error = "the refiner failed: " + refiner.getErrorMessage ();
    return run;
  }
  run.hierarchy = refiner.getHierarchy ();
  run.schedule = refiner.getUsedSchedule ();
  run.reference_width = refiner.getUsedReferenceGaussianWidth ();
  run.inserted = run.hierarchy.points.size () - run.hierarchy.prefixSize (0);
  return run;
}

/** \brief Bit-identical hierarchies: level offsets, the bytes of every position and displacement. */
bool
identical (const pcl_ppss::refine::Hierarchy& a, const pcl_ppss::refine::Hierarchy& b)
{
  if (a.level_offsets != b.level_offsets || a.points.size () != b.points.size () ||
      a.displacements.size () != b.displacements.size ())
    return false;
  for (std::size_t i = 0; i < a.points.size (); ++i)
    if (std::memcmp (a.points[i].data, b.points[i].data, 3 * sizeof (float)) != 0)
      return false;
  return a.displacements.empty () ||
         std::memcmp (a.displacements.data (), b.displacements.data (), a.displacements.size () * sizeof (double)) == 0;
}

// ------------------------------------------------------------------------------------------ evaluation

/** \brief Accuracy and coverage against the mesh, or the distance to the analytic surface. */
void
evaluateSurface (const Options& options, const Model& model, const std::vector<Eigen::Vector3d>& points, Errors& errors)
{
  const auto threads = static_cast<unsigned int> (options.threads);
  if (model.mesh_distance)
  {
    errors.accuracy = pcl_ppss::eval::meshAccuracy (points, *model.mesh_distance, threads);
    errors.coverage_samples = options.coverage_samples > 0 ? static_cast<std::size_t> (options.coverage_samples)
                                                           : std::max<std::size_t> (200000, 4 * points.size ());
    errors.coverage = pcl_ppss::eval::meshCoverage (points, model.mesh, errors.coverage_samples, eval_seed, threads);
    errors.has_accuracy = errors.has_coverage = true;
    return;
  }
  const HeightField field;
  std::vector<double> distances (points.size ());
  for (std::size_t i = 0; i < points.size (); ++i)
    distances[i] = field.closestDistance (points[i], newton_steps);
  errors.accuracy = pcl_ppss::eval::summarize (distances);
  errors.has_accuracy = true;
}

/** \brief Metro error of P_k against R, as ppss_error computes metro_*. */
void
evaluateMetro (const Options& options, const Model& model, const Cloud::ConstPtr& prefix, Errors& errors)
{
  const double h_test = pcl_ppss::default_h_over_spacing * pcl_ppss::estimatePointSpacing (*prefix);
  const double h_ref = pcl_ppss::default_h_over_spacing * model.spacing;
  errors.metro = pcl_ppss::eval::metroErrorOfClouds (prefix, model.reference, h_test, h_ref,
                                                     static_cast<std::size_t> (options.metro_samples), eval_seed,
                                                     static_cast<unsigned int> (options.threads));
  errors.has_metro = errors.metro.count > 0;
}

/** \brief The errors of every level prefix of the first timed run. */
void
evaluateLevels (const Options& options, const Model& model, ModelResult& result)
{
  const char* name = datasetName (result.dataset);
  const auto& hierarchy = result.first ().hierarchy;
  for (int k = 0; k < hierarchy.levelCount (); ++k)
  {
    const auto start = std::chrono::steady_clock::now ();
    auto prefix = pcl::make_shared<Cloud> ();
    prefix->assign (hierarchy.points.begin (),
                    hierarchy.points.begin () + static_cast<std::ptrdiff_t> (hierarchy.prefixSize (k)),
                    static_cast<pcl::index_t> (hierarchy.prefixSize (k)));
    Errors errors;
    evaluateMetro (options, model, prefix, errors);
    evaluateSurface (options, model, pcl_ppss::eval::positionsOf (*prefix), errors);
    result.levels.push_back (errors);
    std::fprintf (stderr, "%s: level %d evaluated (%.1f s)\n", name, k, secondsSince (start));
  }
}

/** \brief The anchors' errors: R, and R's own MLS surface (ppss_smooth: h = 2 x spacing). */
void
evaluateAnchors (const Options& options, const Model& model, ModelResult& result)
{
  const char* name = datasetName (result.dataset);
  const auto start = std::chrono::steady_clock::now ();
  evaluateSurface (options, model, pcl_ppss::eval::positionsOf (*model.reference), result.raw);
  pcl_ppss::MLSSmoothing<pcl::PointXYZ, pcl::PointNormal> smoothing;
  smoothing.setInputCloud (model.reference);
  smoothing.setGaussianWidth (pcl_ppss::default_h_over_spacing * model.spacing);
  smoothing.setNumberOfThreads (static_cast<unsigned int> (options.threads));
  pcl::PointCloud<pcl::PointNormal> smoothed;
  const auto smoothing_start = std::chrono::steady_clock::now ();
  smoothing.process (smoothed);
  result.smoothing_seconds = secondsSince (smoothing_start);
  result.smoothed_points = smoothed.size ();
  std::vector<Eigen::Vector3d> smoothed_positions;
  smoothed_positions.reserve (smoothed.size ());
  for (const auto& p : smoothed)
    smoothed_positions.emplace_back (p.x, p.y, p.z);
  evaluateSurface (options, model, smoothed_positions, result.smoothed);
  std::fprintf (stderr, "%s: anchors evaluated (%.1f s)\n", name, secondsSince (start));
}

/** \brief Build, check and evaluate one model. */
ModelResult
benchmarkModel (const Options& options, Dataset dataset)
{
  ModelResult result;
  result.dataset = dataset;
  Model model;
  const char* name = datasetName (dataset);
  auto start = std::chrono::steady_clock::now ();
  if (!loadModel (options, dataset, model, result.error))
    return result;
  result.reference_points = model.reference->size ();
  result.spacing = model.spacing;
  result.diagonal = model.diagonal;
  result.mesh_vertices = model.mesh.vertices.size ();
  result.mesh_triangles = model.mesh.triangles.size ();
  std::fprintf (stderr, "%s: R has %zu points, spacing %.6g (%.1f s)\n", name, result.reference_points, model.spacing,
                secondsSince (start));

  const auto report_run = [&] (const Run& run, const char* what) {
    if (run.error.empty ())
      std::fprintf (stderr, "%s: %s (%uT): base %zu, levels -> %zu points, sampler %.3f s, refiner %.3f s\n", name,
                    what, run.threads, run.base_size, run.hierarchy.points.size (), run.sampler_seconds,
                    run.refiner_seconds);
    else
      std::fprintf (stderr, "%s: %s (%uT) FAILED: %s\n", name, what, run.threads, run.error.c_str ());
  };
  const auto timed_threads = static_cast<unsigned int> (options.threads);
  result.identical_runs = true;
  for (int r = 0; r < options.repeats; ++r)
  {
    Run run = buildHierarchy (options, model, timed_threads);
    report_run (run, format ("timed run %d/%d", r + 1, options.repeats).c_str ());
    if (!run.error.empty ())
    {
      result.error = run.error;
      return result;
    }
    if (r > 0)
    {
      result.identical_runs = result.identical_runs && identical (run.hierarchy, result.first ().hierarchy);
      run.hierarchy.points.clear (); // keep the statistics, drop the points
      run.hierarchy.displacements.clear ();
    }
    result.runs.push_back (std::move (run));
  }
  result.single = buildHierarchy (options, model, 1);
  report_run (result.single, "check run");
  result.identical_1t = result.single.error.empty () && identical (result.single.hierarchy, result.first ().hierarchy);
  result.single.hierarchy.points.clear ();

  evaluateLevels (options, model, result);
  evaluateAnchors (options, model, result);
  return result;
}

void
printHelp (const char* program)
{
  std::printf (
    "Usage: %s [options]\n"
    "Builds the progressive hierarchy (PPSSBaseSampler + PPSSRefiner with R as reference) on the bunny,\n"
    "the horse and a synthetic surface, evaluates every level and checks the targets of issue 3.\n"
    "Options (defaults: the configuration of the targets):\n"
    "  --repeats N              timed builds per model; medians are reported (default 3)\n"
    "  --dataset NAME           bunny, horse, synthetic or all (default all)\n"
    "  --points N               size of the synthetic surface (default 1000000)\n"
    "  --noise S                synthetic z noise, standard deviation in grid spacings (default 0.1)\n"
    "  --seed N                 seed of the synthetic jitter and noise (default 1)\n"
    "  --data-dir DIR           directory with bunny/horse .pcd and .ply (default %s)\n"
    "  --base-width-factor F   sampler h = F x spacing(R) (default 3.4)\n"
    "  --levels L               refinement steps (default 3)\n"
    "  --rho0-factor F          rho_0 = F x spacing(R) (default 3.2 = 4 x 0.8)\n"
    "  --h0-factor F            h_0 = F x spacing(base set); 0 = the refiner's default, 2 (default 0)\n"
    "  --threads N              threads of the timed runs and the evaluation (default 2); a check run uses 1\n"
    "  --metro-samples N        Metro samples per level (default 30000, as ppss_error)\n"
    "  --coverage-samples N     mesh samples of the coverage; 0 = ppss_error's max(200000, 4 |P|) (default 0)\n"
    "  -h, --help               this text\n",
    program, PCL_PPSS_BENCH_DATA_DIR);
}

/** \brief Parse the options; false (after a message) on an unknown or malformed one. */
bool
parseOptions (int argc, char** argv, Options& options)
{
  struct Number
  {
    const char* flag;
    double* real;
    int* integer;
    double min, max;
  };
  const Number numbers[] = {
    {"--repeats", nullptr, &options.repeats, 1, 1000},
    {"--points", nullptr, &options.points, 1000, 200000000},
    {"--noise", &options.noise, nullptr, 0, 10},
    {"--seed", nullptr, &options.seed, 0, 2147483647},
    {"--base-width-factor", &options.base_width_factor, nullptr, 0.1, 100},
    {"--levels", nullptr, &options.levels, 0, 12},
    {"--rho0-factor", &options.rho0_factor, nullptr, 0.01, 1000},
    {"--h0-factor", &options.h0_factor, nullptr, 0, 100},
    {"--threads", nullptr, &options.threads, 1, 1024},
    {"--metro-samples", nullptr, &options.metro_samples, 1, 100000000},
    {"--coverage-samples", nullptr, &options.coverage_samples, 0, 100000000},
  };
  for (int i = 1; i < argc; ++i)
  {
    const std::string flag = argv[i];
    if (i + 1 >= argc)
    {
      std::fprintf (stderr, "Error: '%s' is unknown or needs a value (see --help).\n", flag.c_str ());
      return false;
    }
    const std::string value = argv[++i];
    if (flag == "--data-dir")
    {
      options.data_dir = value;
      continue;
    }
    if (flag == "--dataset")
    {
      if (value == "all")
        options.datasets = {Dataset::Bunny, Dataset::Horse, Dataset::Synthetic};
      else if (value == "bunny" || value == "horse" || value == "synthetic")
        options.datasets = {value == "bunny" ? Dataset::Bunny : value == "horse" ? Dataset::Horse : Dataset::Synthetic};
      else
      {
        std::fprintf (stderr, "Error: --dataset expects bunny, horse, synthetic or all, not '%s'.\n", value.c_str ());
        return false;
      }
      continue;
    }
    const Number* number = nullptr;
    for (const auto& n : numbers)
      if (flag == n.flag)
        number = &n;
    if (!number)
    {
      std::fprintf (stderr, "Error: unknown argument '%s' (see --help).\n", flag.c_str ());
      return false;
    }
    char* end = nullptr;
    const double parsed = std::strtod (value.c_str (), &end);
    if (end == value.c_str () || *end != '\0' || !(parsed >= number->min && parsed <= number->max) ||
        (number->integer && parsed != std::floor (parsed)))
    {
      std::fprintf (stderr, "Error: %s expects %s in [%g, %g], not '%s'.\n", flag.c_str (),
                    number->integer ? "an integer" : "a number", number->min, number->max, value.c_str ());
      return false;
    }
    if (number->integer)
      *number->integer = static_cast<int> (parsed);
    else
      *number->real = parsed;
  }
  return true;
}

} // namespace

int
main (int argc, char** argv)
{
  if (helpRequested (argc, argv))
  {
    printHelp (argv[0]);
    return EXIT_SUCCESS;
  }
  Options options;
  if (!parseOptions (argc, argv, options))
    return EXIT_FAILURE;
  const std::string load_at_start = readLoadAverage ();
  const auto wall_start = std::chrono::steady_clock::now ();
  std::vector<ModelResult> results;
  for (const Dataset dataset : options.datasets)
    results.push_back (benchmarkModel (options, dataset));
  const double wall_seconds = secondsSince (wall_start);
  const std::string load_at_end = readLoadAverage ();

  std::printf ("\n## Progressive hierarchy benchmark (issue 3)\n\n");
  printRunContext (argc, argv, load_at_start, load_at_end);
  std::printf ("- build: %s, compiler %s, PCL %s\n", PCL_PPSS_BENCH_BUILD_TYPE, __VERSION__, PCL_VERSION_PRETTY);
  std::printf ("- configuration: base set PPSSBaseSampler, h = %g x spacing(R), other defaults; PPSSRefiner<PointXYZ, "
               "PointNormal> with reference R, %d levels, rho_0 = %g x spacing(R), h_0 = %s, halving schedule, other "
               "defaults; %d threads for the timed runs (%d repeats, medians), 1 thread for the identity check\n",
               options.base_width_factor, options.levels, options.rho0_factor,
               options.h0_factor > 0.0 ? format ("%g x spacing(base set)", options.h0_factor).c_str ()
                                       : "the refiner's default (2 x spacing(base set))",
               options.threads, options.repeats);
  std::printf ("- timing: steady_clock around PPSSBaseSampler::filter() and PPSSRefiner::process() only; level "
               "times are the refiner's statistics (seconds), level 0's the sampler's\n");
  std::printf ("- errors in units of 1e-4 of R's bounding-box diagonal: Metro = eval::metroErrorOfClouds (P_k, R) as "
               "ppss_error's metro_mean (h_test = 2 x spacing(P_k), h_ref = 2 x spacing(R), %d samples, seed %llu); "
               "accuracy = eval::meshAccuracy (P_k to the mesh); coverage = eval::meshCoverage (%s, seed %llu); on "
               "the synthetic surface the Euclidean distance to z = f(x, y), closest point by %d Newton steps\n",
               options.metro_samples, static_cast<unsigned long long> (eval_seed),
               options.coverage_samples > 0 ? format ("%d mesh samples", options.coverage_samples).c_str ()
                                            : "max(200000, 4 |P|) mesh samples, as ppss_error",
               static_cast<unsigned long long> (eval_seed), newton_steps);
  std::printf ("- R smoothed: MLSSmoothing<PointXYZ, PointNormal> of R with h = 2 x spacing(R), as ppss_smooth\n");
  std::printf ("- models: bunny and horse from %s (.pcd = R, .ply = mesh); synthetic: z = %g sin(x/%g) cos(y/%g) on "
               "[0,1]^2, %d points on a jittered grid (seed %d), z noise %g grid spacings\n",
               options.data_dir.c_str (), HeightField ().amplitude, HeightField ().length, HeightField ().length,
               options.points, options.seed, options.noise);

  for (const auto& m : results)
    printModel (m);

  std::printf ("\n### Targets\n\n");
  int failures = 0;
  const ModelResult* horse = nullptr;
  const ModelResult* synthetic = nullptr;
  for (const auto& m : results)
  {
    if (m.dataset == Dataset::Horse && m.error.empty ())
      horse = &m;
    if (m.dataset == Dataset::Synthetic && m.error.empty ())
      synthetic = &m;
    if (m.dataset != Dataset::Synthetic)
      printFidelityTargets (m, failures);
  }
  if (horse)
    target (failures, horse->medianTotal () < 5.0,
            format ("6. horse whole hierarchy (sampler + refiner, %d threads) median %.3f s < 5 s", options.threads,
                    horse->medianTotal ()));
  else
    std::printf ("- 6. not measured (needs the horse)\n");
  if (horse && synthetic)
  {
    const double ratio = synthetic->medianCostPerInserted () / horse->medianCostPerInserted ();
    target (failures, ratio <= 1.5 && ratio >= 1.0 / 1.5,
            format ("7. cost per inserted point: synthetic (%zu points) %.3f us vs horse %.3f us, ratio %.3f "
                    "(within 1.5x)",
                    synthetic->reference_points, 1e6 * synthetic->medianCostPerInserted (),
                    1e6 * horse->medianCostPerInserted (), ratio));
  }
  else
    std::printf ("- 7. not measured (needs the horse and the synthetic surface)\n");
  bool all_identical = true;
  for (const auto& m : results)
    all_identical = all_identical && m.error.empty () && m.identical_1t && m.identical_runs;
  std::printf ("- (determinism: 1 thread vs %d threads and run to run, all models: identical: %s)\n", options.threads,
               all_identical ? "yes" : "no");
  if (synthetic)
  {
    std::printf ("\nContext (not issue targets): synthetic surface\n\n");
    int context_failures = 0; // not counted: the fidelity targets are the bunny's and the horse's
    printFidelityTargets (*synthetic, context_failures);
  }
  std::printf ("\n%d target line(s) failed. Total wall time of the benchmark: %.1f s\n", failures, wall_seconds);
  bool any_error = false;
  for (const auto& m : results)
    any_error = any_error || !m.error.empty ();
  return any_error ? EXIT_FAILURE : EXIT_SUCCESS;
}
