// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file depth_image_coder.h
 * \brief The points of an RGB-D frame as the depth image they came from: a pinhole model fitted to
 * the points and their pixels, a table of the depths that occur (merged as far as a max-norm bound
 * allows), and each pixel's depth index predicted from its coded neighbours and range-coded
 * (docs/FORMAT.md, "Depth image"; docs/DESIGN.md 5.8). Pure arithmetic on plain data: the decoder
 * repeats the encoder's floating-point work exactly.
 */
#pragma once

#include <pcl_ppss/pcl_ppss_export.h>

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace codec {

/** \brief Where each point of a cloud lay on its sensor's image: the image's size and each point's
 * pixel, row-major (v x width + u), in the cloud's order. */
struct PixelGrid
{
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::vector<std::uint32_t> pixels;
};

/** \brief A pinhole camera at the origin looking along +z: x = (u - cx) z / fx, y = (v - cy) z / fy. */
struct PinholeModel
{
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
};

/** \brief The pinhole model of \a points at \a grid's pixels by least squares (x / z against u, y / z
 * against v) and the largest distance, per coordinate, of a point from its model position at its own
 * depth (\a residual). False when the points do not fit one: fewer than 16 of them, a depth <= 0, a
 * pixel outside the image or used twice, or a degenerate fit. */
PCL_PPSS_EXPORT bool fitPinhole (const std::vector<Eigen::Vector3f>& points, const PixelGrid& grid, PinholeModel& model,
                                 double& residual);

/** \brief The point of pixel (\a u, \a v) at depth \a z under \a model, as the decoder computes it. */
PCL_PPSS_EXPORT Eigen::Vector3f pinholePoint (const PinholeModel& model, std::uint32_t u, std::uint32_t v, float z);

/** \brief The coded image, decoded: positions in raster order of their pixels, those pixels, the image's
 * size, its lattice stride and its pinhole model. */
struct DepthImagePoints
{
  std::vector<Eigen::Vector3f> positions;
  std::vector<std::uint32_t> pixels;
  std::uint32_t width = 0, height = 0, stride = 1;
  PinholeModel model;
};

/** \brief Codes \a points (at \a grid's pixels) as a depth image: every point within \a bound (absolute,
 * max norm) of a decoded point, its own or, off the lattice of the stride that codes fewest bytes (1 to
 * 4 pixels), one at a corner of its lattice cell. \a decoded the points it decodes to. False, with the
 * reason in \a why, when the points cannot be coded so: no pinhole model fits (fitPinhole) or its
 * residual leaves no room within the bound. */
PCL_PPSS_EXPORT bool encodeDepthImage (const std::vector<Eigen::Vector3f>& points, const PixelGrid& grid, double bound,
                                       std::vector<std::uint8_t>& out, std::size_t& decoded, std::string& why);

/** \brief Decodes encodeDepthImage's bytes; false (\a error set) when they are corrupt, describe an
 * image of more than 2^28 pixels, or hold more than \a max_points points. */
PCL_PPSS_EXPORT bool decodeDepthImage (const std::uint8_t* data, std::size_t size, std::size_t max_points,
                                       DepthImagePoints& out, std::string& error);

} // namespace codec
} // namespace pcl_ppss
