// SPDX-License-Identifier: BSD-3-Clause
#include "attribute_fields.h"

#include "tool_common.h"

#include <pcl_ppss/io/cloud_fields.h>
#include <pcl_ppss/io/point_attributes.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace pcl_ppss {
namespace tools {

namespace {

using io::findField;

/** r, g, b of a packed 4-byte colour field (PCL's rgb float or rgba uint32: the same bytes). */
Eigen::Vector3f
packedColorOf (const pcl::PCLPointCloud2& blob, const pcl::PCLPointField& field, std::size_t index)
{
  std::uint32_t packed = 0;
  std::memcpy (&packed, blob.data.data () + index * blob.point_step + field.offset, sizeof (packed));
  return {static_cast<float> ((packed >> 16) & 0xff), static_cast<float> ((packed >> 8) & 0xff),
          static_cast<float> (packed & 0xff)};
}

/** The colour field of \a blob (rgb, else rgba) when it is a packed 4-byte one, else null. */
const pcl::PCLPointField*
colorFieldOf (const pcl::PCLPointCloud2& blob)
{
  const pcl::PCLPointField* color = findField (blob, "rgb") ? findField (blob, "rgb") : findField (blob, "rgba");
  if (color && color->datatype != pcl::PCLPointField::FLOAT32 && color->datatype != pcl::PCLPointField::UINT32)
    return nullptr;
  return color;
}

/** Calls \a visit (index, position) for every point of \a blob with finite x, y, z, in order; nothing
 * when a coordinate field is missing. */
template <typename Visit>
void
forEachFinitePoint (const pcl::PCLPointCloud2& blob, Visit visit)
{
  const pcl::PCLPointField* xyz[3] = {findField (blob, "x"), findField (blob, "y"), findField (blob, "z")};
  if (!xyz[0] || !xyz[1] || !xyz[2])
    return;
  const std::size_t points = static_cast<std::size_t> (blob.width) * blob.height;
  for (std::size_t i = 0; i < points; ++i)
  {
    const Eigen::Vector3d p (fieldValue (blob, *xyz[0], i), fieldValue (blob, *xyz[1], i),
                             fieldValue (blob, *xyz[2], i));
    if (p.allFinite ())
      visit (i, p);
  }
}

} // namespace

CloudAttributes
attributesOf (const pcl::PCLPointCloud2& blob)
{
  CloudAttributes out;
  const bool has_xyz = findField (blob, "x") && findField (blob, "y") && findField (blob, "z");
  const pcl::PCLPointField* color = has_xyz ? colorFieldOf (blob) : nullptr;
  const pcl::PCLPointField* intensity = has_xyz ? findField (blob, "intensity") : nullptr;
  out.has_color = color != nullptr;
  out.has_intensity = intensity != nullptr;
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3f> rgb;
  out.intensity.channels = 1;
  if (color || intensity)
    forEachFinitePoint (blob, [&] (std::size_t i, const Eigen::Vector3d& p) {
      positions.push_back (p);
      if (color)
        rgb.push_back (packedColorOf (blob, *color, i));
      if (intensity)
        out.intensity.values.push_back (fieldValue (blob, *intensity, i));
    });
  if (color)
    out.color = eval::lumaAndRgb (positions, rgb);
  if (intensity)
    out.intensity.positions = std::move (positions);
  return out;
}

std::vector<Eigen::Vector3d>
normalsOf (const pcl::PCLPointCloud2& blob)
{
  std::vector<Eigen::Vector3d> normals;
  const pcl::PCLPointField* n[3] = {findField (blob, "normal_x"), findField (blob, "normal_y"),
                                    findField (blob, "normal_z")};
  if (!n[0] || !n[1] || !n[2])
    return normals;
  forEachFinitePoint (blob, [&] (std::size_t i, const Eigen::Vector3d&) {
    normals.emplace_back (fieldValue (blob, *n[0], i), fieldValue (blob, *n[1], i), fieldValue (blob, *n[2], i));
  });
  return normals;
}

codec::AttributeKind
codedAttributeOf (const pcl::PCLPointCloud2& blob)
{
  if (colorFieldOf (blob))
    return codec::AttributeKind::Color;
  return findField (blob, "intensity") ? codec::AttributeKind::Intensity : codec::AttributeKind::None;
}

const char*
attributeKindName (codec::AttributeKind kind)
{
  switch (kind)
  {
  case codec::AttributeKind::Color:
    return "color";
  case codec::AttributeKind::Intensity:
    return "intensity";
  default:
    return "none";
  }
}

refine::AttributeTable
attributeRowsOf (const pcl::PCLPointCloud2& blob, codec::AttributeKind kind)
{
  refine::AttributeTable rows;
  rows.channels = codec::attributeChannels (kind);
  const pcl::PCLPointField* field = kind == codec::AttributeKind::Color       ? colorFieldOf (blob)
                                    : kind == codec::AttributeKind::Intensity ? findField (blob, "intensity")
                                                                              : nullptr;
  if (!field)
  {
    rows.channels = 0;
    return rows;
  }
  forEachFinitePoint (blob, [&] (std::size_t i, const Eigen::Vector3d&) {
    if (kind == codec::AttributeKind::Color)
    {
      const Eigen::Vector3f c = packedColorOf (blob, *field, i);
      rows.values.insert (rows.values.end (), {c.x (), c.y (), c.z ()});
    }
    else
      rows.values.push_back (static_cast<float> (fieldValue (blob, *field, i)));
  });
  return rows;
}

std::vector<std::string>
uncodedFields (const pcl::PCLPointCloud2& blob, codec::AttributeKind kind)
{
  const pcl::PCLPointField* color = colorFieldOf (blob);
  std::vector<std::string> lost;
  for (const auto& f : blob.fields)
  {
    const bool coded = f.name == "x" || f.name == "y" || f.name == "z" || f.name == "_" ||
                       (kind == codec::AttributeKind::Color && &f == color) ||
                       (kind == codec::AttributeKind::Intensity && f.name == "intensity");
    if (!coded)
      lost.push_back (f.name);
  }
  return lost;
}

bool
hasTranslucentPoints (const pcl::PCLPointCloud2& blob)
{
  const pcl::PCLPointField* rgba = findField (blob, "rgba");
  if (!rgba || rgba != colorFieldOf (blob))
    return false;
  bool translucent = false;
  forEachFinitePoint (blob, [&] (std::size_t i, const Eigen::Vector3d&) {
    std::uint32_t packed = 0;
    std::memcpy (&packed, blob.data.data () + i * blob.point_step + rgba->offset, sizeof (packed));
    translucent = translucent || (packed >> 24) != 0xffu;
  });
  return translucent;
}

bool
appendDecodedAttributes (pcl::PCLPointCloud2& cloud, const codec::DecodedAttributes& attributes)
{
  if (attributes.kind == codec::AttributeKind::None)
    return true;
  const std::size_t points = static_cast<std::size_t> (cloud.width) * cloud.height;
  const std::size_t rows = std::min (points, attributes.values.size ());
  std::vector<float> column (points, 0.0f);
  for (std::size_t k = 0; k < rows; ++k)
  {
    const float* row = attributes.values.row (k);
    if (attributes.kind == codec::AttributeKind::Intensity)
      column[k] = row[0];
    else
    {
      const std::uint32_t packed = io::packedColor (row);
      std::memcpy (&column[k], &packed, sizeof (packed));
    }
  }
  return appendFloatField (cloud, attributes.kind == codec::AttributeKind::Color ? "rgb" : "intensity", column);
}

} // namespace tools
} // namespace pcl_ppss
