// SPDX-License-Identifier: BSD-3-Clause
// Clouds of parts far apart, and with far outliers: the bounding box's diagonal D dwarfs each part, so
// the error bound's grid (e D) would merge a part's base set into a few points. Each part must encode
// and decode at its own density, close to its surface.
#include <pcl_ppss/ppss_codec.h>

#include <pcl/kdtree/kdtree_flann.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <vector>

using namespace pcl_ppss;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

/** \a n points of a Fibonacci lattice on the sphere of \a radius about \a centre (even sampling). */
void
appendSphere (std::size_t n, double radius, const Eigen::Vector3d& centre, Cloud& cloud)
{
  const double golden = M_PI * (3.0 - std::sqrt (5.0));
  for (std::size_t i = 0; i < n; ++i)
  {
    const double z = 1.0 - 2.0 * (static_cast<double> (i) + 0.5) / static_cast<double> (n);
    const double r = std::sqrt (1.0 - z * z), phi = golden * static_cast<double> (i);
    const Eigen::Vector3d p = centre + radius * Eigen::Vector3d (r * std::cos (phi), r * std::sin (phi), z);
    cloud.push_back (
      pcl::PointXYZ (static_cast<float> (p.x ()), static_cast<float> (p.y ()), static_cast<float> (p.z ())));
  }
}

Cloud
encodeAndDecode (const Cloud& cloud, double error_bound, codec::CodecStatistics* statistics = nullptr)
{
  PPSSCodec<pcl::PointXYZ> encoder;
  encoder.setNumberOfThreads (2);
  encoder.setErrorBound (error_bound);
  std::ostringstream out;
  EXPECT_TRUE (encoder.encode (cloud, out)) << encoder.getErrorMessage ();
  if (statistics)
    *statistics = encoder.getStatistics ();
  PPSSCodec<pcl::PointXYZ> decoder;
  std::istringstream in (out.str ());
  Cloud decoded;
  EXPECT_TRUE (decoder.decode (in, decoded)) << decoder.getErrorMessage ();
  return decoded;
}

/** The decoded points within 2 radii of \a centre: how many, and the median of | |p - c| - radius |. */
struct PartFit
{
  std::size_t points = 0;
  double median_radial_error = 0.0;
};

PartFit
fitOfPart (const Cloud& decoded, const Eigen::Vector3d& centre, double radius)
{
  std::vector<double> errors;
  for (const auto& p : decoded)
  {
    const double r = (p.getVector3fMap ().cast<double> () - centre).norm ();
    if (r < 2.0 * radius)
      errors.push_back (std::abs (r - radius));
  }
  PartFit fit;
  fit.points = errors.size ();
  if (!errors.empty ())
  {
    std::nth_element (errors.begin (), errors.begin () + errors.size () / 2, errors.end ());
    fit.median_radial_error = errors[errors.size () / 2];
  }
  return fit;
}

} // namespace

TEST (FarParts, TwoSpheresTenThousandRadiiApartEachEncodeAtTheirOwnDensity)
{
  // e D is 0.1 here, the spheres' radius: a base grid of that step holds each sphere in a few cells.
  Cloud cloud;
  const Eigen::Vector3d a (0.0, 0.0, 0.0), b (1000.0, 0.0, 0.0);
  appendSphere (6000, 0.1, a, cloud);
  appendSphere (6000, 0.1, b, cloud);
  codec::CodecStatistics statistics;
  const Cloud decoded = encodeAndDecode (cloud, 1e-4, &statistics);
  EXPECT_LT (statistics.base_guaranteed_error, 0.01); // the base grid follows the parts, not D
  for (const auto& centre : {a, b})
  {
    const PartFit fit = fitOfPart (decoded, centre, 0.1);
    EXPECT_GT (fit.points, 0.85 * 6000) << centre.transpose ();
    EXPECT_LT (fit.points, 1.2 * 6000) << centre.transpose ();
    EXPECT_LT (fit.median_radial_error, 0.002) << centre.transpose (); // 2% of the radius
  }
}

TEST (FarParts, AFewFarOutliersLeaveTheSurfacesSchedule)
{
  // A sphere of 8,000 points and 12 stray points 100 to 1,000 radii away, as real scans carry; e D is
  // 2% of the radius. The stray points' distances (d_8) once set R's mean spacing 20x the sphere's.
  Cloud cloud;
  const Eigen::Vector3d centre (0.0, 0.0, 0.0);
  appendSphere (8000, 1.0, centre, cloud);
  std::mt19937_64 rng (5);
  std::uniform_real_distribution<double> far (100.0, 1000.0);
  for (int i = 0; i < 12; ++i)
    cloud.push_back (pcl::PointXYZ (static_cast<float> (i % 2 ? far (rng) : -far (rng)), static_cast<float> (far (rng)),
                                    static_cast<float> (i % 3 ? far (rng) : -far (rng))));
  const Cloud decoded = encodeAndDecode (cloud, 1e-5);
  const PartFit fit = fitOfPart (decoded, centre, 1.0);
  EXPECT_GT (fit.points, 0.85 * 8000);
  EXPECT_LT (fit.points, 1.2 * 8000);
  EXPECT_LT (fit.median_radial_error, 0.01);
}
