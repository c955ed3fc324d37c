// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file base_set_coder.h
 * \brief The base set on its quantization grid, coded losslessly as octree occupancy (docs/DESIGN.md 5):
 * breadth first, one 8-bit child mask per occupied node, each mask with an adaptive bit-tree model
 * chosen by depth and by how many children the node's parent has.
 */
#pragma once

#include <pcl_ppss/codec/detail/range_coder.h>

#include <pcl_ppss/pcl_ppss_export.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace codec {

/** \brief Deepest octree the format allows: 21 bits per axis (a 63-bit Morton code). */
constexpr unsigned int max_grid_depth = 21;

/** \brief A cubic grid: cell k of an axis is at origin + k * step; depth bits per axis. */
struct QuantizationGrid
{
  Eigen::Vector3d origin = Eigen::Vector3d::Zero ();
  double step = 0.0;
  unsigned int depth = 0;

  /** \brief The grid point of cell \a cell, in float as every decoded point. */
  Eigen::Vector3f position (const Eigen::Vector3i& cell) const
  {
    return (origin + step * cell.cast<double> ()).cast<float> ();
  }
};

/** \brief The grid with cells every \a step from \a min over the box [min, max]: the fewest bits per
 * axis that hold round((max - min) / step). Fails (depth 0, \a error set) when the box needs more than
 * max_grid_depth bits or the values are not finite and positive. */
PCL_PPSS_EXPORT bool makeQuantizationGrid (const Eigen::Vector3d& min, const Eigen::Vector3d& max, double step,
                                           QuantizationGrid& grid, std::string& error);

/** \brief Morton code (bit-interleaved x, y, z; x lowest) of a cell of a grid of \a depth bits. */
PCL_PPSS_EXPORT std::uint64_t mortonCode (const Eigen::Vector3i& cell, unsigned int depth);
PCL_PPSS_EXPORT Eigen::Vector3i mortonCell (std::uint64_t code, unsigned int depth);

/** \brief The nearest cells of \a points (coordinates clamped to the grid), distinct, in Morton
 * order: the order in which the decoder returns them. */
PCL_PPSS_EXPORT std::vector<std::uint64_t> quantizeToCells (const std::vector<Eigen::Vector3d>& points,
                                                            const QuantizationGrid& grid);

/** \brief Codes distinct Morton codes in increasing order (as quantizeToCells gives them); the models
 * adapt as \a adaptation says (the stream version's, StreamHeader::adaptation). */
PCL_PPSS_EXPORT std::vector<std::uint8_t>
encodeCells (const std::vector<std::uint64_t>& codes, unsigned int depth,
             detail::ModelAdaptation adaptation = detail::ModelAdaptation::WarmUp);

/** \brief Decodes exactly \a count codes (increasing Morton order) of a grid of \a depth bits from
 * \a size bytes. Fails with a message when the data describe more or fewer cells, an empty node,
 * or need bytes past their end; never holds more than \a count nodes of a level. */
PCL_PPSS_EXPORT bool decodeCells (const std::uint8_t* data, std::size_t size, unsigned int depth, std::size_t count,
                                  std::vector<std::uint64_t>& codes, std::string& error,
                                  detail::ModelAdaptation adaptation = detail::ModelAdaptation::WarmUp);

} // namespace codec
} // namespace pcl_ppss
