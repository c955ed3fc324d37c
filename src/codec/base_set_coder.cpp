// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/base_set_coder.h>
#include <pcl_ppss/codec/detail/range_coder.h>

#include <algorithm>
#include <bitset>
#include <cmath>

namespace pcl_ppss {
namespace codec {

using detail::BitTreeModel;
using detail::RangeDecoder;
using detail::RangeEncoder;

namespace {

/** \brief The models of the child masks: one per (depth, children of the parent: 1, 2-4, 5-8). */
class OccupancyModels
{
public:
  OccupancyModels (unsigned int depth, detail::ModelAdaptation adaptation)
    : models_ (3 * std::max (depth, 1u), BitTreeModel (8, adaptation))
  {}
  BitTreeModel& at (unsigned int level, unsigned int parent_children)
  {
    const unsigned int bucket = parent_children <= 1 ? 0 : (parent_children <= 4 ? 1 : 2);
    return models_[3 * level + bucket];
  }

private:
  std::vector<BitTreeModel> models_;
};

unsigned int
childCount (std::uint32_t mask)
{
  return static_cast<unsigned int> (std::bitset<8> (mask).count ());
}

} // namespace

bool
makeQuantizationGrid (const Eigen::Vector3d& min, const Eigen::Vector3d& max, double step, QuantizationGrid& grid,
                      std::string& error)
{
  grid = QuantizationGrid ();
  if (!min.allFinite () || !max.allFinite () || !(step > 0.0) || !std::isfinite (step) || (max - min).minCoeff () < 0.0)
  {
    error = "the quantization grid needs a finite box and a positive step";
    return false;
  }
  const double cells = std::round ((max - min).maxCoeff () / step);
  unsigned int depth = 1;
  while (depth <= max_grid_depth && std::ldexp (1.0, static_cast<int> (depth)) <= cells)
    ++depth;
  if (depth > max_grid_depth)
  {
    error = "the quantization step is too fine for the bounding box (more than 2^21 cells per axis); "
            "use a larger error bound";
    return false;
  }
  grid.origin = min;
  grid.step = step;
  grid.depth = depth;
  return true;
}

std::uint64_t
mortonCode (const Eigen::Vector3i& cell, unsigned int depth)
{
  std::uint64_t code = 0;
  for (unsigned int b = 0; b < depth; ++b)
    for (int axis = 0; axis < 3; ++axis)
      code |= static_cast<std::uint64_t> ((static_cast<std::uint32_t> (cell[axis]) >> b) & 1u) << (3 * b + axis);
  return code;
}

Eigen::Vector3i
mortonCell (std::uint64_t code, unsigned int depth)
{
  Eigen::Vector3i cell = Eigen::Vector3i::Zero ();
  for (unsigned int b = 0; b < depth; ++b)
    for (int axis = 0; axis < 3; ++axis)
      cell[axis] |= static_cast<int> (((code >> (3 * b + axis)) & 1u) << b);
  return cell;
}

std::vector<std::uint64_t>
quantizeToCells (const std::vector<Eigen::Vector3d>& points, const QuantizationGrid& grid)
{
  std::vector<std::uint64_t> codes;
  codes.reserve (points.size ());
  const double top = std::ldexp (1.0, static_cast<int> (grid.depth)) - 1.0;
  for (const auto& p : points)
  {
    Eigen::Vector3i cell;
    for (int axis = 0; axis < 3; ++axis)
    {
      const double k = std::round ((p[axis] - grid.origin[axis]) / grid.step);
      cell[axis] = static_cast<int> (std::min (std::max (k, 0.0), top));
    }
    codes.push_back (mortonCode (cell, grid.depth));
  }
  std::sort (codes.begin (), codes.end ());
  codes.erase (std::unique (codes.begin (), codes.end ()), codes.end ());
  return codes;
}

std::vector<std::uint8_t>
encodeCells (const std::vector<std::uint64_t>& codes, unsigned int depth, detail::ModelAdaptation adaptation)
{
  std::vector<std::uint8_t> out;
  RangeEncoder encoder (out);
  OccupancyModels models (depth, adaptation);
  // Level by level: the nodes of a level are the distinct prefixes of the sorted codes, in order.
  std::vector<unsigned int> parent_children (1, 1); // the root is treated as a single child
  for (unsigned int level = 0; level < depth; ++level)
  {
    const unsigned int shift = 3 * (depth - level - 1);
    std::vector<unsigned int> next_children;
    std::size_t node = 0;
    for (std::size_t begin = 0; begin < codes.size (); ++node)
    {
      const std::uint64_t prefix = codes[begin] >> (shift + 3);
      std::uint32_t mask = 0;
      std::size_t end = begin;
      while (end < codes.size () && (codes[end] >> (shift + 3)) == prefix)
      {
        mask |= 1u << ((codes[end] >> shift) & 7u);
        ++end;
      }
      models.at (level, parent_children[node]).encode (encoder, mask);
      const unsigned int children = childCount (mask);
      next_children.insert (next_children.end (), children, children);
      begin = end;
    }
    parent_children.swap (next_children);
  }
  encoder.finish ();
  return out;
}

bool
decodeCells (const std::uint8_t* data, std::size_t size, unsigned int depth, std::size_t count,
             std::vector<std::uint64_t>& codes, std::string& error, detail::ModelAdaptation adaptation)
{
  codes.clear ();
  if (depth == 0 || depth > max_grid_depth)
  {
    error = "base set: grid depth " + std::to_string (depth) + " outside 1.." + std::to_string (max_grid_depth);
    return false;
  }
  RangeDecoder decoder (data, size);
  OccupancyModels models (depth, adaptation);
  std::vector<std::uint64_t> nodes (1, 0);
  std::vector<unsigned int> parent_children (1, 1);
  for (unsigned int level = 0; level < depth; ++level)
  {
    std::vector<std::uint64_t> next;
    std::vector<unsigned int> next_children;
    for (std::size_t node = 0; node < nodes.size (); ++node)
    {
      const std::uint32_t mask = models.at (level, parent_children[node]).decode (decoder);
      if (mask == 0)
      {
        error = "base set: an empty octree node (corrupt data)";
        return false;
      }
      const unsigned int children = childCount (mask);
      if (next.size () + children > count)
      {
        error = "base set: more occupied cells than the " + std::to_string (count) + " points announced";
        return false;
      }
      for (std::uint32_t child = 0; child < 8; ++child)
        if (mask & (1u << child))
        {
          next.push_back ((nodes[node] << 3) | child);
          next_children.push_back (children);
        }
      if (decoder.overrun () > 0)
      {
        error = "base set: the coded occupancy runs past the end of its chunk";
        return false;
      }
    }
    nodes.swap (next);
    parent_children.swap (next_children);
  }
  if (nodes.size () != count)
  {
    error = "base set: " + std::to_string (nodes.size ()) + " cells decoded, " + std::to_string (count) + " announced";
    return false;
  }
  codes.swap (nodes);
  return true;
}

} // namespace codec
} // namespace pcl_ppss
