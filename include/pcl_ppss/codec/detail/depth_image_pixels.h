// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file depth_image_pixels.h
 * \brief A depth image's pixels in the range coder: each pixel's validity and depth index, predicted
 * from the pixels before it (docs/FORMAT.md, "Depth image"). Internal to the codec, not API: not
 * installed.
 */
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace codec {
namespace detail {

/** \brief The range-coded pixels of \a index (each pixel's depth index, -1 where no point is; row-major,
 * \a width x \a height) on the lattice of stride \a k. */
std::vector<std::uint8_t> codePixels (const std::vector<std::int32_t>& index, std::uint32_t width, std::uint32_t height,
                                      std::uint32_t k);

/** \brief codePixels' bytes read back: each pixel with a point (\a pixels, raster order) and its depth
 * index (\a values, below \a levels); false (\a error set) when the data ends early, an index leaves the
 * table or more than \a points are coded. */
bool decodePixels (const std::uint8_t* data, std::size_t size, std::uint32_t width, std::uint32_t height,
                   std::uint32_t k, std::size_t levels, std::uint64_t points, std::vector<std::uint32_t>& pixels,
                   std::vector<std::int32_t>& values, std::string& error);

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
