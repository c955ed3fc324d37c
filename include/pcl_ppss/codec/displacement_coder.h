// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file displacement_coder.h
 * \brief The quantized displacements of one level (Sec. 5): a mid-tread uniform quantizer and an
 * adaptive, context-modelled binarization for the range coder. The contexts use only what the decoder
 * has before the symbol: the local mean curvature of S_{P_i} (times h_i) here, and the coded
 * neighbours' residuals (DisplacementPredictor).
 */
#pragma once

#include <pcl_ppss/codec/detail/range_coder.h>
#include <pcl_ppss/pcl_ppss_export.h>

#include <array>
#include <cstdint>
#include <vector>

namespace pcl_ppss {
namespace codec {

/** \brief Mid-tread uniform quantizer: k = round(delta / step), value k * step; |error| <= step / 2. */
struct DisplacementQuantizer
{
  double step = 1.0;
  std::int64_t index (double delta) const;
  double value (std::int64_t k) const { return static_cast<double> (k) * step; }
};

/** \brief Largest |k| of a quantized displacement (the quantizer clamps to it). */
constexpr std::int64_t max_quantized_magnitude = (std::int64_t{1} << 28) - 1;
/** \brief Largest magnitude the symbol coder codes (a residual k - prediction: up to 2 x the above). */
constexpr std::int64_t max_coded_magnitude = (std::int64_t{1} << 30) - 1;

/** \brief One coded symbol: a quantized displacement (or its residual after prediction), or "this
 * point is left out". */
struct CodedDisplacement
{
  bool skip = false;
  std::int64_t k = 0;
  bool operator== (const CodedDisplacement& o) const { return skip == o.skip && (skip || k == o.k); }
};

/** \brief Which models a symbol uses. */
struct DisplacementContext
{
  unsigned int activity = 0;  ///< class of the expected magnitude (0..activity_classes - 1)
  unsigned int curvature = 0; ///< |kappa h| class (0..curvature_classes - 1)
  unsigned int bend = 1;      ///< sign class of kappa: 0 negative, 1 flat, 2 positive
};

/** \brief How the contexts are formed; ContextMode::PerLevel is the paper's one model per level. */
enum class ContextMode : std::uint8_t
{
  PerLevel = 0,     ///< every symbol of a level with the same models, no prediction (the paper)
  Neighbourhood = 1 ///< predicted from coded neighbours, contexts from their residuals and the curvature (default)
};

/** \brief The curvature classes of the next symbol's context (activity 0; DisplacementPredictor sets
 * it from the neighbours); all zero in ContextMode::PerLevel. */
PCL_PPSS_EXPORT DisplacementContext makeDisplacementContext (ContextMode mode, double mean_curvature_times_h);

/** \brief The adaptive models of one level; encoder and decoder each hold one and start it fresh. */
class PCL_PPSS_EXPORT DisplacementModels
{
public:
  static constexpr unsigned int activity_classes = 24;
  static constexpr unsigned int curvature_classes = 5;
  static constexpr unsigned int magnitude_classes = 31; ///< bit lengths 1..30 of |k| (31: invalid)

  explicit DisplacementModels (detail::ModelAdaptation adaptation = detail::ModelAdaptation::WarmUp);

  void encode (detail::RangeEncoder& encoder, const DisplacementContext& context, const CodedDisplacement& symbol);
  /** \brief Fails (returns false) only on a magnitude class outside the format. */
  bool decode (detail::RangeDecoder& decoder, const DisplacementContext& context, CodedDisplacement& symbol);

private:
  std::array<detail::AdaptiveBit, 2> skip_;
  std::array<detail::AdaptiveBit, activity_classes * curvature_classes> zero_;
  std::array<detail::AdaptiveBit, 3 * 3> sign_;
  std::array<detail::AdaptiveBit, activity_classes * magnitude_classes> magnitude_class_;
  std::array<detail::AdaptiveBit, magnitude_classes * 2> mantissa_top_;
  int previous_sign_ = 1; ///< 0 negative, 1 none yet / zero, 2 positive
};

namespace detail {

/** \brief |k| as an unsigned magnitude (a quantized displacement's size, for its bucket and its context). */
inline std::uint64_t
magnitudeOf (std::int64_t k)
{
  return static_cast<std::uint64_t> (k < 0 ? -k : k);
}

} // namespace detail

} // namespace codec
} // namespace pcl_ppss
