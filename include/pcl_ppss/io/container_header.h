// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file container_header.h
 * \brief The header of a tiled container (codec::ContainerIndex, docs/FORMAT.md "Tiled container")
 * of a cloud: its box, the box's diagonal D (the error bound's unit) and its point count, computed
 * here once for every writer of a container (ppss_tile_encode in memory and out of core, the Python
 * module's container_header and bin_tiles), with the error bound and the halo.
 */
#pragma once

#include <pcl_ppss/codec/tile_binning.h>
#include <pcl_ppss/codec/tile_container.h>
#include <pcl_ppss/io/pcl_ppss_io_export.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace pcl_ppss {
namespace io {

/** \brief The header of a container of \a cloud held in memory: the box of its finite points (a zero
 * box when it has none), its diagonal and \a cloud's point count (codec::CloudExtent), \a error_bound
 * and \a halo (the tile plan's). No tiles yet. */
PCL_PPSS_IO_EXPORT codec::ContainerIndex containerHeader (const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                                          double error_bound, double halo);

/** \brief The header of a container of a cloud binned out of core (codec::binTiles): \a binned's box,
 * its diagonal, \a binned's point count, \a error_bound and the halo of \a binned's plan. */
PCL_PPSS_IO_EXPORT codec::ContainerIndex containerHeader (const codec::BinnedTiles& binned, double error_bound);

} // namespace io
} // namespace pcl_ppss
