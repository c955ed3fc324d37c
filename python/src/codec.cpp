// SPDX-License-Identifier: BSD-3-Clause
// encode, decode and stream_info of the Python module: PPSSCodec and codec::describeStream.
#include "checks.h"
#include "progress.h"
#include "stages.h"

#include <pcl_ppss/common/limits.h>
#include <pcl_ppss/io/point_attributes.h>
#include <pcl_ppss/ppss_codec.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace pcl_ppss {
namespace python {

namespace {

template <typename PointT>
py::bytes
encodeCloud (const pcl::PointCloud<PointT>& cloud, const EncodeOptions& options, py::object progress)
{
  PythonProgress report (std::move (progress));
  PPSSCodec<PointT> codec;
  codec.setErrorBound (options.error);
  codec.setNumberOfLevels (options.levels);
  if (options.color_given)
    codec.setColorError (options.luma_error, options.chroma_error);
  else
    codec.setColorLoss (options.color_loss);
  codec.setIntensityError (options.intensity_error);
  codec.setNumberOfThreads (options.threads);
  codec.setReferenceSurface (options.reference_surface == "points" ? codec::ReferenceSurface::Points
                                                                   : codec::ReferenceSurface::Mls);
  codec.setErrorTarget (options.bound == "points" ? codec::ErrorBound::Points : codec::ErrorBound::Surface);
  codec.setPointStep (options.point_step);
  codec.setSurfaceErrorBound (options.surface_error);
  codec.setKeepDuplicates (options.keep_duplicates);
  codec.setProgressCallback (report.callback ());
  std::vector<std::uint8_t> stream;
  bool ok;
  {
    py::gil_scoped_release release;
    const QuietConsole quiet;
    ok = codec.encode (cloud, stream);
  }
  report.rethrow ();
  if (report.cancelled ())
    throw std::runtime_error ("cancelled by the progress callback");
  if (!ok)
    throw InputError ("points", codec.getErrorMessage ());
  return py::bytes (reinterpret_cast<const char*> (stream.data ()), stream.size ());
}

std::string
numberText (double value)
{
  std::ostringstream text;
  text << value;
  return text.str ();
}

/** ValueError unless \a o holds what ppss_encode accepts for -reference_surface, -bound, -point_step
 * and -surface_error (0 standing for an option not given). */
void
checkEncodeOptions (const EncodeOptions& o)
{
  checkEncodeLimits (o);
  if (o.reference_surface != "mls" && o.reference_surface != "points")
    throw py::value_error ("reference_surface: expected \"mls\" or \"points\", got \"" + o.reference_surface + "\"");
  if (o.bound != "surface" && o.bound != "points")
    throw py::value_error ("bound: expected \"surface\" or \"points\", got \"" + o.bound + "\"");
  if (!std::isfinite (o.point_step) || o.point_step < 0.0)
    throw py::value_error ("point_step: expected a finite step >= 0 (0: 2 x error x the diagonal), got " +
                           numberText (o.point_step));
  if (!(o.surface_error >= 0.0 && o.surface_error <= 0.5))
    throw py::value_error ("surface_error: expected a bound in [0, 0.5] (0: the larger of error and " +
                           numberText (codec::default_points_surface_error_bound) + "), got " +
                           numberText (o.surface_error));
}

/** The points chunk's statistics (format 7; zeros when it was not read) into \a out. */
void
addPointsStatistics (const codec::CodecStatistics& s, py::dict& out)
{
  out["points_bytes"] = s.points_bytes;
  out["points_cells"] = s.points_cells;
  out["points_count"] = s.points_count;
  out["points_coding"] = s.points_bytes == 0 ? "none" : (s.points_image ? "image" : "octree");
  out["off_surface_points"] = s.off_surface_points;
  out["point_step"] = s.point_step;
}

} // namespace

py::bytes
encode (const PointArray& points, const std::optional<py::array>& colors, const std::optional<py::array>& intensity,
        const EncodeOptions& options, py::object progress)
{
  checkEncodeOptions (options);
  const auto cloud = toOrganizedCloud (points, "points");
  if (colors && intensity)
    throw py::value_error ("a stream holds one attribute: give colors or intensity, not both");
  // An organized frame's attributes may come as images too: (H, W, 3) colours, (H, W) intensities.
  const auto rowsOf = [&cloud] (py::array values, py::ssize_t image_ndim, std::vector<py::ssize_t> shape) {
    return cloud->height > 1 && values.ndim () == image_ndim ? values.reshape (shape) : values;
  };
  if (colors)
    return encodeCloud (
      io::withAttributes<pcl::PointXYZRGBA> (*cloud, colorRows (rowsOf (*colors, 3, {-1, 3}), cloud->size ())), options,
      std::move (progress));
  if (intensity)
    return encodeCloud (
      io::withAttributes<pcl::PointXYZI> (*cloud, intensityRows (rowsOf (*intensity, 2, {-1}), cloud->size ())),
      options, std::move (progress));
  return encodeCloud (*cloud, options, std::move (progress));
}

py::dict
decode (const py::bytes& data, int max_level, const std::vector<double>& gains, bool geometry_only, bool surface,
        long long threads, py::object progress)
{
  raiseIfError (levelsError ("max_level", max_level, -1, max_encode_levels));
  raiseIfError (gainsError ("gains", gains));
  checkThreads (threads);
  const std::string_view bytes = data; // the bytes object's own buffer (kept alive by the caller)
  PythonProgress report (std::move (progress));
  PPSSCodec<pcl::PointXYZ> codec;
  codec.setLevelGains (gains);
  codec.setKeepAttributes (!geometry_only);
  codec.setDecodePoints (!surface);
  codec.setNumberOfThreads (threads);
  codec.setProgressCallback (report.callback ());
  pcl::PointCloud<pcl::PointXYZ> cloud;
  bool ok;
  {
    py::gil_scoped_release release;
    const QuietConsole quiet;
    ok = codec.decode (reinterpret_cast<const std::uint8_t*> (bytes.data ()), bytes.size (), cloud, max_level);
  }
  report.rethrow ();
  if (report.cancelled ())
    throw std::runtime_error ("cancelled by the progress callback");
  if (!ok)
    throw InputError ("data", codec.getErrorMessage ());
  const auto& s = codec.getStatistics ();
  const auto& points = codec.getDecodedPoints ();
  py::dict result;
  if (points.present)
  {
    result = pointsArrays (points, s.levels_in_stream + 1);
    codec::DecodedAttributes rows;
    rows.kind = codec.getDecodedAttributes ().kind;
    rows.values = points.attributes;
    if (rows.values.size () == points.positions.size ())
      addAttributeArrays (rows, result);
  }
  else
  {
    result = hierarchyArrays (codec.getHierarchy (), cloud.size ());
    addAttributeArrays (codec.getDecodedAttributes (), result);
  }
  result["levels_decoded"] = s.levels.size ();
  result["levels_in_stream"] = s.levels_in_stream;
  result["truncated"] = s.truncated;
  result["points_layer"] = points.present;
  addPointsStatistics (s, result);
  return result;
}

py::dict
streamInfo (const py::bytes& data)
{
  const std::string_view bytes = data;
  codec::StreamHeader header;
  codec::CodecStatistics s;
  std::string error;
  if (!codec::describeStream (reinterpret_cast<const std::uint8_t*> (bytes.data ()), bytes.size (), header, s, error))
    throw InputError ("data", error);
  py::list levels;
  for (const auto& l : s.levels)
  {
    py::dict level;
    level["points"] = l.points;
    level["bytes"] = l.bytes;
    level["attribute_bytes"] = l.attribute_bytes;
    level["rho"] = l.rho;
    level["h"] = l.h;
    levels.append (level);
  }
  const auto kind = static_cast<codec::AttributeKind> (header.attributeFlags ());
  py::dict info;
  info["version"] = header.version;
  info["input_points"] = header.input_points;
  info["bytes"] = bytes.size ();
  info["diagonal"] = header.diagonal ();
  info["error_bound"] = header.error_bound;
  info["base_points"] = s.base_points;
  info["base_bytes"] = s.base_bytes;
  info["attribute"] = kind == codec::AttributeKind::Color       ? "color"
                      : kind == codec::AttributeKind::Intensity ? "intensity"
                                                                : "none";
  info["attribute_bytes"] = s.attribute_bytes;
  info["levels"] = levels;
  info["levels_in_stream"] = s.levels_in_stream;
  info["truncated"] = s.truncated;
  info["output_points"] = s.output_points;
  info["bound"] = header.hasPointsLayer () ? "points" : "surface";
  addPointsStatistics (s, info);
  return info;
}

} // namespace python
} // namespace pcl_ppss
