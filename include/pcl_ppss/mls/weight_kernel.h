// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file weight_kernel.h
 * \brief The weight theta of Eq. (1) and (2): the paper's Gaussian, or a compactly supported
 * polynomial of the same spread, which needs no exp and gathers two thirds of the neighbours.
 */
#pragma once

#include <pcl_ppss/mls/gaussian_weight.h>

#include <Eigen/Core>

namespace pcl_ppss {
namespace mls {

/** \brief Which smooth, decreasing theta weighs the neighbours (the paper allows any). */
enum class WeightKernel
{
  /** theta(d) = exp(-d^2 / h^2), cut at MLSParameters::cutoff x h (format-1 streams). */
  Gaussian,
  /** theta(d) = (1 - d^2 / (6 h^2))^4 within sqrt(6) h, 0 beyond: C^2 at its support's edge, the
   * Gaussian's second moment (the mean of d^2 over the plane is h^2 for both), polynomial
   * arithmetic only. The default. */
  Compact
};

/** \brief Support of the compact kernel, squared, in units of h^2: (k + 2) for the exponent k = 4,
 * which matches the Gaussian's second moment. */
constexpr double compact_support2 = 6.0;

/** \brief The compact kernel's support radius in units of h: sqrt(6). */
constexpr double compact_support = 2.449489742783178098;

/** \brief theta and its first two derivatives in s = d^2 / h^2. */
struct KernelValue
{
  double w = 0.0;   ///< theta(s)
  double dw = 0.0;  ///< d theta / ds
  double ddw = 0.0; ///< d^2 theta / ds^2
};

/** \brief The compact theta for s = d^2 / h^2 (zero outside the support). */
inline double
compactWeight (double s)
{
  if (!(s < compact_support2))
    return 0.0;
  const double x = 1.0 - s * (1.0 / compact_support2);
  const double x2 = x * x;
  return x2 * x2;
}

/** \brief max(v, 0) for a double or, elementwise, for an Eigen array. */
inline double
nonNegative (double v)
{
  return v > 0.0 ? v : 0.0;
}
template <typename Derived>
auto
nonNegative (const Eigen::ArrayBase<Derived>& v)
{
  return v.max (0.0);
}

/** \brief The compact theta = x^4, x = max(1 - s/6, 0), and its s-derivatives, for one s (double) or
 * several at once (an Eigen array, as the operator's two-lane sums use): zero outside the support.
 * The one definition of the kernel's arithmetic in the operator. */
template <typename S>
inline void
compactWeightDerivatives (const S& s, S& w, S& dw, S& ddw)
{
  constexpr double inv = 1.0 / compact_support2;
  const S x = nonNegative (1.0 - s * inv);
  const S x2 = x * x;
  w = x2 * x2;
  dw = (-4.0 * inv) * x2 * x;
  ddw = (12.0 * inv * inv) * x2;
}

/** \brief compactWeightDerivatives' theta alone (the polynomial fit needs no derivative). */
template <typename S>
inline S
compactWeightOf (const S& s)
{
  const S x = nonNegative (1.0 - s * (1.0 / compact_support2));
  const S x2 = x * x;
  return x2 * x2;
}

/** \brief The compact theta with its derivatives in s, as a value (zero outside the support). */
inline KernelValue
compactWeightDerivatives (double s)
{
  KernelValue k;
  compactWeightDerivatives (s, k.w, k.dw, k.ddw);
  return k;
}

/** \brief theta of \a kernel for s = d^2 / h^2. */
inline double
kernelWeight (WeightKernel kernel, double s)
{
  return kernel == WeightKernel::Compact ? compactWeight (s) : gaussianWeight (s);
}

/** \brief Short lower-case name of a kernel (for tools and messages). */
inline const char*
toString (WeightKernel kernel)
{
  return kernel == WeightKernel::Compact ? "compact" : "gaussian";
}

} // namespace mls
} // namespace pcl_ppss
