// SPDX-License-Identifier: BSD-3-Clause
#include "stages.h"

#include "checks.h"
#include "progress.h"

#include <pcl_ppss/mls_smoothing.h>
#include <pcl_ppss/ppss_base_sampler.h>
#include <pcl_ppss/ppss_refiner.h>
#include <pcl_ppss/refine/target_spacing.h>

#include <pcl/console/print.h>

#include <stdexcept>
#include <string>

namespace pcl_ppss {
namespace python {

QuietConsole::QuietConsole () : saved_ (static_cast<int> (pcl::console::getVerbosityLevel ()))
{
  pcl::console::setVerbosityLevel (pcl::console::L_ALWAYS);
}

QuietConsole::~QuietConsole ()
{
  pcl::console::setVerbosityLevel (static_cast<pcl::console::VERBOSITY_LEVEL> (saved_));
}

namespace {

/** Raises the progress callable's exception, then "cancelled", then InputError(\a name, \a error)
 * when \a ok is false. */
void
finish (bool ok, const std::string& error, PythonProgress& progress, const char* name)
{
  progress.rethrow ();
  if (progress.cancelled ())
    throw std::runtime_error ("cancelled by the progress callback");
  if (!ok)
    throw InputError (name, error.empty () ? std::string ("failed") : error);
}

} // namespace

py::dict
smooth (const PointArray& points, double width, int order, long long threads, py::object progress)
{
  checkFiniteAtLeast ("width", width, 0.0, "0: twice the mean spacing");
  if (order < 1 || order > 4)
    throw py::value_error ("order: expected a polynomial order in [1, 4], got " + std::to_string (order));
  checkThreads (threads);
  const auto cloud = toCloud (points, "points");
  PythonProgress report (std::move (progress));
  MLSSmoothing<pcl::PointXYZ, pcl::PointNormal> smoother;
  pcl::PointCloud<pcl::PointNormal> out;
  smoother.setInputCloud (cloud);
  smoother.setGaussianWidth (width);
  smoother.setPolynomialOrder (order);
  smoother.setNumberOfThreads (threads);
  smoother.setProgressCallback (report.callback ());
  {
    py::gil_scoped_release release;
    const QuietConsole quiet;
    smoother.process (out);
  }
  finish (smoother.getErrorMessage ().empty (), smoother.getErrorMessage (), report, "points");
  const auto rows = static_cast<py::ssize_t> (out.size ());
  py::array_t<float> positions ({rows, py::ssize_t{3}}), normals ({rows, py::ssize_t{3}}), curvature (rows);
  py::array_t<std::int64_t> indices (rows);
  auto p = positions.mutable_unchecked<2> ();
  auto n = normals.mutable_unchecked<2> ();
  for (py::ssize_t k = 0; k < rows; ++k)
  {
    const auto& q = out[static_cast<std::size_t> (k)];
    p (k, 0) = q.x, p (k, 1) = q.y, p (k, 2) = q.z;
    n (k, 0) = q.normal_x, n (k, 1) = q.normal_y, n (k, 2) = q.normal_z;
    curvature.mutable_at (k) = q.curvature;
    indices.mutable_at (k) = smoother.getCorrespondingIndices ()[static_cast<std::size_t> (k)];
  }
  py::dict result;
  result["points"] = positions;
  result["normals"] = normals;
  result["curvature"] = curvature;
  result["indices"] = indices;
  result["width"] = smoother.getUsedGaussianWidth ();
  return result;
}

py::array_t<std::int64_t>
sampleBase (const PointArray& points, double width, double max_normal_deviation, std::uint64_t seed, long long threads,
            py::object progress)
{
  checkFiniteAtLeast ("width", width, 0.0, "0: twice the mean spacing");
  if (!(max_normal_deviation >= 0.0 && max_normal_deviation <= 1.0))
    throw py::value_error ("max_normal_deviation: expected a value in [0, 1], got " +
                           std::to_string (max_normal_deviation));
  checkThreads (threads);
  const auto cloud = toCloud (points, "points");
  PythonProgress report (std::move (progress));
  PPSSBaseSampler<pcl::PointXYZ> sampler;
  sampler.setInputCloud (cloud);
  sampler.setGaussianWidth (width);
  sampler.setMaxNormalDeviation (max_normal_deviation);
  sampler.setSeed (seed);
  sampler.setNumberOfThreads (threads);
  sampler.setProgressCallback (report.callback ());
  pcl::Indices kept;
  {
    py::gil_scoped_release release;
    const QuietConsole quiet;
    sampler.filter (kept);
  }
  finish (sampler.getErrorMessage ().empty (), sampler.getErrorMessage (), report, "points");
  const auto& order = sampler.getSelectionOrder ();
  py::array_t<std::int64_t> indices (static_cast<py::ssize_t> (order.size ()));
  for (std::size_t k = 0; k < order.size (); ++k)
    indices.mutable_at (static_cast<py::ssize_t> (k)) = order[k];
  return indices;
}

py::dict
refine (const PointArray& base, const std::optional<PointArray>& reference, const RefineOptions& options,
        py::object progress)
{
  checkRefineOptions (options);
  const auto base_cloud = toCloud (base, "base");
  checkRefineMemory (*base_cloud, options);
  PythonProgress report (std::move (progress));
  PPSSRefiner<pcl::PointXYZ, pcl::PointNormal> refiner;
  refiner.setInputCloud (base_cloud);
  if (reference)
    refiner.setReferenceCloud (toCloud (*reference, "reference"));
  refiner.setNumberOfLevels (options.levels);
  refiner.setSamplingInterval (options.rho);
  refiner.setGaussianWidth (options.width);
  refiner.setReferenceGaussianWidth (options.reference_width);
  refiner.setLevelGains (options.gains);
  refiner.setNumberOfThreads (options.threads);
  refiner.setProgressCallback (report.callback ());
  if (options.view_point)
  {
    const auto& e = *options.view_point;
    refiner.setTargetSpacing (
      refine::viewDistanceSpacing (Eigen::Vector3d (e[0], e[1], e[2]), options.view_angle, options.target_spacing));
  }
  else if (options.target_spacing > 0.0)
  {
    const double spacing = options.target_spacing;
    refiner.setTargetSpacing ([spacing] (const refine::SpacingQuery&) { return spacing; });
  }
  pcl::PointCloud<pcl::PointNormal> out;
  {
    py::gil_scoped_release release;
    const QuietConsole quiet;
    refiner.process (out);
  }
  finish (refiner.getErrorMessage ().empty (), refiner.getErrorMessage (), report, "base");
  py::dict result = hierarchyArrays (refiner.getHierarchy (), out.size ());
  result["width"] = refiner.getUsedGaussianWidth ();
  return result;
}

} // namespace python
} // namespace pcl_ppss
