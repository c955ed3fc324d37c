// SPDX-License-Identifier: BSD-3-Clause
// The guarded reading of PCD and PLY files (cloud_reader.h): every check before PCL's reader sees a
// file, xyz of any coordinate type, non-finite points dropped, coordinates within max_coordinate.
#include <pcl_ppss/io/cloud_fields.h>
#include <pcl_ppss/io/cloud_reader.h>

#include <pcl/common/point_tests.h>
#include <pcl/conversions.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <limits>
#include <sys/stat.h>
#include <unistd.h>

namespace pcl_ppss {
namespace io {

namespace {

/** \brief printf into a std::string; false, for `return fail (error, ...)`. */
bool fail (std::string& error, const char* format, ...) __attribute__ ((format (printf, 2, 3)));

bool
fail (std::string& error, const char* format, ...)
{
  va_list args, again;
  va_start (args, format);
  va_copy (again, args);
  const int size = std::vsnprintf (nullptr, 0, format, args);
  va_end (args);
  error.assign (static_cast<std::size_t> (std::max (size, 0)) + 1, '\0');
  std::vsnprintf (error.data (), error.size (), format, again);
  va_end (again);
  error.pop_back ();
  return false;
}

/** \brief \a blob's x, y, z into \a cloud: PCL's own conversion for float coordinates, else each value
 * converted from its type (PCL's conversion would give zeros for double x y z). False on a coordinate
 * beyond the float range. */
bool
coordinatesOf (const std::string& path, const pcl::PCLPointCloud2& blob, pcl::PointCloud<pcl::PointXYZ>& cloud,
               std::string& error)
{
  const pcl::PCLPointField* xyz[3] = {findField (blob, "x"), findField (blob, "y"), findField (blob, "z")};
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
        return fail (error, "%s: coordinate %g is beyond the float range the tools compute in; scale the cloud down",
                     path.c_str (), v);
      cloud[i].data[k] = static_cast<float> (v);
    }
  return true;
}

/** \brief False when \a cloud's coordinates are too large for float arithmetic: squared distances of
 * points more than about 1.8e19 apart overflow float (FLT_MAX 3.4e38), and the levels displace points
 * by up to max_gain x their spacing, so |coordinates| stay within max_coordinate (1e15:
 * (max_gain 1e3 x 1e15)^2 = 1e36 < FLT_MAX). */
bool
checkCoordinateRange (const std::string& path, const pcl::PointCloud<pcl::PointXYZ>& cloud, std::string& error)
{
  float largest = 0.0f;
  for (const auto& p : cloud)
    largest = std::max ({largest, std::abs (p.x), std::abs (p.y), std::abs (p.z)});
  if (largest <= max_coordinate)
    return true;
  return fail (error,
               "%s: a coordinate of magnitude %g is beyond the tools' limit %g (squared distances would overflow "
               "float); scale or shift the cloud nearer the origin",
               path.c_str (), static_cast<double> (largest), max_coordinate);
}

/** \brief \a read () (a PCL reader's status) >= 0, PCL quiet, any exception a failure. */
template <typename Read>
bool
readWithPcl (const Read& read)
{
  const ScopedQuietConsole quiet; // one message of our own instead of PCL's several
  try
  {
    return read () >= 0;
  }
  catch (const std::exception&)
  {
    return false;
  }
}

} // namespace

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

bool
checkInputFile (const std::string& path, std::string& error, std::size_t* size)
{
  struct stat st;
  if (::stat (path.c_str (), &st) != 0)
    return fail (error, "%s: cannot open the file (%s)", path.c_str (), std::strerror (errno));
  if (S_ISDIR (st.st_mode))
    return fail (error, "%s: is a directory; give the path of a file", path.c_str ());
  if (!S_ISREG (st.st_mode))
    return fail (error, "%s: not a regular file (a device, pipe or socket); give the path of a file", path.c_str ());
  if (::access (path.c_str (), R_OK) != 0)
    return fail (error, "%s: cannot read the file (%s)", path.c_str (), std::strerror (errno));
  if (size)
    *size = static_cast<std::size_t> (st.st_size);
  return true;
}

bool
checkDeclaredSize (const std::string& path, std::string& error, CloudHeader* header_out)
{
  std::size_t file_size = 0;
  if (!checkInputFile (path, error, &file_size))
    return false;
  std::ifstream in (path, std::ios::binary);
  const bool pcd = extensionOf (path) == ".pcd";
  CloudHeader header;
  std::string reason;
  if (!readCloudHeader (in, !pcd, header, reason))
    return fail (error, "%s: not a readable %s file (%s)", path.c_str (), pcd ? "pcd" : "ply", reason.c_str ());
  if (!holdsDeclaredData (header, in, file_size, reason))
    return fail (error, "%s: %s", path.c_str (), reason.c_str ());
  if (header_out)
    *header_out = std::move (header);
  return true;
}

bool
readCloudFile (const std::string& path, pcl::PCLPointCloud2& blob, std::string& error)
{
  if (!isCloudExtension (path))
    return fail (error, "%s: unsupported file type (expected .pcd or .ply)", path.c_str ());
  CloudHeader header;
  if (!checkDeclaredSize (path, error, &header))
    return false;
  const bool pcd = !header.ply;
  if (pcd && header.data == CloudData::unknown)
    return fail (error, "%s: not a readable pcd file (no PCD header)", path.c_str ());
  if (!readWithPcl ([&] { return pcd ? pcl::io::loadPCDFile (path, blob) : pcl::io::loadPLYFile (path, blob); }))
    return fail (error, "%s: not a readable %s file", path.c_str (), pcd ? "pcd" : "ply");
  for (const char* name : {"x", "y", "z"})
    if (!findField (blob, name))
      return fail (error, "%s: the points have no %s coordinate (fields: %s)", path.c_str (), name,
                   fieldList (blob).c_str ());
  if (static_cast<std::size_t> (blob.width) * blob.height == 0)
    return fail (error, "%s: the cloud is empty (0 points)", path.c_str ());
  return true;
}

bool
readPlyMesh (const std::string& path, pcl::PolygonMesh& mesh, std::string& error)
{
  if (!checkDeclaredSize (path, error))
    return false;
  if (!readWithPcl ([&] { return pcl::io::loadPLYFile (path, mesh); }))
    return fail (error, "%s: not a readable triangle mesh (a PLY file with vertices and faces)", path.c_str ());
  return true;
}

bool
loadCloud (const std::string& path, pcl::PointCloud<pcl::PointXYZ>& cloud, std::size_t& non_finite, std::string& error,
           pcl::PCLPointCloud2* blob_out, std::vector<std::uint32_t>* pixels_out)
{
  non_finite = 0;
  cloud.clear ();
  pcl::PCLPointCloud2 blob;
  // The raw fields first: converting a file without x, y, z would give silent zeros.
  if (!readCloudFile (path, blob, error) || !coordinatesOf (path, blob, cloud, error))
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
    return fail (error, "%s: the cloud has no finite points (%zu non-finite)", path.c_str (), non_finite);
  return checkCoordinateRange (path, cloud, error);
}

} // namespace io
} // namespace pcl_ppss
