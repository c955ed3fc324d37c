// SPDX-License-Identifier: BSD-3-Clause
#include "checks.h"

#include <pcl_ppss/common/limits.h>
#include <pcl_ppss/common/thread_count.h>
#include <pcl_ppss/point_spacing.h>

#include <pybind11/pybind11.h>

#include <cmath>
#include <sstream>

namespace pcl_ppss {
namespace python {

namespace py = pybind11;

namespace {

std::string
text (double value)
{
  std::ostringstream out;
  out << value;
  return out.str ();
}

} // namespace

void
raiseIfError (const std::string& error)
{
  if (!error.empty ())
    throw py::value_error (error);
}

void
checkThreads (long long threads)
{
  raiseIfError (threadsError ("threads", threads));
}

void
checkFiniteAtLeast (const char* name, double value, double min_value, const char* meaning)
{
  if (!(std::isfinite (value) && value >= min_value))
    throw py::value_error (std::string (name) + ": expected a finite value >= " + text (min_value) + " (" + meaning +
                           "), got " + text (value));
}

void
checkRefineOptions (const RefineOptions& o)
{
  raiseIfError (levelsError ("levels", o.levels, 0, max_refine_levels));
  checkFiniteAtLeast ("rho", o.rho, 0.0, "0: a quarter of the width");
  checkFiniteAtLeast ("width", o.width, 0.0, "0: twice the base set's spacing");
  checkFiniteAtLeast ("reference_width", o.reference_width, 0.0, "0: derived from the reference");
  checkFiniteAtLeast ("target_spacing", o.target_spacing, 0.0, "0: uniform levels");
  raiseIfError (gainsError ("gains", o.gains));
  if (o.view_point)
    for (const double c : *o.view_point)
      if (!std::isfinite (c))
        throw py::value_error ("view_point: expected three finite coordinates, got " + text (c));
  if (!(o.view_angle >= 1e-9 && o.view_angle <= 1.0))
    throw py::value_error ("view_angle: expected an angle in [1e-09, 1] radians, got " + text (o.view_angle));
  checkThreads (o.threads);
}

void
checkRefineMemory (const pcl::PointCloud<pcl::PointXYZ>& base, const RefineOptions& o)
{
  const double n = static_cast<double> (base.size ());
  const double density = o.rho > 0.0 ? refineDensityScale (estimatePointSpacing (base), o.width, o.rho) : 1.0;
  raiseIfError (memoryError ({"levels", o.rho > 0.0 ? "rho" : "", o.rho}, o.levels,
                             [&] (int l) { return refinedPoints (n, l, density); }));
}

void
checkEncodeLimits (const EncodeOptions& o)
{
  if (!(o.error >= min_error_bound && o.error <= max_error_bound))
    throw py::value_error ("error: expected a bound in [" + text (min_error_bound) + ", " + text (max_error_bound) +
                           "] (a fraction of the diagonal), got " + text (o.error));
  raiseIfError (levelsError ("levels", o.levels, -1, max_encode_levels));
  for (const int bound : {o.luma_error, o.chroma_error})
    if (bound < 0 || bound > 127)
      throw py::value_error ("color_error: expected (luma, chroma), whole numbers of 8-bit levels in 0..127, got " +
                             std::to_string (bound));
  if (!(o.color_loss >= 0.0 && o.color_loss <= 20.0))
    throw py::value_error ("color_loss: expected a loss in [0, 20] dB, got " + text (o.color_loss));
  if (!(o.intensity_error == 0.0 || (o.intensity_error >= 1e-12 && o.intensity_error <= 1e20)))
    throw py::value_error ("intensity_error: expected 0 (1/1000 of the range) or a bound in [1e-12, 1e+20], got " +
                           text (o.intensity_error));
  checkThreads (o.threads);
}

void
checkColorValues (const float* values, std::size_t count)
{
  for (std::size_t i = 0; i < count; ++i)
  {
    const float v = values[i];
    if (!(v >= 0.0f && v <= 255.0f && std::floor (v) == v))
      throw py::value_error ("colors: expected whole numbers in 0..255 (an integer array, or floats with integral "
                             "values), got " +
                             text (v) + " at row " + std::to_string (i / 3));
  }
}

void
checkIntensityValues (const float* values, std::size_t count)
{
  for (std::size_t i = 0; i < count; ++i)
    if (!std::isfinite (values[i]))
      throw py::value_error ("intensity: expected finite values, got " + text (values[i]) + " at row " +
                             std::to_string (i));
}

} // namespace python
} // namespace pcl_ppss
