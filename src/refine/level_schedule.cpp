// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/refine/level_schedule.h>

#include <cmath>

namespace pcl_ppss {
namespace refine {

std::vector<LevelParameters>
halvingSchedule (int levels, double rho0, double h0)
{
  std::vector<LevelParameters> schedule;
  double scale = 1.0;
  for (int i = 0; i < levels; ++i, scale *= 0.5)
    schedule.push_back ({rho0 * scale, h0 * scale});
  return schedule;
}

std::string
checkSchedule (const std::vector<LevelParameters>& schedule)
{
  for (std::size_t i = 0; i < schedule.size (); ++i)
  {
    const auto& level = schedule[i];
    if (!(std::isfinite (level.rho) && level.rho > 0.0 && std::isfinite (level.h) && level.h > 0.0))
      return "level " + std::to_string (i) + ": rho and h must be finite and > 0 (rho = " + std::to_string (level.rho) +
             ", h = " + std::to_string (level.h) + ")";
    if (!(level.rho < level.h))
      return "level " + std::to_string (i) + ": rho (" + std::to_string (level.rho) + ") must be smaller than h (" +
             std::to_string (level.h) + ")";
  }
  return {};
}

} // namespace refine
} // namespace pcl_ppss
