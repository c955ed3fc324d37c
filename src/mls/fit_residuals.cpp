// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/common/detail/parallel_for.h>
#include <pcl_ppss/common/thread_count.h>
#include <pcl_ppss/mls/fit_residuals.h>
#include <pcl_ppss/mls/mls_projection.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl_ppss {
namespace mls {

std::vector<double>
fitResiduals (const std::vector<Eigen::Vector3f>& points, const CellGrid& grid, const MLSParameters& params,
              unsigned int threads)
{
  std::vector<double> residuals (points.size (), std::numeric_limits<double>::quiet_NaN ());
  pcl_ppss::detail::parallelFor<Neighbourhood> (0, points.size (), threadCount (threads), 256,
                                                [&] (std::size_t i, Neighbourhood& neighbours) {
                                                  const Eigen::Vector3d r = points[i].cast<double> ();
                                                  if (!r.allFinite ())
                                                    return;
                                                  grid.gather (r, params.searchRadius (), neighbours);
                                                  const MLSResult on_r = projectPoint (r, neighbours, params); // Eq. 3
                                                  if (on_r.valid ())
                                                    residuals[i] = (on_r.point - r).norm ();
                                                });
  return residuals;
}

FitResiduals
summarizeResiduals (const std::vector<double>& residuals, double floor)
{
  FitResiduals summary;
  summary.count = residuals.size ();
  std::vector<double> valid;
  valid.reserve (residuals.size ());
  for (const double r : residuals)
    if (std::isfinite (r))
      valid.push_back (r);
  summary.off_surface = residuals.size () - valid.size ();
  if (valid.empty ())
    return summary;
  auto middle = valid.begin () + static_cast<std::ptrdiff_t> (valid.size () / 2);
  std::nth_element (valid.begin (), middle, valid.end ());
  summary.sigma = std::max (1.4826 * *middle, floor);
  const double limit = off_surface_sigmas * summary.sigma;
  summary.off_surface +=
    static_cast<std::size_t> (std::count_if (valid.begin (), valid.end (), [limit] (double r) { return r > limit; }));
  return summary;
}

} // namespace mls
} // namespace pcl_ppss
