// SPDX-License-Identifier: BSD-3-Clause
// A program that uses an installed pcl_ppss as a user would: find_package(pcl_ppss), link
// pcl_ppss::pcl_ppss, include the public headers. It projects points of noise-free samples of a
// plane and a sphere onto their MLS surfaces, builds a progressive hierarchy of the sphere (base set,
// two levels displaced towards the sample; filtered by level gains; refined in a box only), and
// checks the results against the analytic surfaces.
// Exit status 0 when every check passes.
#include <pcl_ppss/mls/mls_projection.h>
#include <pcl_ppss/mls_smoothing.h>
#include <pcl_ppss/ppss_base_sampler.h>
#include <pcl_ppss/ppss_refiner.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace {

constexpr double pi = 3.14159265358979323846;
int failures = 0;

void
check (bool ok, const char* what, double value, double limit)
{
  std::printf ("  %-52s %.3e (limit %.1e) %s\n", what, value, limit, ok ? "ok" : "FAILED");
  if (!ok)
    ++failures;
}

/** Fibonacci points on the sphere of radius \a radius about the origin: even, deterministic. */
pcl::PointCloud<pcl::PointXYZ>
makeSphere (int count, double radius)
{
  pcl::PointCloud<pcl::PointXYZ> cloud;
  const double golden_angle = pi * (3.0 - std::sqrt (5.0));
  for (int i = 0; i < count; ++i)
  {
    const double z = 1.0 - (2.0 * i + 1.0) / count;
    const double rho = std::sqrt (1.0 - z * z);
    const double phi = golden_angle * i;
    cloud.push_back (pcl::PointXYZ (static_cast<float> (radius * rho * std::cos (phi)),
                                    static_cast<float> (radius * rho * std::sin (phi)),
                                    static_cast<float> (radius * z)));
  }
  return cloud;
}

/** Every point of \a cloud within \a radius of \a r, as the projection operator takes them. */
pcl_ppss::mls::Neighbourhood
neighboursOf (const pcl::PointCloud<pcl::PointXYZ>& cloud, const Eigen::Vector3d& r, double radius)
{
  pcl_ppss::mls::Neighbourhood out;
  for (const auto& p : cloud)
  {
    const Eigen::Vector3d x (p.x, p.y, p.z);
    if ((x - r).norm () <= radius)
      out.positions.push_back (x);
  }
  return out;
}

/** mls::projectPoint on the plane z = 0: a query above it lands on it, with normal +-z. */
void
checkPlaneProjection ()
{
  std::printf ("projectPoint on the plane z = 0\n");
  pcl_ppss::mls::Neighbourhood neighbours;
  const double spacing = 0.1;
  for (int i = -10; i <= 10; ++i)
    for (int j = -10; j <= 10; ++j)
      neighbours.positions.emplace_back (spacing * i, spacing * j, 0.0);
  pcl_ppss::mls::MLSParameters params;
  params.h = 2.0 * spacing;
  const Eigen::Vector3d r (0.03, -0.02, 0.05);
  const auto result = pcl_ppss::mls::projectPoint (r, neighbours, params);
  check (result.valid (), "status valid", result.valid () ? 0.0 : 1.0, 0.5);
  check (std::abs (result.point.z ()) < 1e-9, "|z| of the projection", std::abs (result.point.z ()), 1e-9);
  const double tangential = (result.point.head<2> () - r.head<2> ()).norm ();
  check (tangential < 1e-9, "tangential drift", tangential, 1e-9);
  const double normal_error = 1.0 - std::abs (result.geometry.normal.z ());
  check (normal_error < 1e-9, "1 - |n . z|", normal_error, 1e-9);
}

