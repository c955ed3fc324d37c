// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/eval/spacing_field.h>
#include <pcl_ppss/refine/spacing_map.h>

#include <pcl/common/point_tests.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace pcl_ppss {
namespace eval {

namespace {

struct KeyLess
{
  bool operator() (const Eigen::Vector3i& a, const Eigen::Vector3i& b) const
  {
    return std::lexicographical_compare (a.data (), a.data () + 3, b.data (), b.data () + 3);
  }
};

double
median (std::vector<double> values)
{
  if (values.empty ())
    return 0.0;
  const auto middle = values.begin () + static_cast<std::ptrdiff_t> (values.size () / 2);
  std::nth_element (values.begin (), middle, values.end ());
  return *middle;
}

} // namespace

SpacingField
measureSpacingField (const pcl::PointCloud<pcl::PointXYZ>& cloud, double cell_size, std::size_t min_points)
{
  SpacingField field;
  field.cell_size = cell_size;
  auto points = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  for (const auto& p : cloud)
    if (pcl::isFinite (p))
      points->push_back (p);
  if (points->size () < 2 || !(cell_size > 0.0))
    return field;
  pcl::search::KdTree<pcl::PointXYZ> tree (false);
  tree.setInputCloud (points);
  struct Accumulator
  {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero ();
    std::vector<double> nearest;
  };
  std::map<Eigen::Vector3i, Accumulator, KeyLess> grid;
  // refine::flatSpacing, sqrt(pi r_k^2 / k): the side of the square each point covers at the density of
  // its k nearest neighbours (more stable than the nearest distance, and proportional to the density's
  // -1/2 power).
  constexpr int k = spacing_neighbours;
  pcl::Indices indices (k + 1);
  std::vector<float> d2 (k + 1);
  for (const auto& p : *points)
  {
    if (tree.nearestKSearch (p, k + 1, indices, d2) < k + 1)
      continue;
    const Eigen::Vector3d x (p.x, p.y, p.z);
    // A point on the cloud's border sees its neighbours on one side only: r_k is then too large
    // (by about sqrt(2) on a straight border), so border points do not measure spacing. Their
    // neighbours' centroid is off the point by about 0.42 r_k (a half disc), an interior point's by
    // little: over 0.25 r_k counts as border.
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero ();
    for (int i = 1; i <= k; ++i)
      centroid += (*points)[indices[i]].getVector3fMap ().cast<double> ();
    centroid /= k;
    const double r = std::sqrt (static_cast<double> (d2[k]));
    if ((centroid - x).norm () > 0.25 * r)
      continue;
    const Eigen::Vector3i key ((x / cell_size).array ().floor ().cast<int> ());
    Accumulator& a = grid[key];
    a.sum += x;
    a.nearest.push_back (refine::flatSpacing (d2[k], k));
  }
  std::map<Eigen::Vector3i, std::size_t, KeyLess> cell_of;
  for (const auto& [key, a] : grid)
  {
    if (a.nearest.size () < min_points)
      continue;
    SpacingCell cell;
    cell.key = key;
    cell.points = a.nearest.size ();
    cell.centroid = a.sum / static_cast<double> (cell.points);
    cell.spacing = median (a.nearest);
    field.cells.push_back (cell);
    cell_of[key] = field.cells.size () - 1;
  }
  for (const SpacingCell& cell : field.cells)
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
        {
          const auto found = cell_of.find (cell.key + Eigen::Vector3i (dx, dy, dz));
          if (found == cell_of.end ())
            continue;
          const SpacingCell& other = field.cells[found->second];
          if (!(other.spacing > 0.0) || !(cell.spacing / other.spacing > field.max_neighbour_ratio))
            continue;
          field.max_neighbour_ratio = cell.spacing / other.spacing;
          field.worst_place = 0.5 * (cell.centroid + other.centroid);
        }
  return field;
}

NearFarSpacing
nearFarSpacing (const SpacingField& field, const Eigen::Vector3d& eye, double fraction)
{
  if (field.cells.empty ())
    return {};
  std::vector<std::pair<double, double>> by_distance; // (distance to eye, spacing)
  for (const SpacingCell& cell : field.cells)
    by_distance.emplace_back ((cell.centroid - eye).norm (), cell.spacing);
  std::sort (by_distance.begin (), by_distance.end ());
  const std::size_t n =
    std::max<std::size_t> (1, static_cast<std::size_t> (fraction * static_cast<double> (by_distance.size ())));
  std::vector<double> near, far;
  for (std::size_t i = 0; i < n; ++i)
  {
    near.push_back (by_distance[i].second);
    far.push_back (by_distance[by_distance.size () - 1 - i].second);
  }
  return {median (near), median (far)};
}

double
nearFarDensityRatio (const SpacingField& field, const Eigen::Vector3d& eye, double fraction)
{
  const NearFarSpacing s = nearFarSpacing (field, eye, fraction);
  return s.near > 0.0 ? (s.far / s.near) * (s.far / s.near) : 0.0;
}

} // namespace eval
} // namespace pcl_ppss
