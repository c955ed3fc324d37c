// SPDX-License-Identifier: BSD-3-Clause
#include "view_common.h"

#include "attribute_fields.h"

#include <pcl_ppss/ppss_codec.h>

#include "tool_common.h"

#include <pcl/common/io.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <limits>
#include <sstream>

namespace pcl_ppss {
namespace tools {

namespace {

using io::findField;

/** \brief The colour field of \a cloud: rgb, else rgba, else null. */
const pcl::PCLPointField*
findColorField (const pcl::PCLPointCloud2& cloud)
{
  const pcl::PCLPointField* field = findField (cloud, "rgb");
  return field ? field : findField (cloud, "rgba");
}

std::uint32_t
packRgb (double r, double g, double b)
{
  const auto channel = [] (double c) {
    return static_cast<std::uint32_t> (std::lround (std::clamp (c, 0.0, 1.0) * 255.0));
  };
  return (channel (r) << 16) | (channel (g) << 8) | channel (b);
}

} // namespace

bool
parseColorMode (const std::string& text, ColorMode& mode)
{
  static const std::pair<const char*, ColorMode> names[] = {{"level", ColorMode::Level},
                                                            {"displacement", ColorMode::Displacement},
                                                            {"curvature", ColorMode::Curvature},
                                                            {"normal", ColorMode::Normal},
                                                            {"rgb", ColorMode::Rgb},
                                                            {"height", ColorMode::Height}};
  for (const auto& entry : names)
    if (text == entry.first)
    {
      mode = entry.second;
      return true;
    }
  return false;
}

const char*
toString (ColorMode mode)
{
  switch (mode)
  {
  case ColorMode::Level:
    return "level";
  case ColorMode::Displacement:
    return "displacement";
  case ColorMode::Curvature:
    return "curvature";
  case ColorMode::Normal:
    return "normal";
  case ColorMode::Rgb:
    return "rgb";
  case ColorMode::Height:
    return "height";
  default:
    return "auto";
  }
}

bool
isScalarMode (ColorMode mode)
{
  return mode == ColorMode::Level || mode == ColorMode::Displacement || mode == ColorMode::Curvature ||
         mode == ColorMode::Height;
}

pcl::PCLPointCloud2::Ptr
loadForView (const std::string& path, const ViewLoadOptions& options)
{
  // STREAM.ppss@k: level k of a stream (several levels of one stream side by side, as Fig. 7).
  std::string file = path;
  int level = options.level;
  const auto at = path.rfind ('@');
  if (at != std::string::npos && extensionOf (path.substr (0, at)) == ".ppss")
  {
    file = path.substr (0, at);
    const std::string digits = path.substr (at + 1);
    char* end = nullptr;
    const long parsed = std::strtol (digits.c_str (), &end, 10);
    if (digits.empty () || digits.find_first_not_of ("0123456789") != std::string::npos || *end != '\0' ||
        parsed > maxStreamLevel ())
    {
      pcl::console::print_error ("%s: expected STREAM.ppss@LEVEL with a level 0..%d.\n", path.c_str (),
                                 maxStreamLevel ());
      return nullptr;
    }
    level = static_cast<int> (parsed);
  }
  const std::string ext = extensionOf (file);
  if (ext == ".ppss")
  {
    PPSSCodec<pcl::PointXYZ> codec;
    codec.setKeepAttributes (true); // a colour stream's rgb, for -color rgb
    pcl::PointCloud<pcl::PointNormal> decoded;
    if (!decodeStreamFile (file, codec, decoded, level))
      return nullptr;
    if (codec.getStatistics ().truncated)
      pcl::console::print_warn ("%s is cut short: showing its %zu complete levels.\n", file.c_str (),
                                codec.getStatistics ().levels.size ());
    auto cloud = pcl::make_shared<pcl::PCLPointCloud2> (levelCloud (codec.getHierarchy (), decoded.size ()));
    appendDecodedAttributes (*cloud, codec.getDecodedAttributes ());
    return cloud;
  }
  // The guarded reader: a .pcd or .ply whose header holds its promises, with x, y, z, not empty.
  auto cloud = pcl::make_shared<pcl::PCLPointCloud2> ();
  std::string error;
  return printedIfFailed (io::readCloudFile (path, *cloud, error), error) ? cloud : nullptr;
}

bool
hasField (const pcl::PCLPointCloud2& cloud, const std::string& name)
{
  return findField (cloud, name) != nullptr;
}

bool
supportsMode (const pcl::PCLPointCloud2& cloud, ColorMode mode)
{
  switch (mode)
  {
  case ColorMode::Level:
    return hasField (cloud, "level");
  case ColorMode::Displacement:
    return hasField (cloud, "displacement");
  case ColorMode::Curvature:
    return hasField (cloud, "curvature");
  case ColorMode::Normal:
    return hasField (cloud, "normal_x") && hasField (cloud, "normal_y") && hasField (cloud, "normal_z");
  case ColorMode::Rgb:
    return findColorField (cloud) != nullptr;
  default:
    return true;
  }
}

ColorMode
resolveAutomaticMode (const std::vector<pcl::PCLPointCloud2::ConstPtr>& clouds)
{
  for (const ColorMode mode : {ColorMode::Level, ColorMode::Rgb})
    if (std::all_of (clouds.begin (), clouds.end (), [mode] (const auto& c) { return supportsMode (*c, mode); }))
      return mode;
  return ColorMode::Height;
}

std::size_t
makeViewCloud (const pcl::PCLPointCloud2& input, ColorMode mode, pcl::PCLPointCloud2& view)
{
  const bool scalar = isScalarMode (mode);
  view = pcl::PCLPointCloud2 ();
  view.header = input.header;
  for (const char* name : {"x", "y", "z", scalar ? view_value_field : "rgb"})
  {
    pcl::PCLPointField field;
    field.name = name;
    field.offset = static_cast<std::uint32_t> (4 * view.fields.size ());
    field.datatype = pcl::PCLPointField::FLOAT32;
    field.count = 1;
    view.fields.push_back (field);
  }
  view.point_step = 16;
  view.height = 1;
  view.is_dense = true;
  view.is_bigendian = false;

  const pcl::PCLPointField* xyz[3] = {findField (input, "x"), findField (input, "y"), findField (input, "z")};
  const pcl::PCLPointField* value = nullptr;
  const pcl::PCLPointField* normal[3] = {nullptr, nullptr, nullptr};
  const pcl::PCLPointField* color = mode == ColorMode::Rgb ? findColorField (input) : nullptr;
  if (mode == ColorMode::Level || mode == ColorMode::Displacement || mode == ColorMode::Curvature)
    value = findField (input, toString (mode));
  else if (mode == ColorMode::Height)
    value = xyz[2];
  else if (mode == ColorMode::Normal)
    for (int k = 0; k < 3; ++k)
      normal[k] = findField (input, std::string ("normal_") + "xyz"[k]);

  const std::size_t count = static_cast<std::size_t> (input.width) * input.height;
  view.data.resize (count * view.point_step);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < count; ++i)
  {
    float out[4];
    for (int k = 0; k < 3; ++k)
      out[k] = static_cast<float> (fieldValue (input, *xyz[k], i));
    if (!std::isfinite (out[0]) || !std::isfinite (out[1]) || !std::isfinite (out[2]))
      continue;
    if (value)
    {
      const double v = fieldValue (input, *value, i);
      out[3] = static_cast<float> (mode == ColorMode::Displacement ? std::abs (v) : v);
    }
    else
    {
      std::uint32_t rgb = packRgb (0.5, 0.5, 0.5);
      if (color && color->datatype != pcl::PCLPointField::FLOAT64 && pcl::getFieldSize (color->datatype) == 4)
        std::memcpy (&rgb, input.data.data () + i * input.point_step + color->offset, 4);
      else if (normal[0])
      {
        const Eigen::Vector3d n (fieldValue (input, *normal[0], i), fieldValue (input, *normal[1], i),
                                 fieldValue (input, *normal[2], i));
        const double length = n.norm ();
        if (std::isfinite (length) && length > 0.0)
        {
          // Normal map: each unit component in [-1, 1] to a channel in [0, 1].
          const Eigen::Vector3d c = 0.5 * (n / length + Eigen::Vector3d::Ones ());
          rgb = packRgb (c.x (), c.y (), c.z ());
        }
      }
      rgb &= 0x00ffffffu;
      std::memcpy (&out[3], &rgb, 4);
    }
    std::memcpy (view.data.data () + kept * view.point_step, out, sizeof (out));
    ++kept;
  }
  view.data.resize (kept * view.point_step);
  view.width = static_cast<std::uint32_t> (kept);
  view.row_step = view.width * view.point_step;
  return count - kept;
}

void
extendValueRange (const pcl::PCLPointCloud2& view, double& lo, double& hi)
{
  const pcl::PCLPointField* field = findField (view, view_value_field);
  if (!field)
    return;
  for (std::size_t i = 0; i < view.width; ++i)
  {
    const double v = fieldValue (view, *field, i);
    if (std::isfinite (v))
    {
      lo = std::min (lo, v);
      hi = std::max (hi, v);
    }
  }
}

void
extendBounds (const pcl::PCLPointCloud2& view, Eigen::Vector3d& lo, Eigen::Vector3d& hi)
{
  for (std::size_t i = 0; i < view.width; ++i)
  {
    float p[3];
    std::memcpy (p, view.data.data () + i * view.point_step, sizeof (p));
    const Eigen::Vector3d q (p[0], p[1], p[2]);
    lo = lo.cwiseMin (q);
    hi = hi.cwiseMax (q);
  }
}

namespace {

/** \brief Split \a text at \a separator into numbers; false on anything that is not a finite number. */
bool
splitNumbers (const std::string& text, char separator, std::vector<double>& numbers)
{
  numbers.clear ();
  std::stringstream in (text);
  std::string item;
  while (std::getline (in, item, separator))
  {
    char* end = nullptr;
    const double v = std::strtod (item.c_str (), &end);
    if (item.empty () || *end != '\0' || !std::isfinite (v))
      return false;
    numbers.push_back (v);
  }
  return !numbers.empty () && text.back () != separator;
}

} // namespace

bool
parseCamera (const std::string& text, ViewCamera& camera)
{
  std::vector<double> numbers;
  if (text.find ('/') == std::string::npos)
  {
    if (!splitNumbers (text, ',', numbers) || numbers.size () < 2 || numbers.size () > 3 ||
        (numbers.size () == 3 && !(numbers[2] > 0.0)))
    {
      pcl::console::print_error ("-camera %s: expected az,el[,zoom] in degrees (zoom > 0) or PCL's "
                                 "near,far/fx,fy,fz/px,py,pz/ux,uy,uz[/fovy].\n",
                                 text.c_str ());
      return false;
    }
    camera.orbit = true;
    camera.azimuth = numbers[0];
    camera.elevation = numbers[1];
    camera.zoom = numbers.size () == 3 ? numbers[2] : 1.0;
    return true;
  }
  std::vector<std::string> parts;
  std::stringstream in (text);
  for (std::string part; std::getline (in, part, '/');)
    parts.push_back (part);
  const std::size_t sizes[] = {2, 3, 3, 3, 1};
  bool ok = parts.size () >= 4;
  std::vector<std::vector<double>> values;
  for (std::size_t p = 0; ok && p < std::min<std::size_t> (parts.size (), 5); ++p)
  {
    ok = splitNumbers (parts[p], ',', numbers) && numbers.size () == sizes[p];
    values.push_back (numbers);
  }
  if (ok)
  {
    camera.orbit = false;
    camera.clip[0] = values[0][0];
    camera.clip[1] = values[0][1];
    camera.focal = Eigen::Vector3d (values[1][0], values[1][1], values[1][2]);
    camera.position = Eigen::Vector3d (values[2][0], values[2][1], values[2][2]);
    camera.view_up = Eigen::Vector3d (values[3][0], values[3][1], values[3][2]);
    if (values.size () > 4)
      camera.fovy_degrees = values[4][0] * 180.0 / M_PI;
    ok = camera.clip[0] > 0.0 && camera.clip[1] > camera.clip[0] && (camera.position - camera.focal).norm () > 0.0 &&
         camera.view_up.norm () > 0.0 && camera.fovy_degrees > 0.0 && camera.fovy_degrees < 180.0;
  }
  if (!ok)
    pcl::console::print_error ("-camera %s: expected PCL's camera string near,far/fx,fy,fz/px,py,pz/ux,uy,uz[/fovy] "
                               "(0 < near < far, fovy in radians) or az,el[,zoom].\n",
                               text.c_str ());
  return ok;
}

void
placeOrbitCamera (const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double aspect, ViewCamera& camera)
{
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  double radius = 0.5 * (hi - lo).norm ();
  if (!(radius > 0.0))
    radius = 1.0;
  // Fit the bounding sphere into the narrower of the two view angles, with a small margin.
  const double half_vertical = 0.5 * camera.fovy_degrees * M_PI / 180.0;
  const double half_horizontal = std::atan (std::tan (half_vertical) * std::max (aspect, 1e-3));
  const double distance = 1.05 * radius / std::sin (std::min (half_vertical, half_horizontal)) / camera.zoom;
  const double az = camera.azimuth * M_PI / 180.0, el = camera.elevation * M_PI / 180.0;
  // Direction from the centre to the eye; view-up is its derivative in elevation (never parallel).
  const Eigen::Vector3d eye (std::cos (el) * std::sin (az), std::sin (el), std::cos (el) * std::cos (az));
  camera.focal = centre;
  camera.position = centre + distance * eye;
  camera.view_up = Eigen::Vector3d (-std::sin (el) * std::sin (az), std::cos (el), -std::sin (el) * std::cos (az));
  camera.clip[0] = std::max (distance - 2.0 * radius, 1e-3 * distance);
  camera.clip[1] = distance + 2.0 * radius;
}

bool
parseStringOption (int argc, char** argv, const char* flag, std::string& value)
{
  const int at = pcl::console::find_argument (argc, argv, flag);
  if (at < 0)
    return true;
  if (at + 1 >= argc)
  {
    pcl::console::print_error ("%s needs a value.\n", flag);
    return false;
  }
  value = argv[at + 1];
  return true;
}

bool
parseSize (const std::string& text, int& width, int& height)
{
  const auto x = text.find_first_of ("xX");
  if (x == std::string::npos)
    return false;
  const std::string w = text.substr (0, x), h = text.substr (x + 1);
  char* end_w = nullptr;
  char* end_h = nullptr;
  const long wv = std::strtol (w.c_str (), &end_w, 10), hv = std::strtol (h.c_str (), &end_h, 10);
  if (w.empty () || h.empty () || *end_w != '\0' || *end_h != '\0' || wv < 16 || hv < 16 || wv > 16384 || hv > 16384)
    return false;
  width = static_cast<int> (wv);
  height = static_cast<int> (hv);
  return true;
}

} // namespace tools
} // namespace pcl_ppss
