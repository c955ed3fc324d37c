// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file hierarchy_report.h
 * \brief hierarchy_bench's results (one build of the hierarchy, the error figures, everything about
 * one model) and their Markdown report: the per-model table and details, and the target lines.
 */
#pragma once

#include "bench_common.h"

#include <pcl_ppss/eval/error_measures.h>
#include <pcl_ppss/point_spacing.h>
#include <pcl_ppss/ppss_base_sampler.h>
#include <pcl_ppss/refine/hierarchy.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace pcl_ppss_bench {

using pcl_ppss::eval::DistanceStats;

/** \brief Distances are reported in units of 1e-4 of R's bounding-box diagonal (as ppss_error). */
constexpr double distance_unit = 1e-4;

/** \brief The models of the benchmark. */
enum class Dataset
{
  Bunny,
  Horse,
  Synthetic
};

/** \brief The model's name, as --dataset spells it. */
inline const char*
datasetName (Dataset dataset)
{
  return dataset == Dataset::Bunny ? "bunny" : dataset == Dataset::Horse ? "horse" : "synthetic";
}

/** \brief One build of the hierarchy: the base set, then the refiner. */
struct Run
{
  unsigned int threads = 0;
  double sampler_seconds = 0.0;
  double refiner_seconds = 0.0;
  pcl_ppss::PPSSBaseSamplerStatistics sampler_statistics;
  std::size_t base_size = 0;
  double base_spacing = 0.0; ///< estimatePointSpacing of the base set (outside the timing)
  pcl_ppss::refine::Hierarchy hierarchy;
  std::vector<pcl_ppss::refine::LevelParameters> schedule;
  double reference_width = 0.0;
  std::size_t inserted = 0; ///< points inserted by all steps: |P_L| - |P_0|
  std::string error;

  double totalSeconds () const { return sampler_seconds + refiner_seconds; }
};

/** \brief The error figures of one point set, in world units; a has_* flag is false when that figure
 * was not measured (Metro: no sample succeeded; coverage: no mesh). */
struct Errors
{
  DistanceStats metro, accuracy, coverage;
  bool has_metro = false, has_accuracy = false, has_coverage = false;
  std::size_t coverage_samples = 0;
};

/** \brief Everything the report prints about one model. */
struct ModelResult
{
  Dataset dataset = Dataset::Bunny;
  std::string error; ///< non-empty: the model failed, nothing else is valid
  std::size_t reference_points = 0;
  double spacing = 0.0, diagonal = 0.0;
  std::size_t mesh_vertices = 0, mesh_triangles = 0;
  std::vector<Run> runs;       ///< the timed runs (only the first keeps its hierarchy's points)
  Run single;                  ///< the 1-thread check run (points dropped after the comparison)
  bool identical_1t = false;   ///< the 1-thread run's hierarchy is bit-identical to the first timed one
  bool identical_runs = false; ///< all timed runs are bit-identical to the first
  std::vector<Errors> levels;  ///< per level prefix P_k of the first timed run
  Errors raw, smoothed;        ///< R itself; R smoothed by MLSSmoothing
  double smoothing_seconds = 0.0;
  std::size_t smoothed_points = 0;

  const Run& first () const { return runs.front (); }
  double unit () const { return distance_unit * diagonal; }
  /** \brief Median over the timed runs of \a get. */
  double medianOf (double (*get) (const Run&)) const
  {
    std::vector<double> values;
    for (const auto& r : runs)
      values.push_back (get (r));
    return median (values);
  }
  double medianSampler () const
  {
    return medianOf ([] (const Run& r) { return r.sampler_seconds; });
  }
  double medianRefiner () const
  {
    return medianOf ([] (const Run& r) { return r.refiner_seconds; });
  }
  double medianTotal () const
  {
    return medianOf ([] (const Run& r) { return r.totalSeconds (); });
  }
  /** \brief Median over the timed runs of refiner seconds / inserted points. */
  double medianCostPerInserted () const
  {
    return medianOf ([] (const Run& r) { return r.refiner_seconds / static_cast<double> (r.inserted); });
  }
  /** \brief Median over the timed runs of the refiner's time for step \a step (P_step -> P_step+1). */
  double medianLevelSeconds (std::size_t step) const
  {
    std::vector<double> values;
    for (const auto& r : runs)
      values.push_back (r.hierarchy.statistics[step].seconds);
    return median (values);
  }
};

