// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/eval/detail/unit_double.h>
#include <pcl_ppss/eval/triangle_mesh.h>

#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace pcl_ppss {
namespace eval {

namespace {

using detail::unitDouble;

bool
hasField (const pcl::PCLPointCloud2& cloud, const std::string& name)
{
  return std::any_of (cloud.fields.begin (), cloud.fields.end (),
                      [&] (const pcl::PCLPointField& f) { return f.name == name; });
}

/** \brief The point of segment [a, b] closest to p; a degenerate segment gives a. */
Eigen::Vector3d
closestPointOnSegment (const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b)
{
  const Eigen::Vector3d ab = b - a;
  const double length2 = ab.squaredNorm ();
  if (!(length2 > 0.0))
    return a;
  const double s = std::min (1.0, std::max (0.0, (p - a).dot (ab) / length2));
  return a + s * ab;
}

} // namespace

bool
fromPolygonMesh (const pcl::PolygonMesh& polygon_mesh, TriangleMesh& mesh)
{
  mesh.vertices.clear ();
  mesh.triangles.clear ();
  const auto& blob = polygon_mesh.cloud;
  if (!hasField (blob, "x") || !hasField (blob, "y") || !hasField (blob, "z"))
  {
    PCL_ERROR ("[pcl_ppss::eval::fromPolygonMesh] The mesh's vertices have no x, y, z fields.\n");
    return false;
  }
  pcl::PointCloud<pcl::PointXYZ> vertices;
  pcl::fromPCLPointCloud2 (blob, vertices);
  if (vertices.empty ())
  {
    PCL_ERROR ("[pcl_ppss::eval::fromPolygonMesh] The mesh has no vertices.\n");
    return false;
  }
  // Vertices keep their indices (so the polygons stay valid); non-finite ones are never referenced.
  mesh.vertices.reserve (vertices.size ());
  std::vector<bool> usable (vertices.size ());
  for (std::size_t i = 0; i < vertices.size (); ++i)
  {
    mesh.vertices.emplace_back (vertices[i].x, vertices[i].y, vertices[i].z);
    usable[i] = mesh.vertices.back ().allFinite ();
  }
  std::size_t dropped = 0;
  for (const auto& polygon : polygon_mesh.polygons)
  {
    const auto& v = polygon.vertices;
    // pcl::Vertices holds pcl::index_t (signed in PCL 1.13): negative indices are out of range too.
    const bool valid = v.size () >= 3 && std::all_of (v.begin (), v.end (), [&] (pcl::index_t index) {
                         return index >= 0 && static_cast<std::size_t> (index) < usable.size () && usable[index];
                       });
    if (!valid)
    {
      ++dropped;
      continue;
    }
    // Fan triangulation about the first vertex.
    for (std::size_t k = 1; k + 1 < v.size (); ++k)
      mesh.triangles.emplace_back (static_cast<int> (v[0]), static_cast<int> (v[k]), static_cast<int> (v[k + 1]));
  }
  if (dropped > 0)
    PCL_WARN ("[pcl_ppss::eval::fromPolygonMesh] Dropped %zu of %zu polygons (fewer than 3 vertices, or an "
              "out-of-range or non-finite vertex).\n",
              dropped, polygon_mesh.polygons.size ());
  if (mesh.triangles.empty ())
  {
    PCL_ERROR ("[pcl_ppss::eval::fromPolygonMesh] The mesh has no valid triangle.\n");
    mesh.vertices.clear ();
    return false;
  }
  return true;
}

Eigen::Vector3d
closestPointOnTriangle (const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c)
{
  // The closest point is either the foot of p on the triangle's plane, when that foot lies inside the
  // triangle, or else the closest point of the boundary (the three edges). A triangle whose normal
  // is negligible against its edges (collinear or coincident vertices) is its boundary.
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;
  const Eigen::Vector3d n = ab.cross (ac);
  const double n2 = n.squaredNorm ();
  const double longest2 = std::max ({ab.squaredNorm (), ac.squaredNorm (), (c - b).squaredNorm ()});
  // |n| = |ab| |ac| sin(angle): below 1e-10 * longest^2 the plane is numerically undefined.
  if (n2 > 1e-20 * longest2 * longest2)
  {
    const Eigen::Vector3d ap = p - a;
    // Barycentric coordinates of the foot: (u, v, w) for (a, b, c), from sub-triangle areas.
    const double v = ap.cross (ac).dot (n) / n2;
    const double w = ab.cross (ap).dot (n) / n2;
    const double u = 1.0 - v - w;
    if (u >= 0.0 && v >= 0.0 && w >= 0.0)
      return a + v * ab + w * ac;
  }
  const Eigen::Vector3d on_ab = closestPointOnSegment (p, a, b);
  const Eigen::Vector3d on_bc = closestPointOnSegment (p, b, c);
  const Eigen::Vector3d on_ca = closestPointOnSegment (p, c, a);
  const double d_ab = (p - on_ab).squaredNorm ();
  const double d_bc = (p - on_bc).squaredNorm ();
  const double d_ca = (p - on_ca).squaredNorm ();
  if (d_ab <= d_bc && d_ab <= d_ca)
    return on_ab;
  return d_bc <= d_ca ? on_bc : on_ca;
}

/** \brief Centroids in a float kd-tree, and each triangle's bounding radius about its (float) centroid. */
struct TriangleMeshDistance::Index
{
  pcl::KdTreeFLANN<pcl::PointXYZ> tree{false}; // unsorted radius results: we scan them all anyway
  pcl::PointCloud<pcl::PointXYZ>::Ptr centroids{new pcl::PointCloud<pcl::PointXYZ>};
  std::vector<double> radii; ///< max distance from a triangle's stored centroid to its vertices
  double max_radius = 0.0;
  double max_abs_coordinate = 0.0;
};

TriangleMeshDistance::TriangleMeshDistance (const TriangleMesh& mesh) : mesh_ (mesh), index_ (new Index)
{
  auto& index = *index_;
  index.centroids->reserve (mesh_.triangles.size ());
  index.radii.reserve (mesh_.triangles.size ());
  for (const auto& t : mesh_.triangles)
  {
    const Eigen::Vector3d& a = mesh_.vertices[t[0]];
    const Eigen::Vector3d& b = mesh_.vertices[t[1]];
    const Eigen::Vector3d& c = mesh_.vertices[t[2]];
    const Eigen::Vector3d centroid = (a + b + c) / 3.0;
    pcl::PointXYZ stored (static_cast<float> (centroid.x ()), static_cast<float> (centroid.y ()),
                          static_cast<float> (centroid.z ()));
    index.centroids->push_back (stored);
    // Measured from the float centroid actually stored: any point of the triangle is within this
    // radius of it (the farthest point of a convex set from a point is a vertex).
    const Eigen::Vector3d s = stored.getVector3fMap ().cast<double> ();
    const double radius = std::max ({(a - s).norm (), (b - s).norm (), (c - s).norm ()});
    index.radii.push_back (radius);
    index.max_radius = std::max (index.max_radius, radius);
    index.max_abs_coordinate = std::max (
      {index.max_abs_coordinate, a.cwiseAbs ().maxCoeff (), b.cwiseAbs ().maxCoeff (), c.cwiseAbs ().maxCoeff ()});
  }
  if (!index.centroids->empty ())
    index.tree.setInputCloud (index.centroids);
}

TriangleMeshDistance::~TriangleMeshDistance () = default;

double
TriangleMeshDistance::distance (const Eigen::Vector3d& p, Eigen::Vector3d* closest) const
{
  const auto& index = *index_;
  const double nan = std::numeric_limits<double>::quiet_NaN ();
  if (!p.allFinite () || index.centroids->empty ())
  {
    if (closest)
      closest->setConstant (nan);
    return p.allFinite () ? std::numeric_limits<double>::infinity () : nan;
  }
  auto exactTo = [&] (std::size_t triangle, Eigen::Vector3d& point) {
    const auto& t = mesh_.triangles[triangle];
    point = closestPointOnTriangle (p, mesh_.vertices[t[0]], mesh_.vertices[t[1]], mesh_.vertices[t[2]]);
    return (p - point).norm ();
  };

  const pcl::PointXYZ query (static_cast<float> (p.x ()), static_cast<float> (p.y ()), static_cast<float> (p.z ()));
  pcl::Indices indices (1);
  std::vector<float> squared (1);
  if (!query.getVector3fMap ().allFinite () || index.tree.nearestKSearch (query, 1, indices, squared) < 1)
  {
    // Beyond float range (or a failed search): every triangle, in order.
    Eigen::Vector3d best_point = Eigen::Vector3d::Constant (nan);
    double best = std::numeric_limits<double>::infinity ();
    for (std::size_t triangle = 0; triangle < mesh_.triangles.size (); ++triangle)
    {
      Eigen::Vector3d point;
      const double d = exactTo (triangle, point);
      if (d < best)
      {
        best = d;
        best_point = point;
      }
    }
    if (closest)
      *closest = best_point;
    return best;
  }
  // The nearest centroid's triangle gives an upper bound d1 on the distance. A triangle T closer than
  // d1 has |p - c_T| <= d(p, T) + r_T < d1 + max_radius, so a radius search of d1 + max_radius (plus
  // slack for the float query and the float distance arithmetic) holds the nearest triangle.
  Eigen::Vector3d best_point;
  double best = exactTo (static_cast<std::size_t> (indices[0]), best_point);
  const double scale = index.max_abs_coordinate + p.cwiseAbs ().maxCoeff ();
  const double radius = (best + index.max_radius) * (1.0 + 1e-5) + 1e-6 * scale;
  index.tree.radiusSearch (query, radius, indices, squared);
  for (std::size_t k = 0; k < indices.size (); ++k)
  {
    const auto triangle = static_cast<std::size_t> (indices[k]);
    // Cheap rejection, in double: the triangle lies beyond |p - c_T| - r_T.
    const Eigen::Vector3d c = (*index.centroids)[triangle].getVector3fMap ().cast<double> ();
    if ((p - c).norm () - index.radii[triangle] >= best)
      continue;
    Eigen::Vector3d point;
    const double d = exactTo (triangle, point);
    if (d < best)
    {
      best = d;
      best_point = point;
    }
  }
  if (closest)
    *closest = best_point;
  return best;
}

std::vector<Eigen::Vector3d>
sampleSurface (const TriangleMesh& mesh, std::size_t count, std::uint64_t seed)
{
  std::vector<Eigen::Vector3d> samples;
  // Cumulative areas, summed in triangle order.
  std::vector<double> cumulative;
  cumulative.reserve (mesh.triangles.size ());
  double total = 0.0;
  for (const auto& t : mesh.triangles)
  {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    total += 0.5 * (mesh.vertices[t[1]] - a).cross (mesh.vertices[t[2]] - a).norm ();
    cumulative.push_back (total);
  }
  if (count == 0 || !(total > 0.0) || !std::isfinite (total))
    return samples;
  samples.reserve (count);
  std::mt19937_64 rng (seed);
  for (std::size_t i = 0; i < count; ++i)
  {
    // The first triangle whose cumulative area exceeds u * total: zero-area triangles are never picked.
    const double target = unitDouble (rng) * total;
    const auto it = std::upper_bound (cumulative.begin (), cumulative.end (), target);
    const std::size_t triangle = std::min<std::size_t> (it - cumulative.begin (), cumulative.size () - 1);
    const auto& t = mesh.triangles[triangle];
    // Uniform in the triangle: a = (1 - s) A + s (1 - r2) B + s r2 C with s = sqrt(r1).
    const double s = std::sqrt (unitDouble (rng));
    const double r2 = unitDouble (rng);
    samples.push_back ((1.0 - s) * mesh.vertices[t[0]] + (s * (1.0 - r2)) * mesh.vertices[t[1]] +
                       (s * r2) * mesh.vertices[t[2]]);
  }
  return samples;
}

double
boundingBoxDiagonal (const TriangleMesh& mesh)
{
  Eigen::Vector3d lo = Eigen::Vector3d::Constant (std::numeric_limits<double>::infinity ());
  Eigen::Vector3d hi = -lo;
  bool any = false;
  for (const auto& v : mesh.vertices)
  {
    if (!v.allFinite ())
      continue;
    lo = lo.cwiseMin (v);
    hi = hi.cwiseMax (v);
    any = true;
  }
  return any ? (hi - lo).norm () : 0.0;
}

} // namespace eval
} // namespace pcl_ppss
