// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file color_transform.h
 * \brief YCoCg-R (Malvar and Sullivan 2003): the lossless integer transform of 8-bit r, g, b into a
 * luma Y (0..255) and two chroma channels Co, Cg (-255..255) that the .ppss stream codes colours in
 * (docs/FORMAT.md, "Attribute chunk"). Integer arithmetic only: the halving rounds towards minus
 * infinity on every machine (no right shift of a negative value).
 */
#pragma once

#include <cstdint>

namespace pcl_ppss {
namespace codec {

/** \brief BT.709 luma of an 8-bit colour, 0.2126 r + 0.7152 g + 0.0722 b (what MPEG's tests use; the
 * luma of eval::attributePsnr and of EncoderOptions::color_loss). */
constexpr double
luma709 (double r, double g, double b)
{
  return 0.2126 * r + 0.7152 * g + 0.0722 * b;
}

/** \brief A colour in YCoCg-R: y in 0..255, co and cg in -255..255 for 8-bit r, g, b. */
struct YCoCg
{
  std::int32_t y = 0, co = 0, cg = 0;
};

/** \brief floor (\a v / 2) for any sign. */
constexpr std::int32_t
floorHalf (std::int32_t v)
{
  return v >= 0 ? v / 2 : -((1 - v) / 2);
}

/** \brief The forward transform of r, g, b (each 0..255). */
constexpr YCoCg
rgbToYCoCg (std::int32_t r, std::int32_t g, std::int32_t b)
{
  YCoCg c;
  c.co = r - b;
  const std::int32_t t = b + floorHalf (c.co);
  c.cg = g - t;
  c.y = t + floorHalf (c.cg);
  return c;
}

/** \brief The inverse of rgbToYCoCg: r, g, b into \a rgb (exact for every 8-bit colour; values of
 * other YCoCg triples may leave 0..255). */
constexpr void
yCoCgToRgb (const YCoCg& c, std::int32_t rgb[3])
{
  const std::int32_t t = c.y - floorHalf (c.cg);
  rgb[1] = c.cg + t;
  rgb[2] = t - floorHalf (c.co);
  rgb[0] = rgb[2] + c.co;
}

} // namespace codec
} // namespace pcl_ppss
