// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/tiling.h>
#include <pcl_ppss/mls/point_spacing.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <numeric>
#include <unordered_map>

namespace pcl_ppss {
namespace codec {

double
TileBox::distance (double x, double y) const
{
  const double dx = std::max ({0.0, min.x () - x, x - max.x ()});
  const double dy = std::max ({0.0, min.y () - y, y - max.y ()});
  return std::hypot (dx, dy);
}

namespace {

/** The cloud's box in x and y. */
TileBox
boxOf (const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  TileBox box;
  box.min = Eigen::Vector2d::Constant (std::numeric_limits<double>::max ());
  box.max = Eigen::Vector2d::Constant (std::numeric_limits<double>::lowest ());
  for (const auto& p : cloud)
  {
    box.min = box.min.cwiseMin (Eigen::Vector2d (p.x, p.y));
    box.max = box.max.cwiseMax (Eigen::Vector2d (p.x, p.y));
  }
  return box;
}

/** The non-empty cells of a grid of side \a size from the box corner, in order of (row, column). */
bool
gridBoxes (const pcl::PointCloud<pcl::PointXYZ>& cloud, const TileBox& box, double size, std::vector<TileBox>& boxes,
           std::string& error)
{
  TileGrid grid;
  if (!tileGrid (box.min, box.max, size, grid, error))
    return false;
  std::vector<std::uint64_t> cells;
  cells.reserve (cloud.size ());
  for (const auto& p : cloud)
    cells.push_back (grid.cellOf (p.x, p.y));
  std::sort (cells.begin (), cells.end ());
  cells.erase (std::unique (cells.begin (), cells.end ()), cells.end ());
  for (const std::uint64_t c : cells)
    boxes.push_back (grid.boxOf (c));
  return true;
}

/** Median splits of the longer side (ties by index) until no box holds more than \a budget points;
 * the boxes in order of their lower corner. */
std::vector<TileBox>
budgetBoxes (const pcl::PointCloud<pcl::PointXYZ>& cloud, const TileBox& box, std::size_t budget)
{
  struct Node
  {
    TileBox box;
    std::vector<std::uint32_t> points;
  };
  std::vector<Node> stack (1);
  stack[0].box = box;
  stack[0].points.resize (cloud.size ());
  std::iota (stack[0].points.begin (), stack[0].points.end (), 0u);
  std::vector<TileBox> leaves;
  while (!stack.empty ())
  {
    Node node = std::move (stack.back ());
    stack.pop_back ();
    const Eigen::Vector2d extent = node.box.max - node.box.min;
    const int axis = extent.y () > extent.x () ? 1 : 0;
    const auto coord = [&] (std::uint32_t i) { return axis == 0 ? cloud[i].x : cloud[i].y; };
    std::sort (node.points.begin (), node.points.end (), [&] (std::uint32_t a, std::uint32_t b) {
      return coord (a) < coord (b) || (coord (a) == coord (b) && a < b);
    });
    const auto first_above =
      std::upper_bound (node.points.begin (), node.points.end (), node.points.front (),
                        [&] (std::uint32_t a, std::uint32_t b) { return coord (a) < coord (b); });
    if (node.points.size () <= budget || first_above == node.points.end ())
    {
      leaves.push_back (node.box);
      continue;
    }
    // The split: the median's coordinate, or the first one above the smallest when they are equal;
    // where that is the box's edge (the points above it all on the edge), the middle between it and
    // the point below, so that no box is of width 0.
    auto middle = node.points.begin () + static_cast<std::ptrdiff_t> (node.points.size () / 2);
    double split = coord (*middle) > coord (node.points.front ()) ? coord (*middle) : coord (*first_above);
    middle = std::lower_bound (node.points.begin (), node.points.end (), split,
                               [&] (std::uint32_t a, double v) { return coord (a) < v; });
    if (split >= node.box.max[axis])
      split = 0.5 * (static_cast<double> (coord (*std::prev (middle))) + split);
    Node low, high;
    low.box = high.box = node.box;
    low.box.max[axis] = high.box.min[axis] = split;
    low.points.assign (node.points.begin (), middle);
    high.points.assign (middle, node.points.end ());
    stack.push_back (std::move (high));
    stack.push_back (std::move (low));
  }
  std::sort (leaves.begin (), leaves.end (), [] (const TileBox& a, const TileBox& b) {
    return a.min.y () < b.min.y () || (a.min.y () == b.min.y () && a.min.x () < b.min.x ());
  });
  return leaves;
}

double
boxDistance (const TileBox& a, const TileBox& b)
{
  const double dx = std::max ({0.0, a.min.x () - b.max.x (), b.min.x () - a.max.x ()});
  const double dy = std::max ({0.0, a.min.y () - b.max.y (), b.min.y () - a.max.y ()});
  return std::hypot (dx, dy);
}

/** A hash of x-y cells of side \a side over points (or boxes), for the neighbour queries. */
struct CellIndex
{
  double side = 1.0;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells;

