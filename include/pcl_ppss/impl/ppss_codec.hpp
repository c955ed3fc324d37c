// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <pcl_ppss/ppss_codec.h>

#include <pcl/common/point_tests.h>
#include <pcl/console/print.h>
#include <pcl/type_traits.h>

#include <algorithm>
#include <istream>
#include <iterator>
#include <ostream>
#include <vector>

template <typename PointT>
void
pcl_ppss::PPSSCodec<PointT>::reportError (const char* method)
{
  PCL_ERROR ("[pcl_ppss::%s::%s] %s.\n", getClassName ().c_str (), method, error_.c_str ());
  error_ = "[pcl_ppss::" + getClassName () + "::" + method + "] " + error_;
}

template <typename PointT>
bool
pcl_ppss::PPSSCodec<PointT>::encode (const PointCloud& cloud, std::vector<std::uint8_t>& stream)
{
  error_.clear ();
  hierarchy_.clear ();
  stream.clear ();
  skipped_non_finite_ = 0;
  auto points = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  points->reserve (cloud.size ());
  for (const auto& p : cloud)
  {
    if (pcl::isFinite (p))
      points->push_back (pcl::PointXYZ (p.x, p.y, p.z));
    else
      ++skipped_non_finite_;
  }
  if (!codec::encodePointSet (points, encoder_, stream, hierarchy_, statistics_, error_))
  {
    stream.clear ();
    reportError ("encode");
    return false;
  }
  return true;
}

template <typename PointT>
bool
pcl_ppss::PPSSCodec<PointT>::encode (const PointCloud& cloud, std::ostream& out)
{
  std::vector<std::uint8_t> stream;
  if (!encode (cloud, stream))
    return false;
  out.write (reinterpret_cast<const char*> (stream.data ()), static_cast<std::streamsize> (stream.size ()));
  if (!out)
  {
    error_ = "writing the stream failed";
    reportError ("encode");
    return false;
  }
  return true;
}

template <typename PointT>
template <typename PointOutT>
bool
pcl_ppss::PPSSCodec<PointT>::decode (std::istream& in, pcl::PointCloud<PointOutT>& out, int max_level)
{
  const std::vector<std::uint8_t> stream ((std::istreambuf_iterator<char> (in)), std::istreambuf_iterator<char> ());
  if (in.bad ())
  {
    error_ = "reading the stream failed";
    hierarchy_.clear ();
    out.clear ();
    reportError ("decode");
    return false;
  }
  return decode (stream.data (), stream.size (), out, max_level);
}

template <typename PointT>
template <typename PointOutT>
bool
pcl_ppss::PPSSCodec<PointT>::decode (const std::uint8_t* data, std::size_t size, pcl::PointCloud<PointOutT>& out,
                                     int max_level)
{
  error_.clear ();
  hierarchy_.clear ();
  out.clear ();
  if (data == nullptr && size > 0)
  {
    error_ = "no stream: a null buffer of " + std::to_string (size) + " bytes";
    reportError ("decode");
    return false;
  }
  codec::DecoderOptions options = decoder_;
  options.max_level = max_level;
  if (!codec::decodePointSet (data, size, options, hierarchy_, statistics_, error_))
  {
    reportError ("decode");
    hierarchy_.clear ();
    return false;
  }
  hierarchyToCloud (hierarchy_, out);
  return true;
}

template <typename PointOutT>
void
pcl_ppss::hierarchyToCloud (const refine::Hierarchy& hierarchy, pcl::PointCloud<PointOutT>& out, std::size_t count)
{
  out.resize (std::min (count, hierarchy.points.size ()));
  for (std::size_t k = 0; k < out.size (); ++k)
  {
    PointOutT& p = out[k];
    p = PointOutT ();
    p.x = hierarchy.points[k].x;
    p.y = hierarchy.points[k].y;
    p.z = hierarchy.points[k].z;
    if constexpr (pcl::traits::has_normal_v<PointOutT>)
    {
      p.normal_x = hierarchy.normals[k].x ();
      p.normal_y = hierarchy.normals[k].y ();
      p.normal_z = hierarchy.normals[k].z ();
    }
    if constexpr (pcl::traits::has_curvature_v<PointOutT>)
      p.curvature = hierarchy.curvatures.empty () ? 0.0f : hierarchy.curvatures[k];
  }
  out.width = static_cast<std::uint32_t> (out.size ());
  out.height = 1;
  out.is_dense = true;
}
