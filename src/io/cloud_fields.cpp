// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/io/cloud_fields.h>

#include <pcl/common/io.h>

#include <cstdint>
#include <cstring>
#include <limits>

namespace pcl_ppss {
namespace io {

const pcl::PCLPointField*
findField (const pcl::PCLPointCloud2& cloud, const std::string& name)
{
  const int index = pcl::getFieldIndex (cloud, name);
  return index < 0 ? nullptr : &cloud.fields[static_cast<std::size_t> (index)];
}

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

std::string
fieldList (const pcl::PCLPointCloud2& cloud)
{
  std::string list;
  for (const auto& field : cloud.fields)
    if (!field.name.empty () && field.name != "_") // "_" is PCL's padding
      list += (list.empty () ? "" : " ") + field.name;
  return list.empty () ? "none" : list;
}

} // namespace io
} // namespace pcl_ppss