  static std::uint64_t key (std::int64_t i, std::int64_t j)
  {
    return (static_cast<std::uint64_t> (i) << 32) ^ static_cast<std::uint64_t> (j & 0xffffffff);
  }
  std::int64_t cell (double v) const { return static_cast<std::int64_t> (std::floor (v / side)); }
  /** Calls \a visit (id) for every entry in the cells that meet [lo, hi]. */
  template <typename Visit>
  void visit (const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, Visit visit) const
  {
    for (std::int64_t j = cell (lo.y ()); j <= cell (hi.y ()); ++j)
      for (std::int64_t i = cell (lo.x ()); i <= cell (hi.x ()); ++i)
        if (const auto it = cells.find (key (i, j)); it != cells.end ())
          for (const std::uint32_t id : it->second)
            visit (id);
  }
};

} // namespace

std::uint64_t
TileGrid::cellOf (double x, double y) const
{
  const auto i = std::min<std::uint64_t> (columns - 1, static_cast<std::uint64_t> ((x - origin.x ()) / size));
  const auto j = std::min<std::uint64_t> (rows - 1, static_cast<std::uint64_t> ((y - origin.y ()) / size));
  return j * columns + i;
}

TileBox
TileGrid::boxOf (std::uint64_t c) const
{
  // Each corner from its own index, so that neighbouring cells share their edges bit for bit.
  const Eigen::Vector2d lower (static_cast<double> (c % columns), static_cast<double> (c / columns));
  TileBox cell;
  cell.min = origin + size * lower;
  cell.max = origin + size * (lower + Eigen::Vector2d::Ones ());
  return cell;
}

bool
tileGrid (const Eigen::Vector2d& min, const Eigen::Vector2d& max, double size, TileGrid& grid, std::string& error)
{
  const Eigen::Vector2d extent = max - min;
  const double cols = std::max (1.0, std::ceil (extent.x () / size));
  const double rows = std::max (1.0, std::ceil (extent.y () / size));
  if (cols * rows > 1e7)
  {
    error = "tile size " + std::to_string (size) + " makes more than 10^7 cells; give a larger one";
    return false;
  }
  grid.origin = min;
  grid.size = size;
  grid.columns = static_cast<std::uint64_t> (cols);
  grid.rows = static_cast<std::uint64_t> (rows);
  return true;
}

double
defaultHalo (const pcl::PointCloud<pcl::PointXYZ>& fullest)
{
  return halo_over_spacing * mls::estimatePointSpacing (fullest);
}

bool
planTiles (const pcl::PointCloud<pcl::PointXYZ>& cloud, const TilingOptions& options, TilePlan& plan,
           std::string& error)
{
  plan = TilePlan ();
  if (cloud.empty ())
  {
    error = "the cloud is empty";
    return false;
  }
  if ((options.tile_size > 0.0) == (options.tile_points > 0) || !(options.halo >= 0.0) ||
      !std::isfinite (options.tile_size))
  {
    error = "give exactly one of a tile size (> 0) and a point budget (> 0), and a halo >= 0";
    return false;
  }
  TileBox box = boxOf (cloud);
  if (options.tile_size > 0.0 && !gridBoxes (cloud, box, options.tile_size, plan.boxes, error))
    return false;
  // A cloud flat in x or y (a wall, a line) still splits into boxes of some width: 1/1000 of its
  // extent on the other axis (which the splits then cut), or 1 (grid cells have the tile size).
  const Eigen::Vector2d extent = box.max - box.min;
  for (int axis = 0; axis < 2; ++axis)
    if (!(extent[axis] > 0.0))
      box.max[axis] = box.min[axis] + (extent[1 - axis] > 0.0 ? 1e-3 * extent[1 - axis] : 1.0);
  if (options.tile_points > 0)
    plan.boxes = budgetBoxes (cloud, box, options.tile_points);
  plan.halo = options.halo;
  if (plan.halo == 0.0)
  {
    // The fullest tile's own points (owners among touching boxes need no halo) set the halo.
    linkNeighbours (plan);
    std::vector<std::vector<std::uint32_t>> own, halo;
    tileMembers (cloud, plan, own, halo);
    const auto fullest =
      std::max_element (own.begin (), own.end (), [] (const auto& a, const auto& b) { return a.size () < b.size (); });
    pcl::PointCloud<pcl::PointXYZ> points;
    for (const std::uint32_t i : *fullest)
      points.push_back (cloud[i]);
    plan.halo = defaultHalo (points);
  }
  linkNeighbours (plan);
  return true;
}

void
linkNeighbours (TilePlan& plan)
{
  const std::size_t n = plan.boxes.size ();
  plan.neighbours.assign (n, {});
  // Boxes in order of their min x: a box within 2 halo of box a starts at most the widest box's
  // width (and 2 halo) before a's min x, so each tile compares a band of boxes, not all of them.
  std::vector<std::uint32_t> order (n);
  std::iota (order.begin (), order.end (), 0u);
  const auto min_x = [&] (std::uint32_t i) { return plan.boxes[i].min.x (); };
  std::stable_sort (order.begin (), order.end (),
                    [&] (std::uint32_t a, std::uint32_t b) { return min_x (a) < min_x (b); });
  double widest = 0.0;
  for (const auto& box : plan.boxes)
    widest = std::max (widest, box.max.x () - box.min.x ());
  const double reach = 2.0 * plan.halo;
  for (std::size_t a = 0; a < n; ++a)
  {
    const TileBox& box = plan.boxes[a];
    const double from = box.min.x () - reach - widest;
    const double slack = 1e-9 * (std::abs (from) + widest + reach); // rounding of the widths: compare a few more
    auto b = std::lower_bound (order.begin (), order.end (), from - slack,
                               [&] (std::uint32_t i, double v) { return min_x (i) < v; });
    for (; b != order.end () && min_x (*b) <= box.max.x () + reach + slack; ++b)
      if (*b != a && boxDistance (box, plan.boxes[*b]) <= reach)
        plan.neighbours[a].push_back (*b);
    std::sort (plan.neighbours[a].begin (), plan.neighbours[a].end ());
  }
}

namespace {

/** Places that stand for every part of [lo, hi] split at \a cuts: each cut within it, its ends, and
 * the middle between two neighbouring ones. */
std::vector<double>
axisSamples (double lo, double hi, std::vector<double> cuts)
{
  cuts.push_back (lo);
  cuts.push_back (hi);
  cuts.erase (std::remove_if (cuts.begin (), cuts.end (), [&] (double c) { return c < lo || c > hi; }), cuts.end ());
  std::sort (cuts.begin (), cuts.end ());
  cuts.erase (std::unique (cuts.begin (), cuts.end ()), cuts.end ());
  std::vector<double> samples;
  for (std::size_t i = 0; i < cuts.size (); ++i)
  {
    samples.push_back (cuts[i]);
    if (i + 1 < cuts.size ())
      samples.push_back (0.5 * (cuts[i] + cuts[i + 1]));
  }
  return samples;
}

} // namespace

bool
ownsPartOf (const TilePlan& plan, std::uint32_t t, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi)
{
  const TileBox& own = plan.boxes[t];
  const Eigen::Vector2d a = lo.cwiseMax ((own.min.array () - plan.halo).matrix ());
  const Eigen::Vector2d b = hi.cwiseMin ((own.max.array () + plan.halo).matrix ());
  if ((a.array () > b.array ()).any ())
    return false;
  std::vector<std::uint32_t> near = plan.neighbours[t];
  near.push_back (t);
  // The boxes' edges cut [a, b] into parts (open cells, open edges, corners) that each lie wholly
  // inside or outside every box: one place stands for each.
  std::vector<double> cuts[2];
  for (const std::uint32_t n : near)
    for (int axis = 0; axis < 2; ++axis)
    {
      cuts[axis].push_back (plan.boxes[n].min[axis]);
      cuts[axis].push_back (plan.boxes[n].max[axis]);
    }
  for (const double x : axisSamples (a.x (), b.x (), cuts[0]))
    for (const double y : axisSamples (a.y (), b.y (), cuts[1]))
    {
      std::uint32_t owner = std::numeric_limits<std::uint32_t>::max ();
      for (const std::uint32_t n : near)
        if (plan.boxes[n].distance (x, y) == 0.0)
          owner = std::min (owner, n);
      if (owner == t || owner == std::numeric_limits<std::uint32_t>::max ())
        return true;
    }
  return false;
}

std::uint32_t
ownerOf (const TilePlan& plan, std::uint32_t t, double x, double y)
{
  std::uint32_t best = t;
  double best_distance = plan.boxes[t].distance (x, y);
  for (const std::uint32_t n : plan.neighbours[t])
  {
    const double d = plan.boxes[n].distance (x, y);
    if (d < best_distance || (d == best_distance && n < best))
    {
      best = n;
      best_distance = d;
    }
  }
  return best;
}

void
tileMembers (const pcl::PointCloud<pcl::PointXYZ>& cloud, const TilePlan& plan,
             std::vector<std::vector<std::uint32_t>>& own, std::vector<std::vector<std::uint32_t>>& halo)
{
  own.assign (plan.boxes.size (), {});
  halo.assign (plan.boxes.size (), {});
  CellIndex index;
  // Cells about the halo's width (at least a quarter of a mean tile's side, so that a tile spans
  // few of them even with a tiny or zero halo).
  double mean_side = 0.0;
  for (const auto& box : plan.boxes)
    mean_side += (box.max - box.min).maxCoeff () / static_cast<double> (plan.boxes.size ());
  index.side = std::max ({plan.halo, 0.25 * mean_side, 1e-9});
  for (std::uint32_t i = 0; i < cloud.size (); ++i)
    index.cells[CellIndex::key (index.cell (cloud[i].x), index.cell (cloud[i].y))].push_back (i);
  for (std::uint32_t t = 0; t < plan.boxes.size (); ++t)
  {
    const TileBox& box = plan.boxes[t];
    const Eigen::Vector2d margin = Eigen::Vector2d::Constant (plan.halo);
    index.visit (box.min - margin, box.max + margin, [&] (std::uint32_t i) {
      const double d = box.distance (cloud[i].x, cloud[i].y);
      if (d == 0.0 && ownerOf (plan, t, cloud[i].x, cloud[i].y) == t)
        own[t].push_back (i);
      else if (d <= plan.halo)
        halo[t].push_back (i);
    });
    std::sort (own[t].begin (), own[t].end ());
    std::sort (halo[t].begin (), halo[t].end ());
  }
}

} // namespace codec
} // namespace pcl_ppss
