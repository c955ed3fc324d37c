// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/mls/cell_grid.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace pcl_ppss {
namespace mls {
namespace {

using pcl_ppss::detail::cellKey;
using pcl_ppss::detail::cellKeyField;

/** \brief Cell coordinate of a coordinate: floor((c - origin) / size), clamped to a key's 21 bits. */
inline std::int64_t
cellCoordinate (double c, double origin, double inverse_cell)
{
  const double v = std::floor ((c - origin) * inverse_cell);
  if (!(v >= 0.0)) // below the origin, or NaN
    return 0;
  return static_cast<std::int64_t> (std::min (v, double (pcl_ppss::detail::cell_key_field_mask)));
}

} // namespace

CellGrid::CellGrid (const std::vector<Eigen::Vector3f>& points, double cell_size)
{
  if (points.empty () || !(cell_size > 0.0) || !std::isfinite (cell_size))
    return;
  cell_size_ = cell_size;
  inverse_cell_ = 1.0 / cell_size;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant (std::numeric_limits<double>::infinity ());
  for (const auto& p : points)
    if (p.allFinite ())
      lo = lo.cwiseMin (p.cast<double> ());
  if (!lo.allFinite ())
    lo.setZero (); // no finite point: every point in cell 0 (a query's exact test never matches NaN)
  origin_ = lo - Eigen::Vector3d::Constant (cell_size); // one empty layer: queries below stay >= 0
  std::vector<std::uint64_t> keys (points.size ());
  for (std::size_t n = 0; n < points.size (); ++n)
  {
    const Eigen::Vector3d p = points[n].cast<double> ();
    keys[n] = cellKey (cellCoordinate (p.x (), origin_.x (), inverse_cell_),
                       cellCoordinate (p.y (), origin_.y (), inverse_cell_),
                       cellCoordinate (p.z (), origin_.z (), inverse_cell_));
  }
  indices_.resize (points.size ());
  std::iota (indices_.begin (), indices_.end (), 0u);
  std::stable_sort (indices_.begin (), indices_.end (),
                    [&] (std::uint32_t a, std::uint32_t b) { return keys[a] < keys[b]; });
  positions_.resize (points.size ());
  for (std::size_t n = 0; n < points.size (); ++n)
    positions_[n] = points[indices_[n]];

  // Dense rows when the box holds few enough cells: a query then reads one range per (y, z) row.
  // The largest cell coordinates the keys hold (an infinite point's are the clamp's), and one empty layer above.
  std::int64_t top[3] = {0, 0, 0};
  for (const auto key : keys)
    for (int a = 0; a < 3; ++a)
      top[a] = std::max (top[a], cellKeyField (key, a));
  for (int a = 0; a < 3; ++a)
    extent_[a] = top[a] + 2;
  const double dense_cells = double (extent_[0]) * double (extent_[1]) * double (extent_[2]);
  if (dense_cells <= 16.0 * double (points.size ()) + 4096.0)
  {
    starts_.assign (static_cast<std::size_t> (dense_cells) + 1, 0);
    for (const auto index : indices_)
      ++starts_[denseIndex (keys[index]) + 1];
    for (std::size_t c = 1; c < starts_.size (); ++c)
      starts_[c] += starts_[c - 1];
    return;
  }
  std::size_t cells = 0;
  for (std::size_t n = 0; n < indices_.size (); ++n)
    cells += (n == 0 || keys[indices_[n]] != keys[indices_[n - 1]]) ? 1 : 0;
  table_ = pcl_ppss::detail::CellTable<Range> (cells);
  cells_.reserve (cells);
  for (std::size_t begin = 0; begin < indices_.size ();)
  {
    const std::uint64_t key = keys[indices_[begin]];
    std::size_t end = begin + 1;
    while (end < indices_.size () && keys[indices_[end]] == key)
      ++end;
    const Range range{static_cast<std::uint32_t> (begin), static_cast<std::uint32_t> (end)};
    table_.insert (key, range);
    cells_.push_back ({key, range});
    begin = end;
  }
}

std::size_t
CellGrid::denseIndex (std::uint64_t key) const
{
  const std::int64_t i = cellKeyField (key, 0), j = cellKeyField (key, 1), k = cellKeyField (key, 2);
  return static_cast<std::size_t> ((k * extent_[1] + j) * extent_[0] + i);
}

template <typename Visit>
void
CellGrid::visit (const Eigen::Vector3d& x, double radius, Visit&& visit_point) const
{
  if (positions_.empty () || !x.allFinite () || !(radius >= 0.0))
    return;
  const double r2 = radius * radius;
  std::int64_t lo[3], hi[3];
  for (int a = 0; a < 3; ++a)
  {
    lo[a] = cellCoordinate (x[a] - radius, origin_[a], inverse_cell_);
    hi[a] = cellCoordinate (x[a] + radius, origin_[a], inverse_cell_);
  }
  const auto test = [&] (std::uint32_t n) {
    // The distance in double from float positions: the same test on every machine.
    const Eigen::Vector3d d = positions_[n].cast<double> () - x;
    if (d.squaredNorm () <= r2)
      visit_point (n);
  };
  if (!starts_.empty ())
  {
    for (int a = 0; a < 3; ++a)
      hi[a] = std::min (hi[a], extent_[a] - 1);
    for (std::int64_t k = lo[2]; k <= hi[2]; ++k)
      for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
      {
        const std::size_t row = static_cast<std::size_t> ((k * extent_[1] + j) * extent_[0]);
        const std::uint32_t end = starts_[row + static_cast<std::size_t> (hi[0]) + 1];
        for (std::uint32_t n = starts_[row + static_cast<std::size_t> (lo[0])]; n < end; ++n)
          test (n);
      }
    return;
  }
  // A query box of more cells than the grid holds (a radius far beyond the cell size) walks the
  // occupied cells instead, in key order: (k, j, i) ascending, the order of the loops below.
  const double span = double (hi[0] - lo[0] + 1) * double (hi[1] - lo[1] + 1) * double (hi[2] - lo[2] + 1);
  if (span > double (cells_.size ()))
  {
    for (const Cell& cell : cells_)
    {
      const std::int64_t i = cellKeyField (cell.key, 0), j = cellKeyField (cell.key, 1), k = cellKeyField (cell.key, 2);
      if (i >= lo[0] && i <= hi[0] && j >= lo[1] && j <= hi[1] && k >= lo[2] && k <= hi[2])
        for (std::uint32_t n = cell.range.begin; n < cell.range.end; ++n)
          test (n);
    }
    return;
  }
  for (std::int64_t k = lo[2]; k <= hi[2]; ++k)
    for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
      for (std::int64_t i = lo[0]; i <= hi[0]; ++i)
      {
        const Range* cell = table_.find (cellKey (i, j, k));
        if (!cell)
          continue;
        for (std::uint32_t n = cell->begin; n < cell->end; ++n)
          test (n);
      }
}

std::size_t
CellGrid::gather (const Eigen::Vector3d& x, double radius, Neighbourhood& out) const
{
  out.clear ();
  visit (x, radius, [&] (std::uint32_t n) { out.positions.emplace_back (positions_[n].cast<double> ()); });
  return out.positions.size ();
}

void
CellGrid::gatherIndices (const Eigen::Vector3d& x, double radius, std::vector<std::uint32_t>& out) const
{
  out.clear ();
  visit (x, radius, [&] (std::uint32_t n) { out.push_back (indices_[n]); });
}

} // namespace mls
} // namespace pcl_ppss
