// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/detail/point_layer_contexts.h>
#include <pcl_ppss/common/detail/parallel_for.h>
#include <pcl_ppss/common/thread_count.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl_ppss {
namespace codec {
namespace detail {

namespace {

std::uint64_t
hashCode (std::uint64_t code)
{
  return (code + 1) * 0x9E3779B97F4A7C15ull;
}

/** \brief Centre of cell \a cell of \a level (cells of 2^(depth - level) grid steps), in space. */
Eigen::Vector3d
cellCentre (const QuantizationGrid& grid, const std::array<std::uint32_t, 3>& cell, unsigned int level)
{
  const double span = std::ldexp (1.0, static_cast<int> (grid.depth - level));
  Eigen::Vector3d centre;
  for (int axis = 0; axis < 3; ++axis)
    centre[axis] = grid.origin[axis] + grid.step * (static_cast<double> (cell[axis]) * span + 0.5 * (span - 1.0));
  return centre;
}

/** \brief Bin of a distance to the tangent plane over the child's edge: classes 1..5. */
std::uint8_t
planeClass (double ratio)
{
  if (ratio < 0.5)
    return plane_distance;
  if (ratio < 1.0)
    return plane_distance + 1;
  if (ratio < 2.0)
    return plane_distance + 2;
  if (ratio < 4.0)
    return plane_distance + 3;
  return plane_distance + 4;
}

/** \brief The index in the next level of child \a child of node \a node (-1: none or not occupied). */
std::int32_t
childIndex (std::int32_t node, std::uint32_t child, const std::vector<std::uint8_t>& masks,
            const std::vector<std::uint32_t>& first_child)
{
  if (node < 0)
    return -1;
  const std::uint32_t mask = masks[static_cast<std::size_t> (node)];
  if (!((mask >> child) & 1u))
    return -1;
  const auto before = static_cast<std::uint32_t> (__builtin_popcount (mask & ((1u << child) - 1u)));
  return static_cast<std::int32_t> (first_child[static_cast<std::size_t> (node)] + before);
}

/** \brief The links of child \a child of node \a p (its own index being set by the caller). */
void
linkChild (const std::vector<NodeContext>& parents, std::size_t p, std::uint32_t child,
           const std::vector<std::uint8_t>& masks, const std::vector<std::uint32_t>& first_child, NodeContext& out)
{
  const NodeContext& parent = parents[p];
  const auto self = static_cast<std::int32_t> (p);
  out.neighbours = 0;
  for (unsigned int axis = 0; axis < 3; ++axis)
  {
    const std::uint32_t bit = 1u << axis, side = (child >> axis) & 1u;
    // -axis: a sibling when the child is on the + side, else a child of the parent's -axis neighbour.
    out.faces[2 * axis] = childIndex (side ? self : parent.faces[2 * axis], child ^ bit, masks, first_child);
    out.faces[2 * axis + 1] = childIndex (side ? parent.faces[2 * axis + 1] : self, child ^ bit, masks, first_child);
    out.lower[bit] = out.faces[2 * axis];
    for (unsigned int k = 0; k < 2; ++k)
      if (out.faces[2 * axis + k] >= 0)
        out.neighbours = static_cast<std::uint8_t> (out.neighbours | (1u << (2 * axis + k)));
  }
  for (std::uint32_t offset : {3u, 5u, 6u, 7u})
  {
    const std::uint32_t parent_offset = offset & ~child;
    out.lower[offset] =
      childIndex (parent_offset == 0 ? self : parent.lower[parent_offset], child ^ offset, masks, first_child);
  }
}

} // namespace

void
CodeIndex::assign (const std::uint64_t* codes, std::size_t count)
{
  unsigned int bits = 4;
  while ((std::size_t{1} << bits) < 2 * count)
    ++bits;
  shift_ = 64 - bits;
  slots_.assign (std::size_t{1} << bits, Slot ());
  const std::size_t mask = slots_.size () - 1;
  for (std::size_t i = 0; i < count; ++i)
  {
    std::size_t slot = static_cast<std::size_t> (hashCode (codes[i]) >> shift_);
    while (slots_[slot].key != 0 && slots_[slot].key != codes[i] + 1)
      slot = (slot + 1) & mask;
    slots_[slot].key = codes[i] + 1;
    slots_[slot].value = i;
  }
}

std::int64_t
CodeIndex::find (std::uint64_t code) const
{
  if (slots_.empty ())
    return -1;
  const std::size_t mask = slots_.size () - 1;
  for (std::size_t slot = static_cast<std::size_t> (hashCode (code) >> shift_);; slot = (slot + 1) & mask)
  {
    if (slots_[slot].key == code + 1)
      return static_cast<std::int64_t> (slots_[slot].value);
    if (slots_[slot].key == 0)
      return -1;
  }
}

SurfaceIndex::SurfaceIndex (const SurfaceHint& hint, const QuantizationGrid& grid) : grid_ (grid)
{
  const std::size_t n = std::min (hint.positions.size (), hint.normals.size ());
  const double top = std::ldexp (1.0, static_cast<int> (grid.depth)) - 1.0;
  std::vector<std::pair<std::uint64_t, std::size_t>> order;
  order.reserve (n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const Eigen::Vector3d p = hint.positions[i].cast<double> (), normal = hint.normals[i].cast<double> ();
    if (!p.allFinite () || !normal.allFinite () || !(normal.norm () > 0.0))
      continue;
    std::array<std::uint32_t, 3> cell;
    for (int axis = 0; axis < 3; ++axis)
    {
      const double k = std::round ((p[axis] - grid.origin[axis]) / grid.step);
      cell[axis] = static_cast<std::uint32_t> (std::min (std::max (k, 0.0), top));
    }
    order.emplace_back (interleave (cell), i);
  }
  std::sort (order.begin (), order.end ());
  codes_.reserve (order.size ());
  for (const auto& entry : order)
  {
    codes_.push_back (entry.first);
    positions_.push_back (hint.positions[entry.second].cast<double> ());
    normals_.push_back (hint.normals[entry.second].cast<double> ().normalized ());
  }
  // The finest level whose occupied cells hold 4 surface points or more on average.
  for (fine_level_ = grid.depth; fine_level_ > 0; --fine_level_)
  {
    const unsigned int shift = 3 * (grid.depth - fine_level_);
    std::size_t distinct = 0;
    for (std::size_t i = 0; i < codes_.size (); ++i)
      distinct += (i == 0 || (codes_[i] >> shift) != (codes_[i - 1] >> shift)) ? 1 : 0;
    if (4 * distinct <= codes_.size ())
      break;
  }
}

void
SurfaceIndex::buildBuckets (unsigned int level, Buckets& buckets) const
{
  buckets.level = level;
  const unsigned int shift = 3 * (grid_.depth - level);
  std::vector<std::uint64_t> keys;
  buckets.begin.clear ();
  for (std::size_t i = 0; i < codes_.size (); ++i)
    if (i == 0 || (codes_[i] >> shift) != (codes_[i - 1] >> shift))
    {
      keys.push_back (codes_[i] >> shift);
      buckets.begin.push_back (static_cast<std::uint32_t> (i));
    }
  buckets.begin.push_back (static_cast<std::uint32_t> (codes_.size ()));
  buckets.index.assign (keys.data (), keys.size ());
}

void
SurfaceIndex::gather (const std::array<std::uint32_t, 3>& bucket, std::uint32_t octant, const Buckets& buckets,
                      Candidates& candidates) const
{
  const std::uint64_t key = (interleave (bucket) << 4) | octant;
  if (key == candidates.bucket)
    return;
  candidates.bucket = key;
  candidates.count = 0;
  candidates.centre = {0, 0};
  const std::int64_t top = (std::int64_t{1} << buckets.level) - 1;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
      {
        const int d[3] = {dx, dy, dz};
        bool skip = false; // with an octant (bit 3 set), only the 2 x 2 x 2 buckets on its sides
        for (int axis = 0; axis < 3 && (octant & 8u); ++axis)
          skip = skip || d[axis] == (((octant >> axis) & 1u) ? -1 : 1);
        const std::int64_t c[3] = {std::int64_t{bucket[0]} + dx, std::int64_t{bucket[1]} + dy,
                                   std::int64_t{bucket[2]} + dz};
        if (skip || std::min ({c[0], c[1], c[2]}) < 0 || std::max ({c[0], c[1], c[2]}) > top)
          continue;
        const std::int64_t slot = buckets.index.find (interleave (
          {static_cast<std::uint32_t> (c[0]), static_cast<std::uint32_t> (c[1]), static_cast<std::uint32_t> (c[2])}));
        if (slot < 0)
          continue;
        candidates.ranges[candidates.count++] = {buckets.begin[slot], buckets.begin[slot + 1]};
        if (dx == 0 && dy == 0 && dz == 0)
          candidates.centre = candidates.ranges[candidates.count - 1];
      }
}

void
SurfaceIndex::childClassesByPlane (std::uint64_t node, unsigned int level, const Buckets& buckets,
                                   Candidates& candidates, NodeContext& out, std::array<std::uint32_t, 8>& held) const
{
  const auto cell = deinterleave (node);
  const unsigned int up = level - buckets.level;
  // Two levels below the buckets or more: the node is in one octant of its bucket, and the nearest
  // surface point about it in the 8 buckets on that octant's sides.
  std::uint32_t octant = 0;
  if (up >= 2)
    for (unsigned int axis = 0; axis < 3; ++axis)
      octant |= ((cell[axis] >> (up - 1)) & 1u) << axis | 8u;
  gather ({cell[0] >> up, cell[1] >> up, cell[2] >> up}, octant, buckets, candidates);
  const unsigned int node_shift = 3 * (grid_.depth - level);
  for (std::size_t i = candidates.centre[0]; i < candidates.centre[1]; ++i)
    if ((codes_[i] >> node_shift) == node)
      ++held[(codes_[i] >> (node_shift - 3)) & 7u];
  // Each child's own nearest surface point while children are about the surface's spacing or larger;
  // below, the parent's nearest for all eight (they would mostly agree).
  const std::uint32_t own = level <= fine_level_ + 1 ? 8 : 1;
  // The children's centres: the parent's, a quarter of its edge along each axis either way.
  const double edge = grid_.step * std::ldexp (1.0, static_cast<int> (grid_.depth - level - 1));
  const Eigen::Vector3d parent_centre = cellCentre (grid_, cell, level);
  Eigen::Vector3d centres[8];
  double best[8];
  std::size_t nearest[8];
  for (std::uint32_t child = 0; child < 8; ++child)
  {
    for (unsigned int axis = 0; axis < 3; ++axis)
      centres[child][axis] = parent_centre[axis] + (((child >> axis) & 1u) ? 0.5 * edge : -0.5 * edge);
    best[child] = std::numeric_limits<double>::infinity ();
    nearest[child] = codes_.size ();
  }
  // Far below the spacing, one query for all the nodes of an ancestor an eighth of a bucket wide.
  const unsigned int query_level = std::min (level, fine_level_ + 3), query_up = level - query_level;
  const std::uint64_t query = node >> (3 * query_up);
  if (own == 1 && query == candidates.query)
    nearest[0] = candidates.nearest;
  else
  {
    if (own == 1)
      centres[0] = cellCentre (grid_, {cell[0] >> query_up, cell[1] >> query_up, cell[2] >> query_up}, query_level);
    for (unsigned int r = 0; r < candidates.count; ++r)
      for (std::size_t i = candidates.ranges[r][0]; i < candidates.ranges[r][1]; ++i)
        for (std::uint32_t child = 0; child < own; ++child)
        {
          const double d = (positions_[i] - centres[child]).squaredNorm ();
          if (d < best[child])
            best[child] = d, nearest[child] = i;
        }
    if (own == 1)
      candidates.query = query, candidates.nearest = nearest[0];
  }
  if (own == 1)
  {
    for (unsigned int axis = 0; axis < 3; ++axis)
      centres[0][axis] = parent_centre[axis] - 0.5 * edge;
    std::fill (nearest + 1, nearest + 8, nearest[0]);
  }
  for (std::uint32_t child = 0; child < 8; ++child)
    if (nearest[child] != codes_.size ())
    {
      const std::size_t i = nearest[child];
      out.surface[child] = planeClass (std::abs (normals_[i].dot (centres[child] - positions_[i])) / edge);
    }
}

void
linkChildren (const std::vector<NodeContext>& parents, const std::vector<std::uint8_t>& masks,
              std::vector<NodeContext>& children)
{
  std::vector<std::uint32_t> first_child (masks.size ());
  std::uint32_t total = 0;
  for (std::size_t p = 0; p < masks.size (); ++p)
  {
    first_child[p] = total;
    total += static_cast<std::uint32_t> (__builtin_popcount (masks[p]));
  }
  children.assign (total, NodeContext ());
  for (std::size_t p = 0; p < masks.size (); ++p)
  {
    std::uint32_t index = first_child[p];
    for (std::uint32_t child = 0; child < 8; ++child)
      if ((masks[p] >> child) & 1u)
        linkChild (parents, p, child, masks, first_child, children[index++]);
  }
}

void
SurfaceIndex::surfaceClasses (const std::vector<std::uint64_t>& nodes, unsigned int level, int threads,
                              std::vector<NodeContext>& contexts) const
{
  if (empty ())
    return;
  // The tangent planes once children are a quarter of a bucket of the fine level (about half the
  // surface's spacing) or smaller; above, whether a child holds surface points says more.
  const bool by_plane = level + 1 >= fine_level_ + 2;
  Buckets content, planes;
  if (by_plane)
    buildBuckets (std::min (level, fine_level_), planes);
  else
    buildBuckets (level, content);
  const unsigned int child_shift = 3 * (grid_.depth - level - 1);
  pcl_ppss::detail::parallelFor<Candidates> (
    0, nodes.size (), threads, 1024, [&] (std::size_t i, Candidates& candidates) {
      NodeContext& context = contexts[i];
      context.surface.fill (no_surface);
      // How many surface points the child holds (none, 1-2, 3 or more), with its distance class.
      std::array<std::uint32_t, 8> held{};
      if (by_plane)
        childClassesByPlane (nodes[i], level, planes, candidates, context, held);
      else
      {
        const std::int64_t slot = content.index.find (nodes[i]);
        if (slot >= 0)
          for (std::size_t k = content.begin[slot]; k < content.begin[slot + 1]; ++k)
            ++held[(codes_[k] >> child_shift) & 7u];
      }
      for (std::uint32_t child = 0; child < 8; ++child)
        if (held[child] > 0)
          context.surface[child] =
            static_cast<std::uint8_t> (context.surface[child] + cell_holds_surface * (held[child] < 3 ? 1 : 2));
    });
}

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
