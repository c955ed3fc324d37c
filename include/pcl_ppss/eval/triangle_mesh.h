// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file triangle_mesh.h
 * \brief A ground-truth triangle mesh, exact point-to-mesh distances and area-uniform samples,
 * for the error measures of docs/DESIGN.md 6.
 */
#pragma once

#include <pcl_ppss/pcl_ppss_export.h>

#include <pcl/PolygonMesh.h>

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <vector>

namespace pcl_ppss {
namespace eval {

/** \brief Vertices and triangles in double precision. */
struct TriangleMesh
{
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles; ///< vertex indices; polygons are fan-triangulated
};

/** \brief Convert a pcl::PolygonMesh (e.g. from pcl::io::loadPLYFile); polygons with more than three
 * vertices are fan-triangulated, polygons with fewer or with out-of-range indices are dropped.
 * \return false when the mesh has no vertices with x, y, z fields or no valid triangle */
PCL_PPSS_EXPORT bool fromPolygonMesh (const pcl::PolygonMesh& polygon_mesh, TriangleMesh& mesh);

/** \brief The point of triangle (a, b, c) closest to p (exact, degenerate triangles included). */
PCL_PPSS_EXPORT Eigen::Vector3d closestPointOnTriangle (const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                        const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/** \brief Exact unsigned distance from points to a triangle mesh (the nearest triangle is found
 * with a kd-tree over triangle centroids and a radius that guarantees exactness). Thread-safe.
 * Keeps a reference to the mesh, which must outlive it. */
class PCL_PPSS_EXPORT TriangleMeshDistance
{
public:
  explicit TriangleMeshDistance (const TriangleMesh& mesh);
  ~TriangleMeshDistance ();
  TriangleMeshDistance (const TriangleMeshDistance&) = delete;
  TriangleMeshDistance& operator= (const TriangleMeshDistance&) = delete;

  /** \brief Distance from p to the mesh; \a closest receives the closest mesh point when not null.
   * A non-finite \a p gives NaN, a mesh without triangles +infinity (\a closest: NaN). */
  double distance (const Eigen::Vector3d& p, Eigen::Vector3d* closest = nullptr) const;

  const TriangleMesh& mesh () const { return mesh_; }

private:
  struct Index;
  const TriangleMesh& mesh_;
  std::unique_ptr<Index> index_;
};

/** \brief \a count points uniformly distributed over the mesh's area, from a seeded std::mt19937_64. */
PCL_PPSS_EXPORT std::vector<Eigen::Vector3d> sampleSurface (const TriangleMesh& mesh, std::size_t count,
                                                            std::uint64_t seed);

/** \brief Diagonal of the mesh's vertex bounding box. */
PCL_PPSS_EXPORT double boundingBoxDiagonal (const TriangleMesh& mesh);

} // namespace eval
} // namespace pcl_ppss
