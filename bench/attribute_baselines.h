// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file attribute_baselines.h
 * \brief The colour baselines of attribute_bench: Draco (the draco_encoder and draco_decoder tools on
 * a PLY that PCL's writer writes) and PCL's octree codec with colour
 * (pcl::io::OctreePointCloudCompression<PointXYZRGBA>). Each returns the decoded points with their
 * colours and the bytes of its colour: the stream with colour minus the same coder's stream of the
 * same points without colour, at the same geometry settings.
 */
#pragma once

#include <pcl/compression/octree_pointcloud_compression.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <sstream>
#include <string>

namespace pcl_ppss_bench {

/** \brief One baseline's decoded cloud and its sizes. */
struct BaselineRun
{
  pcl::PointCloud<pcl::PointXYZRGB> decoded;
  std::size_t total_bytes = 0;  ///< the stream with colour
  std::size_t colour_bytes = 0; ///< total_bytes minus the geometry-only stream's
  std::string error;            ///< empty on success
};

inline std::size_t
fileBytes (const std::string& path)
{
  std::ifstream file (path, std::ios::binary | std::ios::ate);
  return file ? static_cast<std::size_t> (file.tellg ()) : 0;
}

/** \brief draco_encoder -point_cloud -qp \a qp -cl 10 of \a ply into \a drc; its bytes, 0 on failure. */
inline std::size_t
dracoEncode (const std::string& ply, const std::string& drc, int qp)
{
  const std::string command = "/usr/bin/draco_encoder -point_cloud -i '" + ply + "' -o '" + drc + "' -qp " +
                              std::to_string (qp) + " -cl 10 > /dev/null 2>&1";
  return std::system (command.c_str ()) == 0 ? fileBytes (drc) : 0;
}

/** \brief Draco at quantization \a qp: \a cloud (with colour) and its geometry alone through
 * draco_encoder, the first decoded again by draco_decoder. Files live in \a scratch. */
inline BaselineRun
runDraco (const pcl::PointCloud<pcl::PointXYZRGB>& cloud, int qp, const std::string& scratch)
{
  BaselineRun run;
  const std::string coloured = scratch + "/colour.ply", plain = scratch + "/geometry.ply";
  pcl::PointCloud<pcl::PointXYZ> geometry;
  pcl::copyPointCloud (cloud, geometry);
  if (pcl::io::savePLYFileBinary (coloured, cloud) < 0 || pcl::io::savePLYFileBinary (plain, geometry) < 0)
  {
    run.error = "cannot write the PLY files in " + scratch;
    return run;
  }
  run.total_bytes = dracoEncode (coloured, scratch + "/colour.drc", qp);
  const std::size_t geometry_bytes = dracoEncode (plain, scratch + "/geometry.drc", qp);
  const std::string decoded = scratch + "/decoded.ply";
  const std::string command =
    "/usr/bin/draco_decoder -i '" + scratch + "/colour.drc' -o '" + decoded + "' > /dev/null 2>&1";
  if (run.total_bytes == 0 || geometry_bytes == 0 || std::system (command.c_str ()) != 0 ||
      pcl::io::loadPLYFile (decoded, run.decoded) < 0)
  {
    run.error = "draco_encoder or draco_decoder failed (are /usr/bin/draco_* installed?)";
    return run;
  }
  run.colour_bytes = run.total_bytes - geometry_bytes;
  return run;
}

/** \brief The bytes of one octree encode of \a cloud (MANUAL_CONFIGURATION, one intra frame, no
 * voxel-grid downsampling: every point coded), colour on or off. */
template <typename PointT>
std::size_t
octreeEncode (const typename pcl::PointCloud<PointT>::ConstPtr& cloud, double point_resolution,
              double octree_resolution, bool colour, int colour_bits, std::stringstream& stream)
{
  pcl::io::OctreePointCloudCompression<PointT> encoder (pcl::io::MANUAL_CONFIGURATION, false, point_resolution,
                                                        octree_resolution, false, 30, colour,
                                                        static_cast<unsigned char> (colour_bits));
  encoder.encodePointCloud (cloud, stream);
  return stream.str ().size ();
}

/** \brief PCL's octree codec with \a colour_bits per channel (colorBitResolution): \a cloud with
 * colour and its geometry alone at point resolution \a point_resolution (octree leaves 16 x that, as
 * bench/pcl_octree_codec.cpp), the first decoded again by a second codec instance. */
inline BaselineRun
runPclOctree (const pcl::PointCloud<pcl::PointXYZRGBA>::ConstPtr& cloud, double point_resolution, int colour_bits)
{
  BaselineRun run;
  const double octree_resolution = 16.0 * point_resolution;
  try
  {
    std::stringstream coloured (std::ios::in | std::ios::out | std::ios::binary);
    std::stringstream plain (std::ios::in | std::ios::out | std::ios::binary);
    run.total_bytes =
      octreeEncode<pcl::PointXYZRGBA> (cloud, point_resolution, octree_resolution, true, colour_bits, coloured);
    auto geometry = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
    pcl::copyPointCloud (*cloud, *geometry);
    run.colour_bytes =
      run.total_bytes - octreeEncode<pcl::PointXYZ> (geometry, point_resolution, octree_resolution, false, 8, plain);
    pcl::io::OctreePointCloudCompression<pcl::PointXYZRGBA> decoder (pcl::io::MANUAL_CONFIGURATION, false,
                                                                     point_resolution, octree_resolution, false, 30,
                                                                     true, static_cast<unsigned char> (colour_bits));
    auto decoded = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGBA>> ();
    coloured.seekg (0);
    decoder.decodePointCloud (coloured, decoded);
    pcl::copyPointCloud (*decoded, run.decoded);
  }
  catch (const std::exception& e)
  {
    run.error = std::string ("PCL's octree codec failed: ") + e.what ();
  }
  return run;
}

} // namespace pcl_ppss_bench
