// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file analytic_surfaces.h
 * \brief Seeded samples of surfaces with known geometry, for the operator's tests.
 */
#pragma once

#include <pcl_ppss/mls/neighbourhood.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <random>

namespace pcl_ppss {
namespace test {

/** \brief Uniform double in [-1, 1) from the raw generator output (portable across libraries). */
inline double
symmetricUnit (std::mt19937_64& rng)
{
  return static_cast<double> (rng () >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

/** \brief A jittered grid of spacing \a s over [-extent, extent]^2, mapped by \a embed(u, v);
 * \a noise adds a uniform offset of that amplitude along \a normal_of(u, v). */
template <typename Embed, typename Normal>
mls::Neighbourhood
sampleParametric (double s, double extent, double noise, std::uint64_t seed, Embed embed, Normal normal_of)
{
  std::mt19937_64 rng (seed);
  mls::Neighbourhood out;
  const int steps = static_cast<int> (std::floor (extent / s));
  for (int i = -steps; i <= steps; ++i)
    for (int j = -steps; j <= steps; ++j)
    {
      const double u = (i + 0.3 * symmetricUnit (rng)) * s;
      const double v = (j + 0.3 * symmetricUnit (rng)) * s;
      const double offset = noise * symmetricUnit (rng);
      out.positions.push_back (embed (u, v) + offset * normal_of (u, v));
    }
  return out;
}

/** \brief The plane z = 0. */
inline mls::Neighbourhood
samplePlane (double s, double extent, double noise, std::uint64_t seed)
{
  return sampleParametric (
    s, extent, noise, seed, [] (double u, double v) { return Eigen::Vector3d (u, v, 0.0); },
    [] (double, double) { return Eigen::Vector3d::UnitZ (); });
}

/** \brief The sphere of radius R about the origin, near its north pole (arc-length parameters). */
inline mls::Neighbourhood
sampleSphereCap (double radius, double s, double extent, double noise, std::uint64_t seed)
{
  const auto direction = [radius] (double u, double v) {
    const double polar = std::sqrt (u * u + v * v) / radius;
    const double azimuth = std::atan2 (v, u);
    return Eigen::Vector3d (std::sin (polar) * std::cos (azimuth), std::sin (polar) * std::sin (azimuth),
                            std::cos (polar));
  };
  return sampleParametric (
    s, extent, noise, seed, [=] (double u, double v) { return Eigen::Vector3d (radius * direction (u, v)); },
    direction);
}

/** \brief The cylinder x^2 + z^2 = R^2 along the y axis, near (0, 0, R) (u = arc length). */
inline mls::Neighbourhood
sampleCylinder (double radius, double s, double extent, double noise, std::uint64_t seed)
{
  const auto normal = [radius] (double u, double) {
    return Eigen::Vector3d (std::sin (u / radius), 0.0, std::cos (u / radius));
  };
  return sampleParametric (
    s, extent, noise, seed,
    [=] (double u, double v) {
      return Eigen::Vector3d (radius * std::sin (u / radius), v, radius * std::cos (u / radius));
    },
    normal);
}

/** \brief The saddle z = (x^2 - y^2) / (2 a): principal curvatures +-1/a at the origin. */
inline mls::Neighbourhood
sampleSaddle (double a, double s, double extent, double noise, std::uint64_t seed)
{
  return sampleParametric (
    s, extent, noise, seed, [a] (double u, double v) { return Eigen::Vector3d (u, v, (u * u - v * v) / (2.0 * a)); },
    [a] (double u, double v) { return Eigen::Vector3d (-u / a, v / a, 1.0).normalized (); });
}

/** \brief Only the positions within \a radius of \a x (what a radius search would return). */
inline mls::Neighbourhood
within (const mls::Neighbourhood& all, const Eigen::Vector3d& x, double radius)
{
  mls::Neighbourhood out;
  for (const auto& p : all.positions)
    if ((p - x).squaredNorm () <= radius * radius)
      out.positions.push_back (p);
  return out;
}

} // namespace test
} // namespace pcl_ppss
