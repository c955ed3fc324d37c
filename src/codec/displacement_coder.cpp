// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/displacement_coder.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace pcl_ppss {
namespace codec {

using detail::RangeDecoder;
using detail::RangeEncoder;

namespace {

using detail::magnitudeOf;

unsigned int
bitLength (std::uint64_t v)
{
  unsigned int n = 0;
  while (v != 0)
  {
    ++n;
    v >>= 1;
  }
  return n;
}

} // namespace

std::int64_t
DisplacementQuantizer::index (double delta) const
{
  const double k = std::round (delta / step);
  const double limit = static_cast<double> (max_quantized_magnitude);
  return static_cast<std::int64_t> (std::min (std::max (k, -limit), limit));
}

DisplacementContext
makeDisplacementContext (ContextMode mode, double mean_curvature_times_h)
{
  DisplacementContext context;
  if (mode == ContextMode::PerLevel)
    return context;
  const double bend = std::isfinite (mean_curvature_times_h) ? mean_curvature_times_h : 0.0;
  const double magnitude = std::abs (bend);
  context.curvature = magnitude < 0.02 ? 0 : magnitude < 0.05 ? 1 : magnitude < 0.1 ? 2 : magnitude < 0.2 ? 3 : 4;
  context.bend = magnitude < 0.02 ? 1 : (bend < 0.0 ? 0 : 2);
  return context;
}

DisplacementModels::DisplacementModels (detail::ModelAdaptation adaptation)
  : skip_ (detail::adaptiveBits<2> (adaptation)),
    zero_ (detail::adaptiveBits<activity_classes * curvature_classes> (adaptation)),
    sign_ (detail::adaptiveBits<3 * 3> (adaptation)),
    magnitude_class_ (detail::adaptiveBits<activity_classes * magnitude_classes> (adaptation)),
    mantissa_top_ (detail::adaptiveBits<magnitude_classes * 2> (adaptation))
{}

void
DisplacementModels::encode (RangeEncoder& encoder, const DisplacementContext& context, const CodedDisplacement& symbol)
{
  encoder.encode (skip_[context.activity == 0 ? 0 : 1], symbol.skip);
  if (symbol.skip)
    return;
  const std::uint64_t magnitude = std::min<std::uint64_t> (magnitudeOf (symbol.k), max_coded_magnitude);
  encoder.encode (zero_[context.activity * curvature_classes + context.curvature], magnitude == 0);
  if (magnitude == 0)
  {
    previous_sign_ = 1;
    return;
  }
  const bool negative = symbol.k < 0;
  encoder.encode (sign_[context.bend * 3 + static_cast<unsigned int> (previous_sign_)], negative);
  previous_sign_ = negative ? 0 : 2;
  // Bit length (1..30) in unary, then the bits below the leading one (the first adaptively).
  const unsigned int length = bitLength (magnitude);
  for (unsigned int j = 1; j < magnitude_classes; ++j)
  {
    const bool longer = length > j;
    encoder.encode (magnitude_class_[context.activity * magnitude_classes + j], longer);
    if (!longer)
      break;
  }
  if (length >= 2)
  {
    const unsigned int below = length - 1;
    const bool top = ((magnitude >> (below - 1)) & 1u) != 0;
    encoder.encode (mantissa_top_[length * 2 + (context.curvature >= 3 ? 1 : 0)], top);
    if (below >= 2)
      encoder.encodeRaw (static_cast<std::uint32_t> (magnitude & ((std::uint64_t{1} << (below - 1)) - 1)), below - 1);
  }
}

bool
DisplacementModels::decode (RangeDecoder& decoder, const DisplacementContext& context, CodedDisplacement& symbol)
{
  symbol = CodedDisplacement ();
  if (decoder.decode (skip_[context.activity == 0 ? 0 : 1]))
  {
    symbol.skip = true;
    return true;
  }
  if (decoder.decode (zero_[context.activity * curvature_classes + context.curvature]))
  {
    previous_sign_ = 1;
    return true;
  }
  const bool negative = decoder.decode (sign_[context.bend * 3 + static_cast<unsigned int> (previous_sign_)]);
  previous_sign_ = negative ? 0 : 2;
  unsigned int length = 1;
  while (length < magnitude_classes && decoder.decode (magnitude_class_[context.activity * magnitude_classes + length]))
    ++length;
  if (length >= magnitude_classes)
    return false; // 31 bits: beyond max_coded_magnitude, never written
  std::uint64_t magnitude = 1;
  if (length >= 2)
  {
    const unsigned int below = length - 1;
    const bool top = decoder.decode (mantissa_top_[length * 2 + (context.curvature >= 3 ? 1 : 0)]);
    magnitude = (magnitude << 1) | (top ? 1u : 0u);
    if (below >= 2)
      magnitude = (magnitude << (below - 1)) | decoder.decodeRaw (below - 1);
  }
  symbol.k = negative ? -static_cast<std::int64_t> (magnitude) : static_cast<std::int64_t> (magnitude);
  return true;
}

} // namespace codec
} // namespace pcl_ppss
