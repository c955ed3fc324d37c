// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/detail/stream_common.h>

#include <cmath>

namespace pcl_ppss {
namespace codec {
namespace detail {

void
finishRates (CodecStatistics& statistics)
{
  std::size_t level_bytes = 0, inserted = 0;
  for (auto& level : statistics.levels)
  {
    level.bits_per_displacement =
      level.points > 0 ? 8.0 * static_cast<double> (level.bytes) / static_cast<double> (level.points) : 0.0;
    level_bytes += level.bytes;
    inserted += level.points;
  }
  statistics.output_points = statistics.base_points + inserted;
  statistics.mean_bits_per_displacement =
    inserted > 0 ? 8.0 * static_cast<double> (level_bytes) / static_cast<double> (inserted) : 0.0;
  statistics.bits_per_input_point = statistics.input_points > 0 ? 8.0 * static_cast<double> (statistics.total_bytes) /
                                                                    static_cast<double> (statistics.input_points)
                                                                : 0.0;
  statistics.bits_per_output_point = statistics.output_points > 0 ? 8.0 * static_cast<double> (statistics.total_bytes) /
                                                                      static_cast<double> (statistics.output_points)
                                                                  : 0.0;
  statistics.guaranteed_error = 0.5 * statistics.displacement_step;
  statistics.base_guaranteed_error = 0.5 * std::sqrt (3.0) * statistics.grid_step;
}

refine::RefinementSettings
refinementSettingsOf (const StreamHeader& header, std::size_t levels, unsigned int threads)
{
  refine::RefinementSettings settings;
  // An empty schedule means "halving from h_0" to the refinement: the level count and h_0 say it is none.
  settings.schedule.assign (header.schedule.begin (), header.schedule.begin () + static_cast<long> (levels));
  settings.levels = static_cast<int> (levels);
  if (!header.schedule.empty ())
  {
    settings.h0 = header.schedule.front ().h;
    settings.rho0 = header.schedule.front ().rho;
  }
  settings.mls.order = header.polynomial_order;
  settings.mls.cutoff = header.cutoff;
  settings.mls.kernel = header.kernel ();
  settings.mls.max_rounds = header.max_rounds;
  settings.final_width = header.final_h;
  settings.fit_normals = header.fitNormals ();
  settings.threads = threads;
  return settings;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr
cellsToCloud (const std::vector<std::uint64_t>& codes, const QuantizationGrid& grid)
{
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  cloud->reserve (codes.size ());
  for (const auto code : codes)
  {
    const Eigen::Vector3f p = grid.position (mortonCell (code, grid.depth));
    cloud->push_back (pcl::PointXYZ (p.x (), p.y (), p.z ()));
  }
  return cloud;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr
shiftedCloud (const pcl::PointCloud<pcl::PointXYZ>& cloud, const Eigen::Vector3d& origin)
{
  auto out = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  out->reserve (cloud.size ());
  for (const auto& p : cloud)
  {
    const Eigen::Vector3d x = p.getVector3fMap ().cast<double> () - origin;
    out->push_back (
      pcl::PointXYZ (static_cast<float> (x.x ()), static_cast<float> (x.y ()), static_cast<float> (x.z ())));
  }
  return out;
}

void
moveBack (refine::Hierarchy& hierarchy, const Eigen::Vector3d& origin)
{
  for (auto& p : hierarchy.points)
  {
    const Eigen::Vector3d x = p.getVector3fMap ().cast<double> () + origin;
    p.x = static_cast<float> (x.x ());
    p.y = static_cast<float> (x.y ());
    p.z = static_cast<float> (x.z ());
  }
}

void
describeHeader (const StreamHeader& header, CodecStatistics& statistics)
{
  statistics.input_points = header.input_points;
  statistics.base_points = header.base_points;
  statistics.levels_in_stream = static_cast<int> (header.schedule.size ());
  statistics.diagonal = header.diagonal ();
  statistics.error_bound = header.error_bound;
  statistics.displacement_step = header.displacement_step;
  statistics.grid_step = header.grid_step;
  statistics.local_schedule = header.localSchedule ();
}

std::vector<Eigen::Vector3f>
viewpointHints (const pcl::PointCloud<pcl::PointXYZ>& base)
{
  const Eigen::Vector3d viewpoint = base.sensor_origin_.head<3> ().cast<double> ();
  std::vector<Eigen::Vector3f> hints;
  hints.reserve (base.size ());
  for (const auto& p : base)
    hints.push_back ((viewpoint - Eigen::Vector3d (p.x, p.y, p.z)).cast<float> ());
  return hints;
}

std::string
checkReferencePoints (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud, const std::string& what,
                      const std::string& remedy)
{
  if (!cloud || cloud->size () < 16)
    return what + " needs at least 16 finite points (got " + std::to_string (cloud ? cloud->size () : 0) + ")";
  for (const auto& p : *cloud)
    if (!std::isfinite (p.x) || !std::isfinite (p.y) || !std::isfinite (p.z))
      return what + " has non-finite points" + remedy;
  return {};
}

pcl::PointCloud<pcl::PointXYZ>::Ptr
pointsAt (const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<std::size_t>& indices)
{
  auto points = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  points->reserve (indices.size ());
  for (const auto index : indices)
    points->push_back (cloud[index]);
  return points;
}

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
