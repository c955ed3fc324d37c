// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/eval/attribute_psnr.h>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <limits>

namespace pcl_ppss {
namespace eval {

namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr
cloudOf (const std::vector<Eigen::Vector3d>& positions)
{
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  cloud->reserve (positions.size ());
  for (const auto& p : positions)
    cloud->push_back (
      pcl::PointXYZ (static_cast<float> (p.x ()), static_cast<float> (p.y ()), static_cast<float> (p.z ())));
  return cloud;
}

/** Mean squared attribute difference per channel, from each point of \a from to its nearest in \a to. */
std::vector<double>
nearestNeighbourMse (const AttributedPoints& from, const AttributedPoints& to)
{
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (cloudOf (to.positions));
  const auto queries = cloudOf (from.positions);
  std::vector<double> sums (from.channels, 0.0);
  pcl::Indices nearest (1);
  std::vector<float> d2 (1);
  for (std::size_t i = 0; i < from.positions.size (); ++i)
  {
    if (tree.nearestKSearch ((*queries)[i], 1, nearest, d2) < 1)
      continue;
    const std::size_t j = static_cast<std::size_t> (nearest[0]);
    for (std::size_t c = 0; c < from.channels; ++c)
    {
      const double d = from.values[i * from.channels + c] - to.values[j * to.channels + c];
      sums[c] += d * d;
    }
  }
  for (double& s : sums)
    s /= static_cast<double> (from.positions.size ());
  return sums;
}

double
psnrOf (double mse, double peak)
{
  return mse > 0.0 ? 10.0 * std::log10 (peak * peak / mse) : std::numeric_limits<double>::infinity ();
}

bool
usable (const AttributedPoints& p)
{
  return !p.positions.empty () && p.channels > 0 && p.values.size () == p.positions.size () * p.channels;
}

} // namespace

ChannelPsnr
attributePsnr (const AttributedPoints& test, const AttributedPoints& reference, double peak)
{
  ChannelPsnr out;
  if (!usable (test) || !usable (reference) || test.channels != reference.channels || !(peak > 0.0))
    return out;
  const std::vector<double> forward = nearestNeighbourMse (test, reference);
  const std::vector<double> backward = nearestNeighbourMse (reference, test);
  for (std::size_t c = 0; c < test.channels; ++c)
  {
    out.test_to_reference.push_back (psnrOf (forward[c], peak));
    out.reference_to_test.push_back (psnrOf (backward[c], peak));
    out.symmetric.push_back (std::min (out.test_to_reference.back (), out.reference_to_test.back ()));
  }
  return out;
}

AttributedPoints
lumaAndRgb (const std::vector<Eigen::Vector3d>& positions, const std::vector<Eigen::Vector3f>& rgb)
{
  AttributedPoints out;
  out.positions = positions;
  out.channels = 4;
  out.values.reserve (4 * rgb.size ());
  for (const auto& c : rgb)
    out.values.insert (out.values.end (),
                       {luma709 (c.x (), c.y (), c.z ()), double (c.x ()), double (c.y ()), double (c.z ())});
  return out;
}

} // namespace eval
} // namespace pcl_ppss
