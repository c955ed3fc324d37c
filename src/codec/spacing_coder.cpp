// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/detail/byte_io.h>
#include <pcl_ppss/codec/detail/range_coder.h>
#include <pcl_ppss/codec/spacing_coder.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl_ppss {
namespace codec {

using detail::BitTreeModel;
using detail::ByteReader;
using detail::ByteWriter;
using detail::RangeDecoder;
using detail::RangeEncoder;

namespace {

constexpr std::uint32_t step_mask = (1u << spacing_step_bits) - 1u;

} // namespace

SpacingCodes
quantizeSpacings (const std::vector<double>& spacing)
{
  SpacingCodes codes;
  double smallest = std::numeric_limits<double>::infinity ();
  for (const double s : spacing)
    if (s > 0.0 && std::isfinite (s))
      smallest = std::min (smallest, s);
  codes.unit = std::isfinite (smallest) ? smallest : 1.0;
  codes.steps.reserve (spacing.size ());
  for (const double s : spacing)
  {
    double step = 0.0;
    if (s > 0.0 && std::isfinite (s))
      step = std::round (spacing_steps_per_octave * std::log2 (s / codes.unit));
    codes.steps.push_back (static_cast<std::uint8_t> (std::clamp (step, 0.0, double (step_mask))));
  }
  return codes;
}

std::vector<double>
spacingValues (const SpacingCodes& codes)
{
  std::vector<double> values;
  values.reserve (codes.steps.size ());
  for (const std::uint8_t step : codes.steps)
    values.push_back (codes.unit * std::exp2 (static_cast<double> (step) / spacing_steps_per_octave));
  return values;
}

std::vector<std::uint8_t>
encodeSpacingCodes (const SpacingCodes& codes, detail::ModelAdaptation adaptation)
{
  std::vector<std::uint8_t> payload;
  ByteWriter (payload).f64 (codes.unit);
  std::vector<std::uint8_t> coded;
  RangeEncoder encoder (coded);
  BitTreeModel differences (spacing_step_bits, adaptation);
  std::uint32_t previous = 0;
  for (const std::uint8_t step : codes.steps)
  {
    differences.encode (encoder, (step - previous) & step_mask);
    previous = step;
  }
  encoder.finish ();
  payload.insert (payload.end (), coded.begin (), coded.end ());
  return payload;
}

bool
decodeSpacingCodes (const std::uint8_t* payload, std::size_t size, std::size_t count, SpacingCodes& codes,
                    std::string& error, detail::ModelAdaptation adaptation)
{
  codes = SpacingCodes ();
  ByteReader reader (payload, size);
  if (!reader.f64 (codes.unit) || !(codes.unit > 0.0) || !std::isfinite (codes.unit))
  {
    error = "the spacing chunk has no valid unit";
    return false;
  }
  constexpr std::size_t unit_bytes = 8;
  RangeDecoder decoder (payload + unit_bytes, size - unit_bytes);
  BitTreeModel differences (spacing_step_bits, adaptation);
  codes.steps.resize (count);
  std::uint32_t previous = 0;
  for (std::size_t k = 0; k < count; ++k)
  {
    previous = (previous + differences.decode (decoder)) & step_mask;
    codes.steps[k] = static_cast<std::uint8_t> (previous);
    if (decoder.overrun () > 0)
    {
      error = "the spacing chunk is corrupt (it codes fewer spacings than the base set has points)";
      return false;
    }
  }
  return true;
}

} // namespace codec
} // namespace pcl_ppss
