// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file synthetic_surface.h
 * \brief The benchmarks' synthetic surface: the height field z = a sin(x / L) cos(y / L) over
 * [0, 1]^2, sampled on a seeded jittered grid (shared by mls_bench and hierarchy_bench).
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>

namespace pcl_ppss_bench {

/** \brief The synthetic surface z = a sin(x / L) cos(y / L) over [0, 1]^2 (about 3.2 periods per
 * side; slopes up to a / L = 0.4, radius of curvature at least L^2 / a = 0.125). */
struct HeightField
{
  double amplitude = 0.02;
  double length = 0.05;

  double value (double x, double y) const { return amplitude * std::sin (x / length) * std::cos (y / length); }

  /** \brief Distance from p to the surface to first order: |z - f(x, y)| / sqrt (1 + |grad f|^2). */
  double distance (const Eigen::Vector3d& p) const
  {
    const double u = p.x () / length;
    const double v = p.y () / length;
    const double fx = amplitude / length * std::cos (u) * std::cos (v);
    const double fy = -amplitude / length * std::sin (u) * std::sin (v);
    return std::abs (p.z () - value (p.x (), p.y ())) / std::sqrt (1.0 + fx * fx + fy * fy);
  }

  /** \brief Euclidean distance from p to the closest surface point (u, v, f(u, v)): \a steps Newton
   * steps on the squared distance over (u, v), started at (p.x, p.y). Near the surface (distances far
   * below the radius of curvature) the Hessian is positive definite and 4 steps reach double precision. */
  double closestDistance (const Eigen::Vector3d& p, int steps = 4) const
  {
    const double a = amplitude;
    const double l = length;
    double u = p.x ();
    double v = p.y ();
    for (int step = 0; step < steps; ++step)
    {
      const double su = std::sin (u / l), cu = std::cos (u / l);
      const double sv = std::sin (v / l), cv = std::cos (v / l);
      const double f = a * su * cv;
      const double fu = a / l * cu * cv, fv = -a / l * su * sv;
      const double fuu = -f / (l * l), fvv = -f / (l * l), fuv = -a / (l * l) * cu * sv;
      const double r = f - p.z ();
      const double gu = (u - p.x ()) + r * fu;
      const double gv = (v - p.y ()) + r * fv;
      const double huu = 1.0 + fu * fu + r * fuu;
      const double hvv = 1.0 + fv * fv + r * fvv;
      const double huv = fu * fv + r * fuv;
      const double det = huu * hvv - huv * huv;
      if (!(det > 0.0))
        break;
      u -= (hvv * gu - huv * gv) / det;
      v -= (huu * gv - huv * gu) / det;
    }
    return (p - Eigen::Vector3d (u, v, value (u, v))).norm ();
  }
};

/** \brief Uniform double in [0, 1) from the top 53 bits (the same on every platform, unlike
 * std::uniform_real_distribution). */
inline double
uniform01 (std::mt19937_64& rng)
{
  return static_cast<double> (rng () >> 11) * 0x1.0p-53;
}

/** \brief Columns of the jittered grid holding \a points points. */
inline std::size_t
gridColumns (std::size_t points)
{
  return static_cast<std::size_t> (std::ceil (std::sqrt (static_cast<double> (points))));
}

/** \brief \a points samples of the height field on a jittered grid of spacing s = 1 / columns
 * (each sample moved by up to 0.3 s along x and y from its cell centre), rows filled in order,
 * with Gaussian z noise of standard deviation noise * s (Box-Muller). Deterministic in \a seed. */
inline void
generateSynthetic (std::size_t points, double noise, unsigned int seed, pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  const HeightField field;
  const std::size_t columns = gridColumns (points);
  const double s = 1.0 / static_cast<double> (columns);
  const double two_pi = 6.283185307179586476925;
  std::mt19937_64 rng (seed);
  cloud.resize (points);
  for (std::size_t k = 0; k < points; ++k)
  {
    const double i = static_cast<double> (k % columns);
    const double j = static_cast<double> (k / columns);
    const double x = (i + 0.5 + 0.6 * (uniform01 (rng) - 0.5)) * s;
    const double y = (j + 0.5 + 0.6 * (uniform01 (rng) - 0.5)) * s;
    const double u1 = 1.0 - uniform01 (rng); // in (0, 1]
    const double u2 = uniform01 (rng);
    const double gauss = std::sqrt (-2.0 * std::log (u1)) * std::cos (two_pi * u2);
    cloud[k].x = static_cast<float> (x);
    cloud[k].y = static_cast<float> (y);
    cloud[k].z = static_cast<float> (field.value (x, y) + noise * s * gauss);
  }
  cloud.width = static_cast<std::uint32_t> (points);
  cloud.height = 1;
  cloud.is_dense = true;
}

} // namespace pcl_ppss_bench
