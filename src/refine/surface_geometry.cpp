// SPDX-License-Identifier: BSD-3-Clause
#include "surface_geometry.h"

#include "parallel_for.h"

#include <pcl_ppss/mls/neighbour_index.h>
#include <pcl_ppss/mls/mls_projection.h>

#include <algorithm>

namespace pcl_ppss {
namespace refine {
namespace detail {

namespace {

struct GeometryScratch
{
  mls::Neighbourhood neighbours;
  mls::SearchScratch search;
};

} // namespace

bool
computeSurfaceGeometry (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& points,
                        const std::vector<Eigen::Vector3f>& orientation, const mls::MLSParameters& params,
                        const std::vector<double>& widths, const std::vector<std::size_t>& offsets,
                        CurvatureField field, int threads, const std::function<bool (double)>& report,
                        std::vector<Eigen::Vector3f>& normals, std::vector<float>& curvatures, std::size_t& failures)
{
  normals = orientation;
  curvatures.assign (points->size (), 0.0f);
  // The grid's cells fit the narrowest width (the finest level's, which has the most points).
  mls::MLSParameters narrowest = params;
  for (const double w : widths)
    narrowest.h = std::min (narrowest.h, w);
  const double typical_radius = narrowest.searchRadius ();
  const mls::NeighbourIndex<pcl::PointXYZ> tree (points, params.kernel, typical_radius);
  std::vector<char> failed (points->size (), 0);
  const auto geometry_of_point = [&] (std::size_t k, GeometryScratch& s) {
    const pcl::PointXYZ& point = (*points)[k];
    const Eigen::Vector3d p (point.x, point.y, point.z);
    mls::MLSParameters width = params;
    if (!widths.empty ())
      width.h =
        widths[static_cast<std::size_t> (std::upper_bound (offsets.begin (), offsets.end (), k) - offsets.begin ()) -
               1];
    tree.gather (p, width.searchRadius (), s.neighbours, s.search);
    const mls::MLSResult r = mls::projectPoint (p, s.neighbours, width, 0.0, orientation[k].cast<double> ());
    if (!r.valid ())
    {
      failed[k] = 1;
      return;
    }
    normals[k] = r.geometry.normal.cast<float> ();
    curvatures[k] = static_cast<float> (mls::curvatureOf (r, field));
  };
  const bool done = parallelForPoints<GeometryScratch> (points->size (), threads, geometry_of_point,
                                                        [&] (double f) { return !report || report (f); });
  failures = static_cast<std::size_t> (std::count (failed.begin (), failed.end (), 1));
  return done;
}

bool
computeHierarchyGeometry (Hierarchy& hierarchy, const mls::MLSParameters& params, const std::vector<double>& widths,
                          CurvatureField field, int threads, const std::function<bool (double)>& report)
{
  mls::MLSParameters settled = params;
  settled.max_settle_steps = 0;
  const auto points = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> (hierarchy.points);
  const std::vector<Eigen::Vector3f> orientation = hierarchy.normals;
  if (computeSurfaceGeometry (points, orientation, settled, widths, hierarchy.level_offsets, field, threads, report,
                              hierarchy.normals, hierarchy.curvatures, hierarchy.final_projection_failures))
    return true;
  hierarchy.clear ();
  return false;
}

} // namespace detail
} // namespace refine
} // namespace pcl_ppss