/** mls::projectPoint on a sphere: queries off the surface land on it, with radial normals. */
void
checkSphereProjection (const pcl::PointCloud<pcl::PointXYZ>& sphere, double radius, double h)
{
  std::printf ("projectPoint on the sphere of radius %.1f\n", radius);
  pcl_ppss::mls::MLSParameters params;
  params.h = h;
  double worst_distance = 0.0;
  double worst_normal = 0.0;
  int invalid = 0;
  const double offsets[] = {-0.03, 0.0, 0.04};
  for (int k = 0; k < 60; ++k)
  {
    // Directions not on the sample points: a second Fibonacci set, rotated.
    const double z = 1.0 - (2.0 * k + 1.0) / 60.0;
    const double rho = std::sqrt (1.0 - z * z);
    const double phi = 2.0 + 2.39996322972865332 * k;
    const Eigen::Vector3d direction (rho * std::cos (phi), rho * std::sin (phi), z);
    for (const double offset : offsets)
    {
      const Eigen::Vector3d r = (radius + offset) * direction;
      const auto neighbours = neighboursOf (sphere, r, params.searchRadius ());
      const auto result = pcl_ppss::mls::projectPoint (r, neighbours, params, 0.0, r);
      if (!result.valid ())
      {
        ++invalid;
        continue;
      }
      worst_distance = std::max (worst_distance, std::abs (result.point.norm () - radius));
      worst_normal = std::max (worst_normal, 1.0 - result.geometry.normal.dot (result.point.normalized ()));
    }
  }
  check (invalid == 0, "invalid projections", invalid, 0.5);
  check (worst_distance < 1e-3 * radius, "max | |MLS(r)| - R |", worst_distance, 1e-3 * radius);
  check (worst_normal < 1e-3, "max 1 - n . radial (oriented outwards)", worst_normal, 1e-3);
}

/** MLSSmoothing<PointXYZ, PointNormal> over the whole sphere sample. */
void
checkSmoothing (const pcl::PointCloud<pcl::PointXYZ>& sphere, double radius, double h)
{
  std::printf ("MLSSmoothing<PointXYZ, PointNormal> on the sphere\n");
  pcl_ppss::MLSSmoothing<pcl::PointXYZ, pcl::PointNormal> smoothing;
  smoothing.setInputCloud (sphere.makeShared ());
  smoothing.setGaussianWidth (h);
  pcl::PointCloud<pcl::PointNormal> output;
  smoothing.process (output);
  const double missing = static_cast<double> (sphere.size ()) - static_cast<double> (output.size ());
  check (output.size () == sphere.size (), "input points without output", missing, 0.5);
  check (smoothing.getUsedGaussianWidth () == h, "|used h - h|", std::abs (smoothing.getUsedGaussianWidth () - h), 0.0);
  double worst_distance = 0.0;
  double worst_normal = 0.0;
  for (const auto& p : output)
  {
    const Eigen::Vector3d x (p.x, p.y, p.z);
    const Eigen::Vector3d n (p.normal_x, p.normal_y, p.normal_z);
    worst_distance = std::max (worst_distance, std::abs (x.norm () - radius));
    worst_normal = std::max (worst_normal, 1.0 - std::abs (n.dot (x.normalized ())));
  }
  check (!output.empty () && worst_distance < 1e-3 * radius, "max | |p| - R |", worst_distance, 1e-3 * radius);
  check (!output.empty () && worst_normal < 1e-3, "max 1 - |n . radial|", worst_normal, 1e-3);
}

