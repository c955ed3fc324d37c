// SPDX-License-Identifier: BSD-3-Clause
#include "attribute_fields.h"

#include "tool_common.h"

#include <cmath>
#include <cstdint>
#include <cstring>

namespace pcl_ppss {
namespace tools {

namespace {

const pcl::PCLPointField*
findField (const pcl::PCLPointCloud2& blob, const char* name)
{
  for (const auto& f : blob.fields)
    if (f.name == name)
      return &f;
  return nullptr;
}

/** r, g, b of a packed 4-byte colour field (PCL's rgb float or rgba uint32: the same bytes). */
Eigen::Vector3f
packedColorOf (const pcl::PCLPointCloud2& blob, const pcl::PCLPointField& field, std::size_t index)
{
  std::uint32_t packed = 0;
  std::memcpy (&packed, blob.data.data () + index * blob.point_step + field.offset, sizeof (packed));
  return {static_cast<float> ((packed >> 16) & 0xff), static_cast<float> ((packed >> 8) & 0xff),
          static_cast<float> (packed & 0xff)};
}

} // namespace

CloudAttributes
attributesOf (const pcl::PCLPointCloud2& blob)
{
  CloudAttributes out;
  const pcl::PCLPointField* xyz[3] = {findField (blob, "x"), findField (blob, "y"), findField (blob, "z")};
  const pcl::PCLPointField* color = findField (blob, "rgb") ? findField (blob, "rgb") : findField (blob, "rgba");
  const pcl::PCLPointField* intensity = findField (blob, "intensity");
  if (!xyz[0] || !xyz[1] || !xyz[2] ||
      (color && color->datatype != pcl::PCLPointField::FLOAT32 && color->datatype != pcl::PCLPointField::UINT32))
    color = nullptr;
  if (!xyz[0] || !xyz[1] || !xyz[2])
    intensity = nullptr;
  out.has_color = color != nullptr;
  out.has_intensity = intensity != nullptr;
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3f> rgb;
  out.intensity.channels = 1;
  const std::size_t points = static_cast<std::size_t> (blob.width) * blob.height;
  for (std::size_t i = 0; (color || intensity) && i < points; ++i)
  {
    const Eigen::Vector3d p (fieldValue (blob, *xyz[0], i), fieldValue (blob, *xyz[1], i),
                             fieldValue (blob, *xyz[2], i));
    if (!p.allFinite ())
      continue;
    positions.push_back (p);
    if (color)
      rgb.push_back (packedColorOf (blob, *color, i));
    if (intensity)
      out.intensity.values.push_back (fieldValue (blob, *intensity, i));
  }
  if (color)
    out.color = eval::lumaAndRgb (positions, rgb);
  if (intensity)
    out.intensity.positions = std::move (positions);
  return out;
}

} // namespace tools
} // namespace pcl_ppss
