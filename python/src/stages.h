// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file stages.h
 * \brief The Python module's functions: each a thin shell over one PCL stage of pcl_ppss (MLSSmoothing,
 * PPSSBaseSampler, PPSSRefiner, PPSSCodec), run without the GIL.
 */
#pragma once

#include "arrays.h"

#include <pcl_ppss/codec/stream_codec.h>

#include <pybind11/pybind11.h>

#include <optional>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace python {

/** \brief While alive, PCL's console prints nothing (the error becomes the exception's message). */
class QuietConsole
{
public:
  QuietConsole ();
  ~QuietConsole ();
  QuietConsole (const QuietConsole&) = delete;
  QuietConsole& operator= (const QuietConsole&) = delete;

private:
  int saved_;
};

/** \brief MLSSmoothing: every point projected onto the cloud's MLS surface. */
py::dict smooth (const PointArray& points, double width, int order, long long threads, py::object progress);

/** \brief PPSSBaseSampler: the indices of the base set, in the order they were chosen. */
py::array_t<std::int64_t> sampleBase (const PointArray& points, double width, double max_normal_deviation,
                                      std::uint64_t seed, long long threads, py::object progress);

/** \brief Options of refine() besides the clouds. */
struct RefineOptions
{
  int levels = 3;
  double rho = 0.0, width = 0.0, reference_width = 0.0;
  std::vector<double> gains;
  double target_spacing = 0.0; ///< > 0: adaptive levels down to this spacing
  std::optional<std::array<double, 3>> view_point;
  double view_angle = 0.002;
  long long threads = 0;
};

/** \brief PPSSRefiner: levels on \a base, displaced towards \a reference's MLS surface when given. */
py::dict refine (const PointArray& base, const std::optional<PointArray>& reference, const RefineOptions& options,
                 py::object progress);

/** \brief Options of encode() besides the points. */
struct EncodeOptions
{
  double error = 1e-4;
  int levels = -1;
  int luma_error = 3, chroma_error = 8;
  bool color_given = false; ///< luma_error and chroma_error given; else chosen per cloud within color_loss
  double color_loss = codec::default_color_loss;
  double intensity_error = 0.0;
  long long threads = 0;
  std::string reference_surface = "mls"; ///< "mls" or "points" (codec::ReferenceSurface)
  std::string bound = "surface";         ///< "surface" or "points" (codec::ErrorBound; "points": format 7)
  double point_step = 0.0;               ///< bound "points": the grid step, absolute (0: 2 e D)
  double surface_error = 0.0;            ///< bound "points": the surface levels' own bound (0: derived)
  bool keep_duplicates = false;          ///< bound "points": one decoded point per input point
};

/** \brief PPSSCodec::encode: the stream as bytes (with colour, intensity or neither). */
py::bytes encode (const PointArray& points, const std::optional<py::array>& colors,
                  const std::optional<py::array>& intensity, const EncodeOptions& options, py::object progress);

/** \brief PPSSCodec::decode: levels 0..max_level as arrays, with the stream's attribute unless
 * \a geometry_only; a format-7 stream decoded whole gives its points unless \a surface. */
py::dict decode (const py::bytes& data, int max_level, const std::vector<double>& gains, bool geometry_only,
                 bool surface, long long threads, py::object progress);

/** \brief codec::describeStream: the header and per-level sizes, without decoding. */
py::dict streamInfo (const py::bytes& data);

} // namespace python
} // namespace pcl_ppss