// ------------------------------------------------------------------------------------------ report

/** \brief A distance in units of 1e-4 of the diagonal, or "-". */
inline std::string
cell (bool valid, double distance, double unit)
{
  return valid && std::isfinite (distance) ? format ("%.3f", distance / unit) : std::string ("-");
}

/** \brief The times of all runs, comma-separated. */
inline std::string
runTimes (const std::vector<Run>& runs, double (*get) (const Run&))
{
  std::string text;
  for (const auto& r : runs)
    text += format ("%s%.3f", text.empty () ? "" : ", ", get (r));
  return text;
}

/** \brief The summary lines of one model: R, the base set, the refiner, the times, the identity checks. */
inline void
printModelSummary (const ModelResult& m)
{
  const Run& run = m.first ();
  const auto& h = run.hierarchy;
  const double n_ref = static_cast<double> (m.reference_points);
  std::printf ("- R: %zu points, spacing s = %.6g (estimatePointSpacing), bounding-box diagonal %.6g",
               m.reference_points, m.spacing, m.diagonal);
  if (m.mesh_triangles > 0)
    std::printf ("; mesh %zu vertices, %zu triangles", m.mesh_vertices, m.mesh_triangles);
  std::printf ("\n- base set: %zu points = %.2f%% of R (selection %zu + coverage pass %zu), sampler h = %.6g; "
               "sampler time median %.3f s (runs: %s)\n",
               run.base_size, 100.0 * static_cast<double> (run.base_size) / n_ref, run.sampler_statistics.accepted,
               run.sampler_statistics.coverage_added, run.sampler_statistics.h, m.medianSampler (),
               runTimes (m.runs, [] (const Run& r) { return r.sampler_seconds; }).c_str ());
  std::printf ("- refiner: %zu levels, rho_0 = %.6g (%.4g s), h_0 = %.6g (%.4g x base spacing %.6g), reference width "
               "%.6g (%.4g s); time median %.3f s (runs: %s), of which levels %.3f s\n",
               run.schedule.size (), run.schedule.empty () ? 0.0 : run.schedule[0].rho,
               run.schedule.empty () ? 0.0 : run.schedule[0].rho / m.spacing,
               run.schedule.empty () ? 0.0 : run.schedule[0].h,
               run.schedule.empty () ? 0.0 : run.schedule[0].h / run.base_spacing, run.base_spacing,
               run.reference_width, run.reference_width / m.spacing, m.medianRefiner (),
               runTimes (m.runs, [] (const Run& r) { return r.refiner_seconds; }).c_str (), [&] {
                 double sum = 0.0;
                 for (std::size_t i = 0; i < h.statistics.size (); ++i)
                   sum += m.medianLevelSeconds (i);
                 return sum;
               }());
  std::printf ("- whole hierarchy (sampler + refiner), %u threads: median %.3f s (runs: %s); 1 thread: %.3f s "
               "(sampler %.3f s, refiner %.3f s)\n",
               run.threads, m.medianTotal (),
               runTimes (m.runs, [] (const Run& r) { return r.totalSeconds (); }).c_str (), m.single.totalSeconds (),
               m.single.sampler_seconds, m.single.refiner_seconds);
  std::printf ("- cost per inserted point (refiner time / %zu inserted points), median: %.3f us\n", run.inserted,
               1e6 * m.medianCostPerInserted ());
  std::printf ("- hierarchy points 1 thread vs %u threads identical: %s; all %zu timed runs identical: %s\n",
               run.threads, m.identical_1t ? "yes" : "no", m.runs.size (), m.identical_runs ? "yes" : "no");
}

