// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/refine/detail/grid_hash.h>

#include <cmath>

namespace pcl_ppss {
namespace refine {
namespace detail {

namespace {

/** \brief A 64-bit mix of a cell's coordinates (only speed depends on it). */
inline std::uint64_t
mixCell (std::int64_t x, std::int64_t y, std::int64_t z)
{
  std::uint64_t h = static_cast<std::uint64_t> (x) * 0x9E3779B97F4A7C15ull ^
                    static_cast<std::uint64_t> (y) * 0xC2B2AE3D27D4EB4Full ^
                    static_cast<std::uint64_t> (z) * 0x165667B19E3779F9ull;
  h ^= h >> 29;
  h *= 0xbf58476d1ce4e5b9ull;
  h ^= h >> 32;
  return h;
}

} // namespace

// Cells of twice the largest radius asked: a ball of that radius then meets at most two cells per
// axis (the query's and the one on the side of its nearer half), 8 lookups instead of 27.
PointGridHash::PointGridHash (double cell_size)
  : cell_size_ (cell_size), inverse_cell_size_ (0.5 / cell_size), slots_ (64), mask_ (63)
{}

PointGridHash::Cell
PointGridHash::cellOf (const Eigen::Vector3d& p) const
{
  return {static_cast<std::int64_t> (std::floor (p.x () * inverse_cell_size_)),
          static_cast<std::int64_t> (std::floor (p.y () * inverse_cell_size_)),
          static_cast<std::int64_t> (std::floor (p.z () * inverse_cell_size_))};
}

std::size_t
PointGridHash::slotOf (const Cell& c) const
{
  for (std::size_t slot = mixCell (c.x, c.y, c.z) & mask_;; slot = (slot + 1) & mask_)
    if (slots_[slot].head < 0 || slots_[slot].cell == c)
      return slot;
}

void
PointGridHash::grow ()
{
  std::vector<Slot> old (slots_.size () * 2);
  old.swap (slots_);
  mask_ = slots_.size () - 1;
  for (const Slot& s : old)
    if (s.head >= 0)
      slots_[slotOf (s.cell)] = s;
}

void
PointGridHash::insert (const Eigen::Vector3d& p)
{
  if (2 * (cells_ + 1) > slots_.size ())
    grow ();
  const Cell c = cellOf (p);
  Slot& slot = slots_[slotOf (c)];
  if (slot.head < 0)
  {
    slot.cell = c;
    ++cells_;
  }
  points_.push_back (p);
  next_.push_back (slot.head);
  slot.head = static_cast<std::int64_t> (points_.size () - 1);
  ++size_;
}

bool
PointGridHash::anyCloserThan (const Eigen::Vector3d& x, double radius) const
{
  if (size_ == 0)
    return false;
  const double radius2 = radius * radius;
  const Cell c = cellOf (x);
  // Per axis, the query's cell and its neighbour on the side of the half the query is in (radius <=
  // cell_size_, half of an internal cell, so the ball reaches no farther).
  const Eigen::Vector3d scaled = x * inverse_cell_size_;
  const std::int64_t side[3] = {scaled.x () - static_cast<double> (c.x) < 0.5 ? -1 : 1,
                                scaled.y () - static_cast<double> (c.y) < 0.5 ? -1 : 1,
                                scaled.z () - static_cast<double> (c.z) < 0.5 ? -1 : 1};
  for (int corner = 0; corner < 8; ++corner)
  {
    const Cell cell{c.x + ((corner & 1) ? side[0] : 0), c.y + ((corner & 2) ? side[1] : 0),
                    c.z + ((corner & 4) ? side[2] : 0)};
    const Slot& slot = slots_[slotOf (cell)];
    for (std::int64_t i = slot.head; i >= 0; i = next_[static_cast<std::size_t> (i)])
      if ((points_[static_cast<std::size_t> (i)] - x).squaredNorm () < radius2)
        return true;
  }
  return false;
}

} // namespace detail
} // namespace refine
} // namespace pcl_ppss
