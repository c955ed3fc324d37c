// SPDX-License-Identifier: BSD-3-Clause
// A depth image's pixels in the range coder (docs/FORMAT.md, "Depth image").
#include <pcl_ppss/codec/detail/depth_image_pixels.h>
#include <pcl_ppss/codec/detail/range_coder.h>

#include <algorithm>
#include <array>
#include <cstdlib>

namespace pcl_ppss {
namespace codec {
namespace detail {

namespace {

/** \brief The contexts of a residual: 8 classes of the neighbours' activity, one for a pixel with only
 * some of its three causal neighbours, one for a pixel with none (predicted from the last one coded). */
constexpr int residual_contexts = 10;
constexpr int magnitude_bits = 5; ///< bit lengths 1..31 of |residual|

/** \brief The adaptive models of one image, fresh at its start on both sides. */
struct ImageModels
{
  std::array<AdaptiveBit, 32> valid; ///< by the four neighbours' validity, on or off the lattice
  std::array<AdaptiveBit, residual_contexts> zero, sign;
  std::vector<BitTreeModel> magnitude;
  std::array<AdaptiveBit, 32> top;
  ImageModels ()
    : valid (adaptiveBits<32> (ModelAdaptation::WarmUp)),
      zero (adaptiveBits<residual_contexts> (ModelAdaptation::WarmUp)),
      sign (adaptiveBits<residual_contexts> (ModelAdaptation::WarmUp)),
      magnitude (residual_contexts, BitTreeModel (magnitude_bits, ModelAdaptation::WarmUp)),
      top (adaptiveBits<32> (ModelAdaptation::WarmUp))
  {}
};

/** \brief What the coder knows at a pixel from the pixels before it (row-major): the validity
 * context, the predicted index and the residual's context. */
struct PixelContext
{
  int valid = 0;
  std::int64_t prediction = 0;
  int residual = 0;
};

/** \brief The activity class of a gradient sum: 0, 1, 2, 3-4, 5-8, 9-16, 17-32, more. */
int
activityClass (std::int64_t g)
{
  int c = 0;
  for (std::int64_t edge = 0; c < 7 && g > edge; edge = edge == 0 ? 1 : 2 * edge)
    ++c;
  return c;
}

/** \brief The index of the neighbour of (u, v) at offset (du, dv) (dv <= 0), else the one at k times
 * that offset on the lattice of stride k; -1 where neither is in the image or has a point. */
std::int64_t
neighbourAt (const std::vector<std::int32_t>& index, std::uint32_t width, std::uint32_t u, std::uint32_t v, int du,
             int dv, std::uint32_t k)
{
  for (const std::int64_t step : {std::int64_t{1}, std::int64_t{k}})
  {
    const std::int64_t x = std::int64_t (u) + du * step, y = std::int64_t (v) + dv * step;
    if (x >= 0 && x < std::int64_t (width) && y >= 0)
      if (const std::int32_t n = index[std::size_t (y) * width + std::size_t (x)]; n >= 0)
        return n;
    if (k == 1)
      break;
  }
  return -1;
}

/** \brief The context of pixel (u, v) of \a index (-1: no point) on the lattice of stride \a k, \a last
 * the index coded last. a, b, c, d are the left, upper, upper-left and upper-right neighbours
 * (neighbourAt). The prediction is their median edge detector where a, b and c exist, else the first
 * of them that does, else \a last. */
PixelContext
contextAt (const std::vector<std::int32_t>& index, std::uint32_t width, std::uint32_t k, std::uint32_t u,
           std::uint32_t v, std::int64_t last)
{
  const std::int64_t a = neighbourAt (index, width, u, v, -1, 0, k), b = neighbourAt (index, width, u, v, 0, -1, k);
  const std::int64_t c = neighbourAt (index, width, u, v, -1, -1, k), d = neighbourAt (index, width, u, v, 1, -1, k);
  PixelContext p;
  const bool lattice = u % k == 0 && v % k == 0;
  p.valid = (a >= 0 ? 1 : 0) | (b >= 0 ? 2 : 0) | (c >= 0 ? 4 : 0) | (d >= 0 ? 8 : 0) | (lattice ? 0 : 16);
  if (a >= 0 && b >= 0 && c >= 0)
  {
    const std::int64_t hi = std::max (a, b), lo = std::min (a, b);
    p.prediction = c >= hi ? lo : (c <= lo ? hi : a + b - c);
    p.residual = activityClass (std::abs (a - c) + std::abs (b - c));
    return p;
  }
  p.residual = residual_contexts - 2;
  for (const std::int64_t n : {a, b, c, d})
    if (n >= 0)
    {
      p.prediction = n;
      return p;
    }
  p.prediction = last;
  p.residual = residual_contexts - 1;
  return p;
}

void
encodeResidual (RangeEncoder& coder, ImageModels& m, int context, std::int64_t r)
{
  coder.encode (m.zero[std::size_t (context)], r != 0);
  if (r == 0)
    return;
  coder.encode (m.sign[std::size_t (context)], r < 0);
  const std::uint64_t magnitude = static_cast<std::uint64_t> (r < 0 ? -r : r);
  unsigned int length = 0;
  while ((magnitude >> length) > 1)
    ++length; // magnitude in [2^length, 2^(length + 1))
  m.magnitude[std::size_t (context)].encode (coder, length);
  if (length == 0)
    return;
  coder.encode (m.top[length], ((magnitude >> (length - 1)) & 1u) != 0);
  if (length > 1)
  {
    const unsigned int low = length - 1, high = low > 16 ? low - 16 : 0;
    const std::uint64_t rest = magnitude & ((std::uint64_t{1} << low) - 1);
    if (high > 0)
      coder.encodeRaw (static_cast<std::uint32_t> (rest >> 16), high);
    coder.encodeRaw (static_cast<std::uint32_t> (rest & ((std::uint64_t{1} << (low - high)) - 1)), low - high);
  }
}

bool
decodeResidual (RangeDecoder& coder, ImageModels& m, int context, std::int64_t& r)
{
  r = 0;
  if (!coder.decode (m.zero[std::size_t (context)]))
    return true;
  const bool negative = coder.decode (m.sign[std::size_t (context)]);
  const std::uint32_t length = m.magnitude[std::size_t (context)].decode (coder);
  if (length > 30)
    return false; // beyond any image's levels
  std::uint64_t magnitude = std::uint64_t{1} << length;
  if (length > 0)
  {
    magnitude |= std::uint64_t{coder.decode (m.top[length])} << (length - 1);
    const unsigned int low = length - 1, high = low > 16 ? low - 16 : 0;
    if (high > 0)
      magnitude |= std::uint64_t{coder.decodeRaw (high)} << 16;
    if (low > 0)
      magnitude |= coder.decodeRaw (low - high);
  }
  r = negative ? -static_cast<std::int64_t> (magnitude) : static_cast<std::int64_t> (magnitude);
  return true;
}

} // namespace

/** \brief The range-coded pixels of \a index on the lattice of stride \a k. */
std::vector<std::uint8_t>
codePixels (const std::vector<std::int32_t>& index, std::uint32_t width, std::uint32_t height, std::uint32_t k)
{
  std::vector<std::uint8_t> out;
  RangeEncoder coder (out);
  ImageModels models;
  std::int64_t last = 0;
  for (std::uint32_t v = 0; v < height; ++v)
    for (std::uint32_t u = 0; u < width; ++u)
    {
      const PixelContext p = contextAt (index, width, k, u, v, last);
      const std::int32_t value = index[std::size_t (v) * width + u];
      coder.encode (models.valid[std::size_t (p.valid)], value >= 0);
      if (value < 0)
        continue;
      encodeResidual (coder, models, p.residual, value - p.prediction);
      last = value;
    }
  coder.finish ();
  return out;
}

/** \brief The range-coded pixels of codePixels read back. */
bool
decodePixels (const std::uint8_t* data, std::size_t size, std::uint32_t width, std::uint32_t height, std::uint32_t k,
              std::size_t levels, std::uint64_t points, std::vector<std::uint32_t>& pixels,
              std::vector<std::int32_t>& values, std::string& error)
{
  pixels.clear ();
  values.clear ();
  RangeDecoder coder (data, size);
  std::vector<std::int32_t> index (std::size_t (width) * height, -1);
  ImageModels models;
  std::int64_t last = 0;
  pixels.reserve (points);
  values.reserve (points);
  for (std::uint32_t v = 0; v < height; ++v)
  {
    if (coder.overrun () > 8)
    {
      error = "the depth image's pixels end early";
      return false;
    }
    for (std::uint32_t u = 0; u < width; ++u)
    {
      const PixelContext p = contextAt (index, width, k, u, v, last);
      if (!coder.decode (models.valid[std::size_t (p.valid)]))
        continue;
      std::int64_t residual = 0;
      const bool read = decodeResidual (coder, models, p.residual, residual);
      const std::int64_t value = p.prediction + residual;
      if (!read || value < 0 || value >= static_cast<std::int64_t> (levels) || pixels.size () == points ||
          coder.overrun () > 8)
      {
        error = "the depth image's pixels are corrupt";
        return false;
      }
      index[std::size_t (v) * width + u] = static_cast<std::int32_t> (value);
      last = value;
      pixels.push_back (v * width + u);
      values.push_back (static_cast<std::int32_t> (value));
    }
  }
  return true;
}

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