/** \brief The per-level table of one model, with R and R smoothed as anchors. */
inline void
printLevelTable (const ModelResult& m)
{
  const Run& run = m.first ();
  const auto& h = run.hierarchy;
  const double n_ref = static_cast<double> (m.reference_points);
  const double unit = m.unit ();
  const bool mesh = m.mesh_triangles > 0;
  std::printf ("\n| level | rho | h | points | inserted | %% of R | time [s] | Metro mean | %s | coverage mean | "
               "coverage max |\n",
               mesh ? "accuracy mean" : "distance to z = f mean");
  std::printf ("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (int k = 0; k < h.levelCount (); ++k)
  {
    const Errors& e = m.levels[static_cast<std::size_t> (k)];
    const std::size_t points = h.prefixSize (k);
    const bool base = k == 0;
    const auto* s = base ? nullptr : &h.statistics[static_cast<std::size_t> (k - 1)];
    std::printf (
      "| %d%s | %s | %s | %zu | %s | %.1f | %.3f | %s | %s | %s | %s |\n", k, base ? " (base set)" : "",
      base ? "-" : format ("%.4g", s->parameters.rho).c_str (),
      base ? format ("%.4g", run.sampler_statistics.h).c_str () : format ("%.4g", s->parameters.h).c_str (), points,
      base ? "-" : format ("%zu", s->inserted).c_str (), 100.0 * static_cast<double> (points) / n_ref,
      base ? m.medianSampler () : m.medianLevelSeconds (static_cast<std::size_t> (k - 1)),
      cell (e.has_metro, e.metro.mean, unit).c_str (), cell (e.has_accuracy, e.accuracy.mean, unit).c_str (),
      cell (e.has_coverage, e.coverage.mean, unit).c_str (), cell (e.has_coverage, e.coverage.max, unit).c_str ());
  }
  std::printf ("| R (input) | - | - | %zu | - | 100.0 | - | - | %s | %s | %s |\n", m.reference_points,
               cell (m.raw.has_accuracy, m.raw.accuracy.mean, unit).c_str (),
               cell (m.raw.has_coverage, m.raw.coverage.mean, unit).c_str (),
               cell (m.raw.has_coverage, m.raw.coverage.max, unit).c_str ());
  std::printf ("| R smoothed (MLSSmoothing) | - | %.4g | %zu | - | %.1f | %.3f | - | %s | %s | %s |\n",
               pcl_ppss::default_h_over_spacing * m.spacing, m.smoothed_points,
               100.0 * static_cast<double> (m.smoothed_points) / n_ref, m.smoothing_seconds,
               cell (m.smoothed.has_accuracy, m.smoothed.accuracy.mean, unit).c_str (),
               cell (m.smoothed.has_coverage, m.smoothed.coverage.mean, unit).c_str (),
               cell (m.smoothed.has_coverage, m.smoothed.coverage.max, unit).c_str ());
}

/** \brief The details of one model's first timed run: per level its errors and its step's counts. */
inline void
printLevelDetails (const ModelResult& m)
{
  const auto& h = m.first ().hierarchy;
  const double unit = m.unit ();
  const bool mesh = m.mesh_triangles > 0;
  std::printf ("\nDetails (first timed run):\n");
  for (int k = 0; k < h.levelCount (); ++k)
  {
    const Errors& e = m.levels[static_cast<std::size_t> (k)];
    std::printf ("- level %d: Metro rms %s, max %s (%zu samples, %zu failed); %s rms %s, max %s", k,
                 cell (e.has_metro, e.metro.rms, unit).c_str (), cell (e.has_metro, e.metro.max, unit).c_str (),
                 e.metro.count, e.metro.failed, mesh ? "accuracy" : "distance to z = f",
                 cell (e.has_accuracy, e.accuracy.rms, unit).c_str (),
                 cell (e.has_accuracy, e.accuracy.max, unit).c_str ());
    if (e.has_coverage)
      std::printf ("; coverage %zu samples", e.coverage_samples);
    if (k > 0)
    {
      const auto& s = h.statistics[static_cast<std::size_t> (k - 1)];
      std::printf ("; step: %zu candidates, rejected distance %zu, hull %zu, lift %zu, accepted %zu, projection "
                   "failures %zu, rejected reference %zu, source projection failures %zu; |displacement| mean %.3f, "
                   "max %.3f (1e-4 diag); time per inserted point %.3f us",
                   s.candidates, s.rejected_distance, s.rejected_hull, s.rejected_lift, s.accepted,
                   s.projection_failures, s.rejected_reference, s.source_projection_failures,
                   s.mean_abs_displacement / unit, s.max_abs_displacement / unit,
                   1e6 * m.medianLevelSeconds (static_cast<std::size_t> (k - 1)) / static_cast<double> (s.inserted));
    }
    std::printf ("\n");
  }
  std::printf ("- final projections failed: %zu\n", h.final_projection_failures);
  std::printf ("- R: %s rms %s, max %s; R smoothed: %s rms %s, max %s\n", mesh ? "accuracy" : "distance to z = f",
               cell (m.raw.has_accuracy, m.raw.accuracy.rms, unit).c_str (),
               cell (m.raw.has_accuracy, m.raw.accuracy.max, unit).c_str (), mesh ? "accuracy" : "distance to z = f",
               cell (m.smoothed.has_accuracy, m.smoothed.accuracy.rms, unit).c_str (),
               cell (m.smoothed.has_accuracy, m.smoothed.accuracy.max, unit).c_str ());
}

/** \brief One model's section: its summary lines, the per-level table with the anchors, the details. */
inline void
printModel (const ModelResult& m)
{
  const char* name = datasetName (m.dataset);
  std::printf ("\n### %s\n\n", name);
  if (!m.error.empty ())
  {
    std::printf ("FAILED: %s\n", m.error.c_str ());
    return;
  }
  printModelSummary (m);
  printLevelTable (m);
  printLevelDetails (m);
}

/** \brief One target line; counts the failures. */
inline void
target (int& failures, bool pass, const std::string& text)
{
  failures += pass ? 0 : 1;
  std::printf ("- %s %s\n", pass ? "PASS" : "FAIL", text.c_str ());
}

/** \brief Targets 1-5 of one model (the fidelity targets are for the bunny and the horse). */
inline void
printFidelityTargets (const ModelResult& m, int& failures)
{
  const char* name = datasetName (m.dataset);
  if (!m.error.empty ())
  {
    target (failures, false, format ("%s: not measured (%s)", name, m.error.c_str ()));
    return;
  }
  const auto& h = m.first ().hierarchy;
  const double unit = m.unit ();
  const double n_ref = static_cast<double> (m.reference_points);
  const double base_pct = 100.0 * static_cast<double> (h.prefixSize (0)) / n_ref;
  const int last = h.levelCount () - 1;
  const double last_pct = 100.0 * static_cast<double> (h.prefixSize (last)) / n_ref;
  const Errors& final_errors = m.levels.back ();
  target (failures, base_pct >= 3.0 && base_pct <= 6.0, format ("1. %s base set %.2f%% of R (3-6%%)", name, base_pct));
  target (failures, last_pct >= 95.0 && last_pct <= 115.0,
          format ("2. %s last level %.1f%% of |R| (95-115%%)", name, last_pct));
  if (final_errors.has_coverage)
  {
    const double acc = final_errors.accuracy.mean, ref = m.smoothed.accuracy.mean;
    target (failures, acc <= 1.2 * ref,
            format ("3. %s last level mean accuracy %.3f <= 1.2 x R smoothed's %.3f = %.3f (ratio %.3f)", name,
                    acc / unit, ref / unit, 1.2 * ref / unit, acc / ref));
    const double cov = final_errors.coverage.max;
    target (failures, cov < 3.0 * m.spacing,
            format ("4. %s last level coverage max %.3f = %.2f s < 3 s = %.3f (R's own coverage max: %.3f = %.2f s)",
                    name, cov / unit, cov / m.spacing, 3.0 * m.spacing / unit, m.raw.coverage.max / unit,
                    m.raw.coverage.max / m.spacing));
  }
  else
    std::printf ("- (3., 4. need a mesh: %s last level mean distance to z = f %.3f, R smoothed's %.3f, ratio %.3f)\n",
                 name, final_errors.accuracy.mean / unit, m.smoothed.accuracy.mean / unit,
                 final_errors.accuracy.mean / m.smoothed.accuracy.mean);
  bool decreasing = true;
  std::string metro;
  for (std::size_t k = 0; k < m.levels.size (); ++k)
  {
    decreasing = decreasing && m.levels[k].has_metro && (k == 0 || m.levels[k].metro.mean < m.levels[k - 1].metro.mean);
    metro += format ("%s%s", k ? " > " : "", cell (m.levels[k].has_metro, m.levels[k].metro.mean, unit).c_str ());
  }
  target (failures, decreasing, format ("5. %s Metro mean decreases level by level: %s", name, metro.c_str ()));
}

} // namespace pcl_ppss_bench
