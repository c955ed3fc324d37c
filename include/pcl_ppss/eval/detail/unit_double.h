// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <random>

namespace pcl_ppss {
namespace eval {
namespace detail {

/** \brief A double in [0, 1) from the top 53 bits of one raw draw: the same on every standard library
 * (std::uniform_real_distribution's algorithm is implementation-defined). */
inline double
unitDouble (std::mt19937_64& rng)
{
  return static_cast<double> (rng () >> 11) * 0x1.0p-53;
}

} // namespace detail
} // namespace eval
} // namespace pcl_ppss
