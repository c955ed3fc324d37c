// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/refine/detail/grid_hash.h>

#include <cmath>

namespace pcl_ppss {
namespace refine {
namespace detail {

namespace {

/** \brief The cell coordinate of \a c in cells of 1 / \a inverse_cell. */
inline std::int64_t
cellOf (double c, double inverse_cell)
{
  return static_cast<std::int64_t> (std::floor (c * inverse_cell));
}

} // namespace

// Cells of twice the largest radius asked: a ball of that radius then meets at most two cells per
// axis (the query's and the one on the side of its nearer half), 8 lookups instead of 27.
PointGridHash::PointGridHash (double cell_size) : cell_size_ (cell_size), inverse_cell_size_ (0.5 / cell_size)
{
  cells_.reset (64);
}

std::uint64_t
PointGridHash::keyOf (const Eigen::Vector3d& p) const
{
  return pcl_ppss::detail::cellKey (cellOf (p.x (), inverse_cell_size_), cellOf (p.y (), inverse_cell_size_),
                                    cellOf (p.z (), inverse_cell_size_));
}

void
PointGridHash::insert (const Eigen::Vector3d& p)
{
  cells_.add (keyOf (p));
  points_.push_back (p);
}

bool
PointGridHash::anyCloserThan (const Eigen::Vector3d& x, double radius) const
{
  if (points_.empty ())
    return false;
  const double radius2 = radius * radius;
  const std::int64_t c[3] = {cellOf (x.x (), inverse_cell_size_), cellOf (x.y (), inverse_cell_size_),
                             cellOf (x.z (), inverse_cell_size_)};
  // Per axis, the query's cell and its neighbour on the side of the half the query is in (radius <=
  // cell_size_, half of an internal cell, so the ball reaches no farther).
  const Eigen::Vector3d scaled = x * inverse_cell_size_;
  const std::int64_t side[3] = {scaled.x () - static_cast<double> (c[0]) < 0.5 ? -1 : 1,
                                scaled.y () - static_cast<double> (c[1]) < 0.5 ? -1 : 1,
                                scaled.z () - static_cast<double> (c[2]) < 0.5 ? -1 : 1};
  for (int corner = 0; corner < 8; ++corner)
  {
    const std::uint64_t key = pcl_ppss::detail::cellKey (
      c[0] + ((corner & 1) ? side[0] : 0), c[1] + ((corner & 2) ? side[1] : 0), c[2] + ((corner & 4) ? side[2] : 0));
    for (std::int64_t i = cells_.first (key); i >= 0; i = cells_.next (i))
      if ((points_[static_cast<std::size_t> (i)] - x).squaredNorm () < radius2)
        return true;
  }
  return false;
}

} // namespace detail
} // namespace refine
} // namespace pcl_ppss
