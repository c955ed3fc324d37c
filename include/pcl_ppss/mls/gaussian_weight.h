// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file gaussian_weight.h
 * \brief theta(d) = exp(-d^2 / h^2), the weight of Eq. (1) and (2), computed the same way everywhere.
 */
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace pcl_ppss {
namespace mls {

/** \brief exp(x) for x <= 0, from IEEE additions and multiplications only.
 *
 * The projection operator's output must not depend on the machine: libm's exp is not correctly
 * rounded and picks different code paths on different CPUs (with and without FMA), so the encoder
 * and a decoder elsewhere could disagree in the last bit. This one is a Cody-Waite reduction
 * x = k ln2 + r, |r| <= ln2 / 2, and a degree-13 Taylor polynomial for exp(r) (truncation error
 * below 5e-18), scaled by 2^k through the exponent bits. Relative error below 1e-15 (tested
 * against std::exp). Returns 0 below -708 (where exp underflows towards subnormals) and for NaN.
 */
inline double
expNonPositive (double x)
{
  if (!(x > -708.0))
    return 0.0;
  if (x > 0.0)
    x = 0.0; // the weights' argument is never positive; clamp rounding noise
  constexpr double log2e = 1.4426950408889634074;
  // ln 2 split so that k * ln2_hi is exact for |k| < 2^20 (fdlibm's constants).
  constexpr double ln2_hi = 6.93147180369123816490e-01;
  constexpr double ln2_lo = 1.90821492927058770002e-10;
  const double k = std::floor (x * log2e + 0.5);
  const double r = (x - k * ln2_hi) - k * ln2_lo;
  // exp(r) = sum r^i / i!, i = 0..13, by Horner.
  double p = 1.0 / 6227020800.0;
  p = p * r + 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  // 2^k for k in [-1022, 0]: the biased exponent k + 1023 in bits 52..62.
  const std::uint64_t bits = static_cast<std::uint64_t> (static_cast<std::int64_t> (k) + 1023) << 52;
  double scale;
  std::memcpy (&scale, &bits, sizeof scale);
  return p * scale;
}

/** \brief theta for a squared distance already divided by h^2: exp(-d^2 / h^2) (Eq. 1, 2). */
inline double
gaussianWeight (double squared_distance_over_h2)
{
  return expNonPositive (-squared_distance_over_h2);
}

} // namespace mls
} // namespace pcl_ppss
