// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/common/detail/parallel_for.h>
#include <pcl_ppss/common/thread_count.h>
#include <pcl_ppss/mls/point_normals.h>

#include <Eigen/Eigenvalues>

namespace pcl_ppss {
namespace mls {

namespace {

/** \brief The smallest eigenvector of the neighbours' covariance about their centroid. */
Eigen::Vector3d
planeNormalOf (const Neighbourhood& neighbours)
{
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero ();
  for (const auto& p : neighbours.positions)
    centroid += p;
  centroid /= static_cast<double> (neighbours.size ());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero ();
  for (const auto& p : neighbours.positions)
    covariance += (p - centroid) * (p - centroid).transpose ();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver (covariance);
  return solver.eigenvectors ().col (0);
}

/** \brief planeNormalOf (\a neighbours) in float, its sign along \a hints[k] where there is one. */
Eigen::Vector3f
orientedPlaneNormal (const Neighbourhood& neighbours, const std::vector<Eigen::Vector3f>& hints, std::size_t k)
{
  Eigen::Vector3d n = planeNormalOf (neighbours);
  if (k < hints.size () && n.dot (hints[k].cast<double> ()) < 0.0)
    n = -n;
  return n.cast<float> ();
}

} // namespace

std::vector<Eigen::Vector3f>
planeNormals (const std::vector<Eigen::Vector3f>& points, const CellGrid& grid, double radius,
              std::size_t min_neighbours, const std::vector<Eigen::Vector3f>& hints, unsigned int threads)
{
  std::vector<Eigen::Vector3f> normals (points.size (), Eigen::Vector3f::Zero ());
  pcl_ppss::detail::parallelFor<Neighbourhood> (
    0, points.size (), threadCount (threads), 1024, [&] (std::size_t k, Neighbourhood& neighbours) {
      if (grid.gather (points[k].cast<double> (), radius, neighbours) >= std::max<std::size_t> (min_neighbours, 3))
        normals[k] = orientedPlaneNormal (neighbours, hints, k);
    });
  return normals;
}

std::vector<Eigen::Vector3f>
imagePlaneNormals (const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint32_t>& pixels,
                   std::uint32_t width, std::uint32_t height, int window, const std::vector<double>& radii,
                   std::size_t min_neighbours, const std::vector<Eigen::Vector3f>& hints, unsigned int threads)
{
  std::vector<Eigen::Vector3f> normals (points.size (), Eigen::Vector3f::Zero ());
  std::vector<std::int32_t> at (std::size_t (width) * height, -1);
  for (std::size_t k = 0; k < points.size () && k < pixels.size (); ++k)
    at[pixels[k]] = static_cast<std::int32_t> (k);
  const std::size_t count = std::min (points.size (), pixels.size ());
  pcl_ppss::detail::parallelFor<Neighbourhood> (
    0, count, threadCount (threads), 1024, [&] (std::size_t k, Neighbourhood& neighbours) {
      const std::int64_t u = pixels[k] % width, v = pixels[k] / width;
      const Eigen::Vector3d x = points[k].cast<double> ();
      const double r2 = radii[k] * radii[k];
      neighbours.positions.clear ();
      for (std::int64_t y = std::max<std::int64_t> (0, v - window);
           y <= std::min<std::int64_t> (height - 1, v + window); ++y)
        for (std::int64_t c = std::max<std::int64_t> (0, u - window);
             c <= std::min<std::int64_t> (width - 1, u + window); ++c)
          if (const std::int32_t j = at[std::size_t (y) * width + std::size_t (c)]; j >= 0)
            if (const Eigen::Vector3d p = points[std::size_t (j)].cast<double> (); (p - x).squaredNorm () <= r2)
              neighbours.positions.push_back (p);
      if (neighbours.positions.size () >= std::max<std::size_t> (min_neighbours, 3))
        normals[k] = orientedPlaneNormal (neighbours, hints, k);
    });
  return normals;
}

} // namespace mls
} // namespace pcl_ppss
