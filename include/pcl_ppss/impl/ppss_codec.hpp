// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <pcl_ppss/impl/point_fields.hpp>
#include <pcl_ppss/ppss_codec.h>

#include <pcl/common/point_tests.h>
#include <pcl/console/print.h>
#include <pcl/type_traits.h>

#include <algorithm>
#include <istream>
#include <iterator>
#include <limits>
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
  // An organized cloud (an RGB-D frame) keeps each finite point's pixel for the points chunk.
  const bool organized = cloud.height > 1 && cloud.size () == std::size_t (cloud.width) * cloud.height;
  auto pixels = pcl::make_shared<codec::PixelGrid> ();
  for (std::size_t i = 0; i < cloud.size (); ++i)
  {
    const auto& p = cloud[i];
    if (pcl::isFinite (p))
    {
      points->push_back (pcl::PointXYZ (p.x, p.y, p.z));
      pixels->pixels.push_back (static_cast<std::uint32_t> (i));
    }
    else
      ++skipped_non_finite_;
  }
  codec::EncoderOptions options = encoder_;
  if (organized && !options.pixels)
  {
    pixels->width = cloud.width;
    pixels->height = cloud.height;
    options.pixels = pixels;
  }
  collectAttributes (cloud, options);
  attributes_ = codec::DecodedAttributes ();
  if (!codec::encodePointSet (points, options, stream, hierarchy_, attributes_, statistics_, error_))
  {
    stream.clear ();
    reportError ("encode");
    return false;
  }
  return true;
}

template <typename PointT>
void
pcl_ppss::PPSSCodec<PointT>::collectAttributes (const PointCloud& cloud, codec::EncoderOptions& options) const
{
  constexpr bool color = pcl::traits::has_color_v<PointT>;
  constexpr bool intensity = pcl::traits::has_intensity_v<PointT>;
  if constexpr (color || intensity)
  {
    if (!code_attributes_)
      return;
    options.attribute_kind = color ? codec::AttributeKind::Color : codec::AttributeKind::Intensity;
    options.attributes.channels = color ? 3 : 1;
    float low = std::numeric_limits<float>::max (), high = std::numeric_limits<float>::lowest ();
    for (const auto& p : cloud)
    {
      if (!pcl::isFinite (p))
        continue;
      if constexpr (color)
        options.attributes.values.insert (options.attributes.values.end (), {float (p.r), float (p.g), float (p.b)});
      else
      {
        options.attributes.values.push_back (p.intensity);
        low = std::min (low, p.intensity);
        high = std::max (high, p.intensity);
      }
    }
    if (!color)
      options.intensity_error =
        intensity_error_ > 0.0 ? intensity_error_ : std::max (1e-6, 1e-3 * (double (high) - double (low)));
  }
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
bool
pcl_ppss::PPSSCodec<PointT>::encodePointCloud (const PointCloudConstPtr& cloud, std::ostream& out)
{
  if (!cloud)
  {
    error_ = "the cloud to encode is null";
    reportError ("encodePointCloud");
    return false;
  }
  return encode (*cloud, out);
}

template <typename PointT>
bool
pcl_ppss::PPSSCodec<PointT>::decodePointCloud (std::istream& in, PointCloudPtr& cloud)
{
  if (!cloud)
    cloud = pcl::make_shared<PointCloud> ();
  return decode (in, *cloud);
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
    attributes_ = codec::DecodedAttributes ();
    points_ = codec::DecodedPoints ();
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
  attributes_ = codec::DecodedAttributes ();
  points_ = codec::DecodedPoints ();
  out.clear ();
  if (data == nullptr && size > 0)
  {
    error_ = "no stream: a null buffer of " + std::to_string (size) + " bytes";
    reportError ("decode");
    return false;
  }
  codec::DecoderOptions options = decoder_;
  options.max_level = max_level;
  constexpr bool wants_attributes = detail::attributeChannels<PointOutT> () > 0;
  options.geometry_only = options.geometry_only || !(wants_attributes || keep_attributes_);
  if (!codec::decodePointSet (data, size, options, hierarchy_, attributes_, points_, statistics_, error_))
  {
    reportError ("decode");
    hierarchy_.clear ();
    attributes_ = codec::DecodedAttributes ();
    points_ = codec::DecodedPoints ();
    return false;
  }
  if (points_.present)
  {
    decodedPointsToCloud (points_, attributes_.kind, out);
    return true;
  }
  hierarchyToCloud (hierarchy_, out);
  if constexpr (wants_attributes)
    writeDecodedAttributes (attributes_, out);
  return true;
}

template <typename PointOutT>
void
pcl_ppss::decodedPointsToCloud (const codec::DecodedPoints& points, codec::AttributeKind kind,
                                pcl::PointCloud<PointOutT>& out)
{
  out.resize (points.positions.size ());
  for (std::size_t k = 0; k < out.size (); ++k)
  {
    PointOutT& p = out[k];
    p = PointOutT ();
    p.getVector3fMap () = points.positions[k];
    if constexpr (pcl::traits::has_normal_v<PointOutT>)
      p.getNormalVector3fMap () = points.normals[k];
  }
  out.width = static_cast<std::uint32_t> (out.size ());
  out.height = 1;
  out.is_dense = true;
  codec::DecodedAttributes rows;
  rows.kind = kind;
  rows.values = points.attributes;
  writeDecodedAttributes (rows, out);
}

template <typename PointOutT>
void
pcl_ppss::writeDecodedAttributes (const codec::DecodedAttributes& attributes, pcl::PointCloud<PointOutT>& out)
{
  // The decoded rows (r, g, b or an intensity) into the fields PointOutT has for them; points beyond
  // the rows (a stream cut inside an attribute chunk) keep zeros.
  const bool color = attributes.kind == codec::AttributeKind::Color && pcl::traits::has_color_v<PointOutT>;
  const bool intensity = attributes.kind == codec::AttributeKind::Intensity && pcl::traits::has_intensity_v<PointOutT>;
  const std::size_t rows = std::min (out.size (), attributes.values.size ());
  for (std::size_t k = 0; k < rows; ++k)
  {
    const float* row = attributes.values.row (k);
    if constexpr (pcl::traits::has_color_v<PointOutT>)
      if (color)
      {
        out[k].r = detail::colorChannel (row[0]);
        out[k].g = detail::colorChannel (row[1]);
        out[k].b = detail::colorChannel (row[2]);
        if constexpr (pcl::traits::has_field<PointOutT, pcl::fields::rgba>::value)
          out[k].a = 255;
      }
    if constexpr (pcl::traits::has_intensity_v<PointOutT>)
      if (intensity)
        out[k].intensity = row[0];
  }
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
