// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/refine/spacing_map.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <unordered_map>
#include <utility>

namespace pcl_ppss {
namespace refine {

namespace {

/** Half the lattice keys' range per axis: nodes farther from the origin are left out. */
constexpr std::int64_t key_half_range = std::int64_t (1) << 20;
/** localSpacings doubles its search radius at most this many times (a ball's cells grow 8x each time). */
constexpr int max_doublings = 4;

/** A node takes the sites within this many lattice steps. */
constexpr double node_reach = 2.0;

} // namespace

double
spacingOfNeighbours (const mls::Neighbourhood& neighbours, const Eigen::Vector3d& x, int k,
                     std::vector<double>& distances)
{
  if (k < 1 || neighbours.size () < static_cast<std::size_t> (k))
    return 0.0;
  distances.clear ();
  for (const auto& p : neighbours.positions)
    distances.push_back ((p - x).squaredNorm ());
  std::nth_element (distances.begin (), distances.begin () + (k - 1), distances.end ());
  return flatSpacing (distances[static_cast<std::size_t> (k - 1)], k);
}

std::vector<double>
localSpacings (const mls::CellGrid& grid, const std::vector<Eigen::Vector3d>& sites, int k, double start_radius)
{
  std::vector<double> spacing (sites.size (), 0.0);
  if (k < 1 || grid.size () < static_cast<std::size_t> (k) || !(start_radius > 0.0))
    return spacing;
  mls::Neighbourhood neighbours;
  std::vector<double> d2;
  for (std::size_t s = 0; s < sites.size (); ++s)
  {
    double radius = start_radius;
    for (int doubling = 0; doubling <= max_doublings; ++doubling, radius *= 2.0)
    {
      const std::size_t found = grid.gather (sites[s], radius, neighbours);
      if (found < static_cast<std::size_t> (k))
      {
        // An isolated site (an outlier, the edge of a scan): the density of what the largest ball holds.
        if (doubling == max_doublings)
          spacing[s] = flatSpacingOfRadius (radius, static_cast<double> (std::max<std::size_t> (found, 1)));
        continue;
      }
      spacing[s] = spacingOfNeighbours (neighbours, sites[s], k, d2);
      break;
    }
  }
  return spacing;
}

std::uint64_t
SpacingMap::keyOf (std::int64_t i, std::int64_t j, std::int64_t k) const
{
  // Offset into [1, 2^21 - 2] (the constructor and at() keep nodes in range), k in the lowest field:
  // the keys, hence the table's layout and probes, the map always had.
  return pcl_ppss::detail::cellKey (k + key_half_range, j + key_half_range, i + key_half_range);
}

SpacingMap::SpacingMap (const std::vector<Eigen::Vector3d>& sites, const std::vector<double>& spacing, double node_step,
                        const Eigen::Vector3d& origin)
  : step_ (node_step), origin_ (origin)
{
  // Sums of w and w log2(spacing) per node, accumulated in site order.
  std::unordered_map<std::uint64_t, std::pair<double, double>> sums;
  const double reach = node_reach * step_, reach2 = reach * reach;
  const auto inRange = [] (std::int64_t v) { return v > -key_half_range && v < key_half_range - 1; };
  for (std::size_t s = 0; s < sites.size () && s < spacing.size (); ++s)
  {
    if (!(spacing[s] > 0.0) || !std::isfinite (spacing[s]))
      continue;
    const double value = std::log2 (spacing[s]);
    const Eigen::Vector3d u = (sites[s] - origin_) / step_;
    std::int64_t lo[3], hi[3];
    bool inside = true;
    for (int a = 0; a < 3; ++a)
    {
      lo[a] = static_cast<std::int64_t> (std::ceil (u[a] - node_reach));
      hi[a] = static_cast<std::int64_t> (std::floor (u[a] + node_reach));
      inside = inside && inRange (lo[a]) && inRange (hi[a]);
    }
    if (!inside)
      continue;
    for (std::int64_t i = lo[0]; i <= hi[0]; ++i)
      for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
        for (std::int64_t k = lo[2]; k <= hi[2]; ++k)
        {
          const Eigen::Vector3d node = origin_ + step_ * Eigen::Vector3d (double (i), double (j), double (k));
          const double d2 = (node - sites[s]).squaredNorm ();
          if (!(d2 < reach2))
            continue;
          const double t = 1.0 - d2 / reach2;
          const double w = t * t;
          auto& sum = sums[keyOf (i, j, k)];
          sum.first += w;
          sum.second += w * value;
        }
  }
  auto nodes = std::make_shared<pcl_ppss::detail::CellTable<double>> (sums.size ());
  for (const auto& [key, sum] : sums)
    nodes->insert (key, sum.second / sum.first);
  count_ = sums.size ();
  nodes_ = std::move (nodes);
  static std::atomic<std::uint64_t> maps_made{0};
  identity_ = ++maps_made;
}

void
SpacingMap::fillCell (const std::int64_t base[3], Cell& cell) const
{
  cell.map = identity_;
  cell.present = 0;
  for (int a = 0; a < 3; ++a)
    cell.base[a] = base[a];
  for (int corner = 0; corner < 8; ++corner)
  {
    const int di = corner & 1, dj = (corner >> 1) & 1, dk = (corner >> 2) & 1;
    const double* found = nodes_->find (keyOf (base[0] + di, base[1] + dj, base[2] + dk));
    if (found == nullptr)
      continue;
    cell.present |= 1u << corner;
    cell.value[corner] = *found;
  }
}

SpacingMap::Cell*
SpacingMap::threadCells ()
{
  thread_local Cell cells[8]; // found once per query: each access of a thread_local costs a TLS lookup
  return cells;
}

double
SpacingMap::at (const Eigen::Vector3d& x) const
{
  if (!nodes_ || count_ == 0)
    return 0.0;
  const Eigen::Vector3d u = (x - origin_) / step_;
  if (!u.allFinite ())
    return 0.0;
  std::int64_t base[3];
  double f[3];
  for (int a = 0; a < 3; ++a)
  {
    const double cell = std::floor (u[a]);
    if (!(cell > double (-key_half_range) && cell < double (key_half_range - 2)))
      return 0.0;
    base[a] = static_cast<std::int64_t> (cell);
    f[a] = u[a] - cell;
  }
  // Queries come in runs about one place (the candidates of one point, which straddle cells): each
  // thread keeps the last cell of each parity class, so the 8 cells about a lattice node stay filled.
  Cell& last = threadCells ()[(base[0] & 1) | ((base[1] & 1) << 1) | ((base[2] & 1) << 2)];
  if (last.map != identity_ || last.base[0] != base[0] || last.base[1] != base[1] || last.base[2] != base[2])
    fillCell (base, last);
  double weight = 0.0, sum = 0.0;
  for (int corner = 0; corner < 8; ++corner)
  {
    if (!(last.present & (1u << corner)))
      continue;
    const int di = corner & 1, dj = (corner >> 1) & 1, dk = (corner >> 2) & 1;
    const double w = (di ? f[0] : 1.0 - f[0]) * (dj ? f[1] : 1.0 - f[1]) * (dk ? f[2] : 1.0 - f[2]);
    weight += w;
    sum += w * last.value[corner];
  }
  if (!(weight > 0.0))
    return 0.0;
  return std::exp2 (sum / weight);
}

TargetSpacing
SpacingMap::target () const
{
  const SpacingMap map = *this; // shares the nodes
  return [map] (const SpacingQuery& query) { return map.at (query.position); };
}

} // namespace refine
} // namespace pcl_ppss
