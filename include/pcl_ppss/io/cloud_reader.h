// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file cloud_reader.h
 * \brief The guarded reading of PCD and PLY files: a file reaches PCL's reader only when it is a
 * regular, readable file whose header (cloud_header.h) is readable, does not promise more data than
 * the file holds and, for PCD, ends in a DATA line of a kind PCL reads (PCL 1.13's reader
 * dereferences garbage on a file without one); its points must have x, y and z fields. loadCloud
 * then keeps the finite points, refusing an empty cloud and coordinates beyond max_coordinate.
 *
 * Every function returns false with a message in \a error that names the file: "PATH: reason",
 * without a final period (the tools print it as one line, the Python module raises it).
 */
#pragma once

#include <pcl_ppss/io/cloud_header.h>
#include <pcl_ppss/io/pcl_ppss_io_export.h>

#include <pcl/PCLPointCloud2.h>
#include <pcl/PolygonMesh.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace io {

/** \brief The largest |coordinate| loadCloud accepts: with gains up to max_gain
 * (pcl_ppss/common/limits.h), displaced points stay within 1e18, whose squares (1e36) fit a float
 * (3.4e38). */
constexpr double max_coordinate = 1e15;

/** \brief While alive, silences pcl::console (PCL's readers and writers print several lines of their
 * own on a bad file), so that a failure is one message. Kept at debug verbosity, where PCL's details
 * help. */
class PCL_PPSS_IO_EXPORT ScopedQuietConsole
{
public:
  ScopedQuietConsole ();
  ~ScopedQuietConsole ();
  ScopedQuietConsole (const ScopedQuietConsole&) = delete;
  ScopedQuietConsole& operator= (const ScopedQuietConsole&) = delete;

private:
  int saved_level_;
};

/** \brief Lower-case extension of \a path including the dot ("" when there is none). */
PCL_PPSS_IO_EXPORT std::string extensionOf (const std::string& path);

/** \brief True for the extensions read here: .pcd and .ply. */
PCL_PPSS_IO_EXPORT bool isCloudExtension (const std::string& path);

/** \brief \a path is a regular, readable file (not a directory, device, FIFO or socket, which would
 * make a reader fail, read forever or block).
 * \param[out] size the file's size in bytes, when not null */
PCL_PPSS_IO_EXPORT bool checkInputFile (const std::string& path, std::string& error, std::size_t* size = nullptr);

/** \brief checkInputFile, then the PCD or PLY (by extension) header of \a path is readable and does
 * not declare more data than the file holds (holdsDeclaredData).
 * \param[out] header the header read, when not null */
PCL_PPSS_IO_EXPORT bool checkDeclaredSize (const std::string& path, std::string& error, CloudHeader* header = nullptr);

/** \brief The fields of the PCD or PLY file \a path, as PCL reads them, after every check above: a
 * .pcd or .ply extension, checkDeclaredSize, a known PCD DATA kind; and its points have x, y and z
 * fields (the message lists those they have). */
PCL_PPSS_IO_EXPORT bool readCloudFile (const std::string& path, pcl::PCLPointCloud2& blob, std::string& error);

/** \brief readCloudFile, then the x, y, z of \a path (of any numeric type) into \a cloud, the
 * non-finite points dropped (width the point count, height 1). Refuses a cloud without finite points
 * and one with a coordinate beyond the float range or max_coordinate.
 * \param[out] non_finite number of NaN/Inf points dropped
 * \param[out] blob_out when given, the file's fields as read (e.g. for its colour)
 * \param[out] pixels_out when given, each kept point's index in the file (its pixel, row-major, in an
 * organized cloud: blob_out's width and height) */
PCL_PPSS_IO_EXPORT bool loadCloud (const std::string& path, pcl::PointCloud<pcl::PointXYZ>& cloud,
                                   std::size_t& non_finite, std::string& error, pcl::PCLPointCloud2* blob_out = nullptr,
                                   std::vector<std::uint32_t>* pixels_out = nullptr);

/** \brief The PLY mesh \a path (vertices and faces), as PCL reads it, after checkDeclaredSize; the
 * message of a file PCL does not read is "PATH: not a readable triangle mesh (a PLY file with
 * vertices and faces)". */
PCL_PPSS_IO_EXPORT bool readPlyMesh (const std::string& path, pcl::PolygonMesh& mesh, std::string& error);

} // namespace io
} // namespace pcl_ppss
