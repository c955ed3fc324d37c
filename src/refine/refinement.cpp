// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/mls/point_spacing.h>
#include <pcl_ppss/refine/refinement.h>

#include <algorithm>

namespace pcl_ppss {
namespace refine {

namespace {

/** \brief The builder's options from the settings and the values derived for this run. */
BuildOptions
buildOptionsOf (const RefinementSettings& settings, const RefinementRun& run)
{
  BuildOptions options;
  options.mls.order = settings.mls.order;
  options.mls.cutoff = settings.mls.cutoff;
  options.mls.kernel = settings.mls.kernel;
  options.mls.max_rounds = settings.mls.max_rounds;
  options.schedule = run.schedule;
  options.reference_width = run.reference_width;
  if (settings.final_geometry)
    options.final_width = run.final_width;
  options.curvature_field = settings.curvature_field;
  options.threads = settings.threads;
  options.displacement_hook = settings.hook;
  options.progress = settings.progress;
  options.target_spacing = settings.target_spacing;
  options.settled_ratio = settings.settled_ratio;
  options.thin_after_packing = settings.thin_after_packing;
  options.local_widths = settings.local_widths;
  options.reference_width_at = settings.reference_width_at;
  options.interpolate_reference = settings.interpolate_reference;
  options.fit_normals = settings.fit_normals;
  return options;
}

/** \brief Gains 0 on every level keep nothing of the displacements: the result is the
 * reference-free upsampling (bit for bit), so the reference need not be read. */
bool
allZeroGains (const RefinementSettings& settings, const std::vector<LevelParameters>& schedule)
{
  const auto& gains = settings.gains;
  return !settings.hook && !schedule.empty () && gains.size () >= schedule.size () &&
         std::all_of (gains.begin (), gains.begin () + static_cast<std::ptrdiff_t> (schedule.size ()),
                      [] (double g) { return g == 0.0; });
}

/** \brief The width of S_R: given, or twice R's spacing; false (\a error set) when it cannot be derived. */
bool
referenceWidth (const pcl::PointCloud<pcl::PointXYZ>& reference, double given, unsigned int threads, double& h,
                std::string& error)
{
  h = given > 0.0 ? given : mls::default_h_over_spacing * mls::estimatePointSpacing (reference, threads);
  if (h > 0.0)
    return true;
  error = "the reference cloud has " + std::to_string (reference.size ()) +
          " finite points and no usable spacing (fewer than 9, or no extent); set its width with "
          "setReferenceGaussianWidth()";
  return false;
}

/** \brief The checks and derived values before the build, in the order PPSSRefiner reports them. */
bool
prepareRun (const pcl::PointCloud<pcl::PointXYZ>& base, const pcl::PointCloud<pcl::PointXYZ>* reference,
            const RefinementSettings& settings, RefinementRun& run, std::string& error)
{
  if (reference && !referenceWidth (*reference, settings.reference_width, settings.threads, run.reference_width, error))
    return false;
  if (base.size () < 3)
  {
    error = "the base set has " + std::to_string (base.size ()) + " finite points; at least 3 are needed";
    return false;
  }
  const bool need_spacing = settings.schedule.empty () && settings.h0 == 0.0;
  if (!makeRefinementSchedule (settings, base.size (),
                               need_spacing ? mls::estimatePointSpacing (base, settings.threads) : 0.0, run, error))
    return false;
  if (!areFiniteGains (settings.gains)) // before the build: filterHierarchy would refuse them after it
  {
    error = "every level gain must be finite";
    return false;
  }
  return true;
}

} // namespace

bool
makeRefinementSchedule (const RefinementSettings& settings, std::size_t base_size, double base_spacing,
                        RefinementRun& run, std::string& error)
{
  if (!settings.schedule.empty ())
  {
    run.schedule = settings.schedule;
    run.h0 = settings.schedule.front ().h;
  }
  else
  {
    if (settings.levels < 0)
    {
      error = "the number of levels must be >= 0 (got " + std::to_string (settings.levels) + ")";
      return false;
    }
    double h0 = settings.h0;
    if (h0 == 0.0)
    {
      h0 = mls::default_h_over_spacing * base_spacing;
      if (!(h0 > 0.0))
      {
        error = "cannot derive h_0 from a base set of " + std::to_string (base_size) +
                " points (fewer than 9, or no extent); set it with setGaussianWidth()";
        return false;
      }
    }
    run.h0 = h0;
    const double rho0 = settings.rho0 == 0.0 ? 0.25 * h0 : settings.rho0;
    run.schedule = halvingSchedule (settings.levels, rho0, h0);
  }
  run.final_width = finalWidth (settings, run.schedule, run.h0);
  return true;
}

double
finalWidth (const RefinementSettings& settings, const std::vector<LevelParameters>& schedule, double h0)
{
  if (settings.final_width > 0.0)
    return settings.final_width;
  return schedule.empty () ? h0 : mls::default_h_over_spacing * schedule.back ().rho;
}

BandFilterOptions
bandFilterOptionsFor (const std::vector<double>& gains, const mls::MLSParameters& mls, double final_width,
                      CurvatureField curvature_field, unsigned int threads)
{
  BandFilterOptions filter;
  filter.gains = gains;
  filter.mls = mls;
  filter.final_width = final_width;
  filter.curvature_field = curvature_field;
  filter.threads = threads;
  return filter;
}

bool
prepareBuild (const pcl::PointCloud<pcl::PointXYZ>& base, const RefinementSettings& settings, RefinementRun& run,
              BuildOptions& options, std::string& error)
{
  run = RefinementRun ();
  if (!settings.gains.empty () && !isIdentityGains (settings.gains))
  {
    error = "a build run step by step has no band filter (level gains)";
    return false;
  }
  if (!prepareRun (base, nullptr, settings, run, error))
    return false;
  options = buildOptionsOf (settings, run);
  return true;
}

bool
refineBaseSet (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& base, const std::vector<Eigen::Vector3f>& orientation,
               pcl::PointCloud<pcl::PointXYZ>::ConstPtr reference, const RefinementSettings& settings,
               RefinementRun& run, Hierarchy& out, std::string& error)
{
  run = RefinementRun ();
  out.clear ();
  if (!prepareRun (*base, reference.get (), settings, run, error))
    return false;
  BuildOptions options = buildOptionsOf (settings, run);
  const bool all_zero = allZeroGains (settings, run.schedule);
  if (all_zero)
  {
    reference.reset ();
    options.reference_width = 0.0;
  }
  const bool filtering = !all_zero && !isIdentityGains (settings.gains);
  BandFilterOptions filter;
  if (filtering)
  {
    filter = bandFilterOptionsFor (settings.gains, options.mls, options.final_width, settings.curvature_field,
                                   settings.threads);
    options.final_width = 0.0; // the filter's own final pass gives the output geometry
    // building: the first two thirds, filtering: the rest
    options.progress = ProgressSpan (settings.progress, 0, 667).callback ();
    filter.progress = ProgressSpan (settings.progress, 667, 1000).callback ();
  }
  if (!buildHierarchy (base, orientation, reference, options, out, error))
  {
    out.clear ();
    return false;
  }
  if (!filtering)
    return true;
  Hierarchy filtered;
  if (!filterHierarchy (out, filter, filtered, error))
  {
    out.clear ();
    return false;
  }
  out = std::move (filtered);
  return true;
}

} // namespace refine
} // namespace pcl_ppss
