// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file cloud_fields.h
 * \brief The fields of a cloud as PCL reads it (pcl::PCLPointCloud2): found by name, read as double
 * from any of PCL's types, listed for a message.
 */
#pragma once

#include <pcl_ppss/io/pcl_ppss_io_export.h>

#include <pcl/PCLPointCloud2.h>

#include <cstddef>
#include <string>

namespace pcl_ppss {
namespace io {

/** \brief The first field of \a cloud named \a name (pcl::getFieldIndex); null when it has none. */
PCL_PPSS_IO_EXPORT const pcl::PCLPointField* findField (const pcl::PCLPointCloud2& cloud, const std::string& name);

/** \brief The first element of field \a field of point \a index of \a cloud, converted to double from
 * any PCL type (NaN for an unknown type). */
PCL_PPSS_IO_EXPORT double fieldValue (const pcl::PCLPointCloud2& cloud, const pcl::PCLPointField& field,
                                      std::size_t index);

/** \brief The names of \a cloud's fields, space-separated, without PCL's padding ("_"): "none" when
 * it has no other. */
PCL_PPSS_IO_EXPORT std::string fieldList (const pcl::PCLPointCloud2& cloud);

} // namespace io
} // namespace pcl_ppss
