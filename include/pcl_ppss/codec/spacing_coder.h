// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file spacing_coder.h
 * \brief The spacing chunk of a format-3 stream (docs/FORMAT.md, "Spacing chunk"): one target spacing
 * per base point, the local level schedule that both encoder and decoder interpolate
 * (refine::SpacingMap). Values are quarter-octave steps above a unit, range coded as differences.
 */
#pragma once

#include <pcl_ppss/codec/detail/range_coder.h>

#include <pcl_ppss/pcl_ppss_export.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace codec {

/** \brief Steps per octave of a coded spacing: a value is known within 2^(1/8) (9%). */
constexpr int spacing_steps_per_octave = 4;
/** \brief Bits of a step: 64 steps, 16 octaves (a density range of 2^32) above the unit. */
constexpr unsigned int spacing_step_bits = 6;

/** \brief Quantized spacings: value_k = unit x 2^(steps_k / spacing_steps_per_octave). */
struct SpacingCodes
{
  double unit = 0.0;
  std::vector<std::uint8_t> steps;
};

/** \brief The codes of \a spacing (values <= 0 or not finite take the smallest positive one's step;
 * all of them: unit 1). The unit is the smallest positive value. */
PCL_PPSS_EXPORT SpacingCodes quantizeSpacings (const std::vector<double>& spacing);

/** \brief The values the codes stand for (what the decoder sees; the encoder uses them too). */
PCL_PPSS_EXPORT std::vector<double> spacingValues (const SpacingCodes& codes);

/** \brief The chunk's payload: the unit (f64), then the range-coded step differences. */
PCL_PPSS_EXPORT std::vector<std::uint8_t>
encodeSpacingCodes (const SpacingCodes& codes, detail::ModelAdaptation adaptation = detail::ModelAdaptation::WarmUp);

/** \brief Reads \a count codes; false (\a error set) when the payload is short, the unit is not a finite
 * positive number or the coder reads past the end. */
PCL_PPSS_EXPORT bool decodeSpacingCodes (const std::uint8_t* payload, std::size_t size, std::size_t count,
                                         SpacingCodes& codes, std::string& error,
                                         detail::ModelAdaptation adaptation = detail::ModelAdaptation::WarmUp);

} // namespace codec
} // namespace pcl_ppss
