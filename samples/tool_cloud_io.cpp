// SPDX-License-Identifier: BSD-3-Clause
// The tools' guarded cloud loading (tool_common.h): PCD headers checked before PCL reads them, xyz of any
// coordinate type, non-finite points dropped, coordinates within max_coordinate.
#include "tool_common.h"

#include <pcl/common/common.h>
#include <pcl/common/point_tests.h>
#include <pcl/conversions.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <exception>
#include <fstream>
#include <limits>
#include <sstream>

namespace pcl_ppss {
namespace tools {

bool
hasPcdDataLine (const std::string& path)
{
  std::ifstream in (path, std::ios::binary);
  std::string line;
  for (int lines = 0; lines < 64 && std::getline (in, line); ++lines)
  {
    if (line.compare (0, 5, "DATA ") != 0)
      continue;
    const std::string kind = line.substr (5, line.find_first_of (" \r\t", 5) - 5);
    return kind == "ascii" || kind == "binary" || kind == "binary_compressed";
  }
  return false;
}

ScopedQuietConsole::ScopedQuietConsole () : saved_level_ (pcl::console::getVerbosityLevel ())
{
  if (saved_level_ < pcl::console::L_DEBUG)
    pcl::console::setVerbosityLevel (pcl::console::L_ALWAYS);
}

ScopedQuietConsole::~ScopedQuietConsole ()
{
  pcl::console::setVerbosityLevel (static_cast<pcl::console::VERBOSITY_LEVEL> (saved_level_));
}

std::string
extensionOf (const std::string& path)
{
  const auto slash = path.find_last_of ('/');
  const auto dot = path.find_last_of ('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
    return "";
  std::string ext = path.substr (dot);
  std::transform (ext.begin (), ext.end (), ext.begin (), [] (unsigned char c) { return std::tolower (c); });
  return ext;
}

bool
isCloudExtension (const std::string& path)
{
  const std::string ext = extensionOf (path);
  return ext == ".pcd" || ext == ".ply";
}

/** \brief The first element of field \a field of point \a index, converted to double from any PCL type. */
double
fieldValue (const pcl::PCLPointCloud2& cloud, const pcl::PCLPointField& field, std::size_t index)
{
  const std::uint8_t* at = cloud.data.data () + index * cloud.point_step + field.offset;
  const auto as = [at] (auto zero) {
    decltype (zero) v;
    std::memcpy (&v, at, sizeof (v));
    return static_cast<double> (v);
  };
  switch (field.datatype)
  {
  case pcl::PCLPointField::INT8:
    return as (std::int8_t ());
  case pcl::PCLPointField::UINT8:
    return as (std::uint8_t ());
  case pcl::PCLPointField::INT16:
    return as (std::int16_t ());
  case pcl::PCLPointField::UINT16:
    return as (std::uint16_t ());
  case pcl::PCLPointField::INT32:
    return as (std::int32_t ());
  case pcl::PCLPointField::UINT32:
    return as (std::uint32_t ());
  case pcl::PCLPointField::INT64:
    return as (std::int64_t ());
  case pcl::PCLPointField::UINT64:
    return as (std::uint64_t ());
  case pcl::PCLPointField::FLOAT32:
    return as (float ());
  case pcl::PCLPointField::FLOAT64:
    return as (double ());
  case pcl::PCLPointField::BOOL:
    return as (std::uint8_t ());
  default:
    return std::numeric_limits<double>::quiet_NaN ();
  }
}

namespace {

/** \brief \a blob's x, y, z into \a cloud: PCL's own conversion for float coordinates, else each value
 * converted from its type (PCL's conversion would give zeros for double x y z). False (error printed)
 * on a coordinate beyond the float range. */
bool
coordinatesOf (const std::string& path, const pcl::PCLPointCloud2& blob, pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  const pcl::PCLPointField* xyz[3] = {nullptr, nullptr, nullptr};
  const char* names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k)
  {
    for (const auto& f : blob.fields)
      if (f.name == names[k])
        xyz[k] = &f;
    if (!xyz[k])
    {
      pcl::console::print_error ("%s: the points have no %s coordinate.\n", path.c_str (), names[k]);
      return false;
    }
  }
  if (std::all_of (xyz, xyz + 3,
                   [] (const pcl::PCLPointField* f) { return f->datatype == pcl::PCLPointField::FLOAT32; }))
  {
    pcl::fromPCLPointCloud2 (blob, cloud);
    return true;
  }
  const std::size_t points = static_cast<std::size_t> (blob.width) * blob.height;
  cloud.resize (points);
  const double float_max = std::numeric_limits<float>::max ();
  for (std::size_t i = 0; i < points; ++i)
    for (int k = 0; k < 3; ++k)
    {
      const double v = fieldValue (blob, *xyz[k], i);
      if (std::isfinite (v) && std::abs (v) > float_max)
      {
        pcl::console::print_error ("%s: coordinate %g is beyond the float range the tools compute in; scale the cloud "
                                   "down.\n",
                                   path.c_str (), v);
        return false;
      }
      cloud[i].data[k] = static_cast<float> (v);
    }
  return true;
}

/** \brief False (error printed) when \a cloud's coordinates are too large for float arithmetic:
 * squared distances of points more than about 1.8e19 apart overflow float (FLT_MAX 3.4e38), and the
 * levels displace points by up to max_gain x their spacing, so |coordinates| stay within
 * max_coordinate (1e15: (max_gain 1e3 x 1e15)^2 = 1e36 < FLT_MAX). */
bool
checkCoordinateRange (const std::string& path, const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  float largest = 0.0f;
  for (const auto& p : cloud)
    largest = std::max ({largest, std::abs (p.x), std::abs (p.y), std::abs (p.z)});
  if (largest <= max_coordinate)
    return true;
  pcl::console::print_error ("%s: a coordinate of magnitude %g is beyond the tools' limit %g (squared distances would "
                             "overflow float); scale or shift the cloud nearer the origin.\n",
                             path.c_str (), static_cast<double> (largest), max_coordinate);
  return false;
}

} // namespace

bool
loadCloud (const std::string& path, pcl::PointCloud<pcl::PointXYZ>& cloud, std::size_t& non_finite,
           pcl::PCLPointCloud2* blob_out, std::vector<std::uint32_t>* pixels_out)
{
  non_finite = 0;
  cloud.clear ();
  if (!isCloudExtension (path))
  {
    pcl::console::print_error ("%s: unsupported file type (expected .pcd or .ply).\n", path.c_str ());
    return false;
  }
  if (!checkDeclaredSize (path))
    return false;
  if (extensionOf (path) == ".pcd" && !hasPcdDataLine (path))
  {
    pcl::console::print_error ("%s: not a readable pcd file (no PCD header).\n", path.c_str ());
    return false;
  }
  // PCL's readers print several diagnostics of their own for one bad file: quiet them, and print
  // one message here (they are kept at debug verbosity).
  // Read the raw fields first: converting a file without x, y, z would give silent zeros.
  pcl::PCLPointCloud2 blob;
  int status = -1;
  {
    const ScopedQuietConsole quiet;
    try
    {
      if (extensionOf (path) == ".pcd")
        status = pcl::io::loadPCDFile (path, blob);
      else
        status = pcl::io::loadPLYFile (path, blob);
    }
    catch (const std::exception&)
    {
      status = -1;
    }
  }
  if (status < 0)
  {
    pcl::console::print_error ("%s: not a readable %s file.\n", path.c_str (), extensionOf (path).c_str () + 1);
    return false;
  }
  if (blob.width * blob.height > 0 && !coordinatesOf (path, blob, cloud))
    return false;
  if (blob_out)
    *blob_out = std::move (blob); // cloud holds the coordinates now: blob is not read again here
  const std::size_t before = cloud.size ();
  if (pixels_out)
  {
    pixels_out->clear ();
    for (std::size_t i = 0; i < cloud.size (); ++i)
      if (pcl::isFinite (cloud[i]))
        pixels_out->push_back (static_cast<std::uint32_t> (i));
  }
  cloud.erase (
    std::remove_if (cloud.begin (), cloud.end (), [] (const pcl::PointXYZ& p) { return !pcl::isFinite (p); }),
    cloud.end ());
  non_finite = before - cloud.size ();
  cloud.width = static_cast<std::uint32_t> (cloud.size ());
  cloud.height = 1;
  cloud.is_dense = true;
  if (cloud.empty ())
  {
    if (before == 0)
      pcl::console::print_error ("%s: the cloud is empty (0 points).\n", path.c_str ());
    else
      pcl::console::print_error ("%s: the cloud has no finite points (%zu non-finite).\n", path.c_str (), non_finite);
    return false;
  }
  return checkCoordinateRange (path, cloud);
}

double
boundingBoxDiagonal (const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  if (cloud.empty ())
    return 0.0;
  pcl::PointXYZ min_p, max_p;
  pcl::getMinMax3D (cloud, min_p, max_p);
  return (max_p.getVector3fMap ().cast<double> () - min_p.getVector3fMap ().cast<double> ()).norm ();
}

} // namespace tools
} // namespace pcl_ppss
