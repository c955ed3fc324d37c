// SPDX-License-Identifier: BSD-3-Clause
// Float fields appended to a cloud: a hierarchy's level and displacement (tool_common.h).
#include "tool_common.h"

#include <pcl/conversions.h>

#include <algorithm>
#include <cstring>

namespace pcl_ppss {
namespace tools {

namespace {

/** \brief appendFloatFields with the points' bytes read from \a points (\a cloud.point_step each):
 * \a cloud's own data, or a PointCloud's memory that toPCLPointCloud2 would have copied. */
bool
appendFloatFieldsTo (pcl::PCLPointCloud2& cloud, const std::uint8_t* points_data, const std::vector<std::string>& names,
                     const std::vector<const std::vector<float>*>& columns)
{
  const std::size_t points = static_cast<std::size_t> (cloud.width) * cloud.height;
  if (names.size () != columns.size ())
    return false;
  for (const auto* column : columns)
    if (!column || column->size () != points)
      return false;
  // One new buffer for all the fields (each field appended alone would copy the data again).
  const std::uint32_t old_step = cloud.point_step;
  const std::uint32_t new_step = old_step + static_cast<std::uint32_t> (names.size () * sizeof (float));
  std::vector<std::uint8_t> data (points * new_step);
  for (std::size_t i = 0; i < points; ++i)
  {
    std::copy_n (points_data + i * old_step, old_step, data.data () + i * new_step);
    for (std::size_t f = 0; f < columns.size (); ++f)
      std::memcpy (data.data () + i * new_step + old_step + f * sizeof (float), &(*columns[f])[i], sizeof (float));
  }
  for (std::size_t f = 0; f < names.size (); ++f)
  {
    pcl::PCLPointField field;
    field.name = names[f];
    field.offset = old_step + static_cast<std::uint32_t> (f * sizeof (float));
    field.datatype = pcl::PCLPointField::FLOAT32;
    field.count = 1;
    cloud.fields.push_back (field);
  }
  cloud.point_step = new_step;
  cloud.row_step = new_step * cloud.width;
  cloud.data.swap (data);
  return true;
}

} // namespace

pcl::PCLPointCloud2
levelCloud (const refine::Hierarchy& hierarchy, std::size_t count)
{
  pcl::PointCloud<pcl::PointNormal> prefix;
  hierarchyToCloud (hierarchy, prefix, count);
  const std::size_t points = prefix.size ();
  std::vector<float> level (points), displacement (points);
  for (std::size_t i = 0; i < points; ++i)
  {
    level[i] = static_cast<float> (hierarchy.levelOf (i));
    displacement[i] = static_cast<float> (hierarchy.displacements[i]);
  }
  return cloudWithFloatFields (prefix, {"level", "displacement"}, {&level, &displacement});
}

pcl::PCLPointCloud2
cloudWithFloatFields (const pcl::PointCloud<pcl::PointNormal>& cloud, const std::vector<std::string>& names,
                      const std::vector<const std::vector<float>*>& columns)
{
  // toPCLPointCloud2's fields and header from one point; the points copied once, with the columns.
  pcl::PointCloud<pcl::PointNormal> layout;
  layout.header = cloud.header;
  layout.push_back (pcl::PointNormal ());
  pcl::PCLPointCloud2 out;
  pcl::toPCLPointCloud2 (layout, out);
  out.width = cloud.width;
  out.height = cloud.height;
  out.is_dense = cloud.is_dense;
  out.row_step = out.point_step * out.width;
  out.data.clear ();
  if (!appendFloatFieldsTo (out, reinterpret_cast<const std::uint8_t*> (cloud.data ()), names, columns))
    pcl::toPCLPointCloud2 (cloud, out); // sizes differ: the cloud alone
  return out;
}

bool
appendFloatFields (pcl::PCLPointCloud2& cloud, const std::vector<std::string>& names,
                   const std::vector<const std::vector<float>*>& columns)
{
  if (cloud.data.size () < static_cast<std::size_t> (cloud.width) * cloud.height * cloud.point_step)
    return false;
  return appendFloatFieldsTo (cloud, cloud.data.data (), names, columns);
}

bool
appendFloatField (pcl::PCLPointCloud2& cloud, const std::string& name, const std::vector<float>& values)
{
  return appendFloatFields (cloud, {name}, {&values});
}

} // namespace tools
} // namespace pcl_ppss
