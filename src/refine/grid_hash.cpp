// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/refine/grid_hash.h>

#include <cmath>

namespace pcl_ppss {
namespace refine {

PointGridHash::PointGridHash (double cell_size)
  : cell_size_ (cell_size), inverse_cell_size_ (1.0 / cell_size)
{}

std::size_t
PointGridHash::CellHash::operator() (const Cell& c) const
{
  // Three large odd multipliers (a multiplicative hash); only speed depends on this.
  const auto ux = static_cast<std::uint64_t> (c.x);
  const auto uy = static_cast<std::uint64_t> (c.y);
  const auto uz = static_cast<std::uint64_t> (c.z);
  std::uint64_t h = ux * 0x9E3779B97F4A7C15ull ^ uy * 0xC2B2AE3D27D4EB4Full ^ uz * 0x165667B19E3779F9ull;
  h ^= h >> 29;
  return static_cast<std::size_t> (h);
}

PointGridHash::Cell
PointGridHash::cellOf (const Eigen::Vector3d& p) const
{
  return {static_cast<std::int64_t> (std::floor (p.x () * inverse_cell_size_)),
          static_cast<std::int64_t> (std::floor (p.y () * inverse_cell_size_)),
          static_cast<std::int64_t> (std::floor (p.z () * inverse_cell_size_))};
}

void
PointGridHash::insert (const Eigen::Vector3d& p)
{
  cells_[cellOf (p)].push_back (p);
  ++size_;
}

bool
PointGridHash::anyCloserThan (const Eigen::Vector3d& x, double radius) const
{
  if (cells_.empty ())
    return false;
  const double radius2 = radius * radius;
  const Cell c = cellOf (x);
  for (std::int64_t dz = -1; dz <= 1; ++dz)
    for (std::int64_t dy = -1; dy <= 1; ++dy)
      for (std::int64_t dx = -1; dx <= 1; ++dx)
      {
        const auto it = cells_.find ({c.x + dx, c.y + dy, c.z + dz});
        if (it == cells_.end ())
          continue;
        for (const auto& q : it->second)
          if ((q - x).squaredNorm () < radius2)
            return true;
      }
  return false;
}

} // namespace refine
} // namespace pcl_ppss