/** PPSSBaseSampler then PPSSRefiner with the sphere sample as reference, as a PCL pipeline. */
void
checkHierarchy (const pcl::PointCloud<pcl::PointXYZ>& sphere, double radius)
{
  std::printf ("PPSSBaseSampler + PPSSRefiner<PointXYZ, PointNormal> on the sphere\n");
  const auto reference = sphere.makeShared ();
  pcl_ppss::PPSSBaseSampler<pcl::PointXYZ> sampler;
  sampler.setInputCloud (reference);
  auto base = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  sampler.filter (*base);
  const double fraction = static_cast<double> (base->size ()) / static_cast<double> (sphere.size ());
  check (fraction > 0.02 && fraction < 0.08, "base set fraction of the sample", fraction, 0.08);
  pcl_ppss::PPSSRefiner<pcl::PointXYZ, pcl::PointNormal> refiner;
  refiner.setInputCloud (base);
  refiner.setReferenceCloud (reference);
  refiner.setNumberOfLevels (2);
  pcl::PointCloud<pcl::PointNormal> output;
  refiner.process (output);
  const auto& hierarchy = refiner.getHierarchy ();
  const double growth = hierarchy.levelCount () == 3 ? static_cast<double> (hierarchy.prefixSize (2)) /
                                                         static_cast<double> (hierarchy.prefixSize (1))
                                                     : 0.0;
  check (growth > 3.0, "growth of the last level (rho halved)", growth, 3.0);
  double worst_distance = 0.0;
  for (const auto& p : output)
    worst_distance = std::max (worst_distance, std::abs (Eigen::Vector3d (p.x, p.y, p.z).norm () - radius));
  check (!output.empty () && worst_distance < 5e-4 * radius, "max | |p| - R | over all levels", worst_distance,
         5e-4 * radius);
}

/** The stages on the same sphere: zero gains (the plain upsampling stays on the sphere as well) and
 * a region of interest (the upper cap only refined). */
void
checkStages (const pcl::PointCloud<pcl::PointXYZ>& sphere, double radius)
{
  std::printf ("PPSSRefiner level gains and target spacing on the sphere\n");
  const auto reference = sphere.makeShared ();
  pcl_ppss::PPSSBaseSampler<pcl::PointXYZ> sampler;
  sampler.setInputCloud (reference);
  auto base = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  sampler.filter (*base);
  pcl_ppss::PPSSRefiner<pcl::PointXYZ, pcl::PointNormal> refiner;
  refiner.setInputCloud (base);
  refiner.setReferenceCloud (reference);
  refiner.setNumberOfLevels (2);
  refiner.setLevelGains ({0.0, 0.0});
  pcl::PointCloud<pcl::PointNormal> smooth;
  refiner.process (smooth);
  double worst = 0.0;
  for (const auto& p : smooth)
    worst = std::max (worst, std::abs (Eigen::Vector3d (p.x, p.y, p.z).norm () - radius));
  // Zero gains leave the base set's MLS surface: width h_0 = 2 base spacings, about 0.6 R here, so
  // the sphere shrinks by several percent (the plain result stays within 5e-4 R, above).
  check (!smooth.empty () && worst < 0.1 * radius, "gains 0, 0: max | |p| - R |", worst, 0.1 * radius);
  refiner.setLevelGains ({});
  refiner.setTargetSpacing (pcl_ppss::refine::boxSpacing ({-2.0, -2.0, 0.5}, {2.0, 2.0, 2.0}, 0.0, 0.0));
  pcl::PointCloud<pcl::PointNormal> cap;
  refiner.process (cap);
  std::size_t below = 0;
  for (std::size_t i = base->size (); i < cap.size (); ++i)
    below += cap[i].z < 0.4f ? 1 : 0;
  check (cap.size () > base->size () && below == 0, "points inserted outside the box", static_cast<double> (below),
         0.5);
}

} // namespace

int
main ()
{
  const double radius = 1.0;
  const auto sphere = makeSphere (3000, radius);
  // Mean spacing of 3000 points on the unit sphere: sqrt(4 pi / 3000) = 0.065; h = 2.5 spacings.
  const double h = 0.16;
  checkPlaneProjection ();
  checkSphereProjection (sphere, radius, h);
  checkSmoothing (sphere, radius, h);
  checkHierarchy (sphere, radius);
  checkStages (sphere, radius);
  if (failures != 0)
  {
    std::printf ("ppss_downstream: %d check(s) FAILED\n", failures);
    return EXIT_FAILURE;
  }
  std::printf ("ppss_downstream: all checks passed\n");
  return EXIT_SUCCESS;
}
