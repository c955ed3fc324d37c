// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/detail/point_layer_contexts.h>
#include <pcl_ppss/codec/point_layer_coder.h>
#include <pcl_ppss/common/thread_count.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace pcl_ppss {
namespace codec {

using detail::AdaptiveBit;
using detail::MixedBit;
using detail::NodeContext;
using detail::RangeDecoder;
using detail::RangeEncoder;
using detail::SurfaceIndex;

namespace {

constexpr unsigned int count_prefix_bits = 32; ///< a count below 2^32: at most 31 ones of Exp-Golomb prefix

/** \brief Where a child is coded: its node's context, the children coded before it in the node
 * (\a mask), and the masks of the level's nodes coded before (\a masks, by node index). */
struct ChildState
{
  const NodeContext& context;
  const std::vector<std::uint8_t>& masks;
  std::uint32_t mask;
  unsigned int siblings;
  bool surface; ///< the level uses the surface classes
};

/** \brief Whether the child-level neighbour of \a child one step down along the axes of \a offset
 * is occupied: a sibling coded before it, or a child of a lower neighbour of the parent. */
std::uint32_t
lowerNeighbour (const ChildState& state, std::uint32_t child, std::uint32_t offset)
{
  const std::uint32_t neighbour = child ^ offset, parent_offset = offset & ~child;
  if (parent_offset == 0)
    return (state.mask >> neighbour) & 1u;
  const std::int32_t node = state.context.lower[parent_offset];
  return node < 0 ? 0u : (state.masks[static_cast<std::size_t> (node)] >> neighbour) & 1u;
}

/** \brief A decision's two models: of its full context and of a coarser one, blended by how many
 * decisions the first has seen (it takes over as it learns). */
struct ModelPair
{
  MixedBit& fine;
  MixedBit& coarse;
  std::uint32_t probabilityOfZero () const
  {
    // The fine model's weight n / (n + 16) in units of 2^-16, n its decisions (16: the coarse one's).
    static const std::array<std::uint32_t, 256> weights = [] {
      std::array<std::uint32_t, 256> w{};
      for (std::uint32_t n = 0; n < 256; ++n)
        w[n] = (n << 16) / (n + 16);
      return w;
    }();
    const std::uint64_t w = weights[fine.decisions ()];
    return static_cast<std::uint32_t> (
      (w * fine.probabilityOfZero () + ((std::uint64_t{1} << 16) - w) * coarse.probabilityOfZero ()) >> 16);
  }
  void update (bool bit)
  {
    fine.update (bit);
    coarse.update (bit);
  }
};

/** \brief The occupancy models: one MixedBit per (surface class; which of the parent's face
 * neighbours on the child's outer sides are occupied, 3 bits; how many on its inner sides, 0..3;
 * which of the child's lower face neighbours, coded before it, are occupied, 3 bits; how many of its
 * lower edge and corner neighbours, 0..4; occupied siblings coded before it, 0..3+; the child's index), and
 * a coarse one per (surface class, lower face neighbours, siblings, index) blended with it. */
class LayerOccupancyModels
{
public:
  explicit LayerOccupancyModels (detail::ModelAdaptation adaptation)
    : bits_ (detail::surface_class_count * 8 * 4 * 8 * 5 * 4 * 8), coarse_ (detail::surface_class_count * 8 * 4 * 8)
  {
    (void)adaptation;
  }

  ModelPair at (const ChildState& state, std::uint32_t child)
  {
    const NodeContext& context = state.context;
    unsigned int outer = 0, inner = 0, lower = 0;
    for (unsigned int axis = 0; axis < 3; ++axis)
    {
      const std::uint32_t bit = 1u << axis, side = (child >> axis) & 1u; // side 0: -axis, 1: +axis
      outer |= ((context.neighbours >> (2 * axis + side)) & 1u) << axis;
      inner += (context.neighbours >> (2 * axis + 1 - side)) & 1u;
      lower |= lowerNeighbour (state, child, bit) << axis;
    }
    unsigned int edges = 0;
    for (std::uint32_t offset : {3u, 5u, 6u, 7u})
      edges += lowerNeighbour (state, child, offset);
    std::size_t index = (state.surface ? static_cast<std::size_t> (context.surface[child]) : 0);
    index = ((((index * 8 + outer) * 4 + inner) * 8 + lower) * 5 + edges) * 4 + std::min (state.siblings, 3u);
    const std::size_t coarse =
      (((state.surface ? static_cast<std::size_t> (context.surface[child]) : 0) * 8 + lower) * 4 +
       std::min (state.siblings, 3u)) *
        8 +
      child;
    return {bits_[index * 8 + child], coarse_[coarse]};
  }

private:
  std::vector<MixedBit> bits_, coarse_;
};

/** \brief count - 1 of a cell: an adaptive "more than one" bit, then count - 2 as Exp-Golomb with an
 * adaptive unary prefix and raw suffix bits. */
class CountModels
{
public:
  explicit CountModels (detail::ModelAdaptation adaptation)
    : more_ (adaptation), prefix_ (count_prefix_bits, AdaptiveBit (adaptation))
  {}

  void encode (RangeEncoder& encoder, std::uint32_t count)
  {
    encoder.encode (more_, count > 1);
    if (count <= 1)
      return;
    const std::uint64_t value = static_cast<std::uint64_t> (count) - 1; // count - 2 + 1 >= 1
    unsigned int length = 0;
    while ((value >> (length + 1)) != 0)
      ++length;
    for (unsigned int k = 0; k < length; ++k)
      encoder.encode (prefix_[k], true);
    encoder.encode (prefix_[length], false);
    if (length > 16)
    {
      encoder.encodeRaw (static_cast<std::uint32_t> (value >> 16) & ((1u << (length - 16)) - 1u), length - 16);
      encoder.encodeRaw (static_cast<std::uint32_t> (value) & 0xFFFFu, 16);
    }
    else
      encoder.encodeRaw (static_cast<std::uint32_t> (value) & ((1u << length) - 1u), length);
  }

  /** \brief False on a count of 2^32 or more. */
  bool decode (RangeDecoder& decoder, std::uint32_t& count)
  {
    count = 1;
    if (!decoder.decode (more_))
      return true;
    unsigned int length = 0;
    while (decoder.decode (prefix_[length]))
      if (++length == count_prefix_bits)
        return false;
    std::uint64_t value = 1;
    if (length > 16)
    {
      value = (value << (length - 16)) | decoder.decodeRaw (length - 16);
      value = (value << 16) | decoder.decodeRaw (16);
    }
    else
      value = (value << length) | decoder.decodeRaw (length);
    if (value + 1 > std::numeric_limits<std::uint32_t>::max ())
      return false;
    count = static_cast<std::uint32_t> (value + 1);
    return true;
  }

private:
  AdaptiveBit more_;
  std::vector<AdaptiveBit> prefix_;
};

/** \brief The mask of a node's children: 8 decisions by \a decide (the encoder's or the decoder's),
 * the last skipped when it must be 1 (a node is never empty). */
template <typename Decide>
std::uint32_t
codeNode (LayerOccupancyModels& models, const NodeContext& context, const std::vector<std::uint8_t>& masks,
          bool surface, Decide&& decide)
{
  ChildState state{context, masks, 0, 0, surface};
  for (std::uint32_t child = 0; child < 8; ++child)
  {
    const bool occupied = (child == 7 && state.siblings == 0) ? true : decide (models.at (state, child), child);
    state.mask |= static_cast<std::uint32_t> (occupied) << child;
    state.siblings += occupied ? 1 : 0;
  }
  return state.mask;
}

/** \brief The child masks of a level's nodes (the distinct prefixes of \a codes shifted by
 * \a shift + 3) and the next level's nodes. */
void
levelMasks (const std::vector<std::uint64_t>& codes, unsigned int shift, std::vector<std::uint8_t>& masks,
            std::vector<std::uint64_t>& next)
{
  masks.clear ();
  next.clear ();
  for (std::size_t begin = 0; begin < codes.size ();)
  {
    const std::uint64_t prefix = codes[begin] >> (shift + 3);
    std::uint32_t mask = 0;
    std::size_t end = begin;
    for (; end < codes.size () && (codes[end] >> (shift + 3)) == prefix; ++end)
      mask |= 1u << ((codes[end] >> shift) & 7u);
    masks.push_back (static_cast<std::uint8_t> (mask));
    for (std::uint32_t child = 0; child < 8; ++child)
      if ((mask >> child) & 1u)
        next.push_back ((prefix << 3) | child);
    begin = end;
  }
}

/** \brief -log2 of the probability of a decision of probability (p + 1/2) / 2^12, p < 2^12 (the
 * encoder's estimates, their 12 high bits). */
const std::vector<float>&
costTable ()
{
  static const std::vector<float> table = [] {
    std::vector<float> t (std::size_t{1} << 12);
    for (std::size_t p = 0; p < t.size (); ++p)
      t[p] = static_cast<float> (-std::log2 ((static_cast<double> (p) + 0.5) / static_cast<double> (t.size ())));
    return t;
  }();
  return table;
}

/** \brief The bits a level's masks would take from the models' present state (a copy of them). */
double
trialCost (LayerOccupancyModels models, const std::vector<NodeContext>& contexts,
           const std::vector<std::uint8_t>& masks, bool surface)
{
  const std::vector<float>& cost = costTable ();
  double bits = 0.0;
  for (std::size_t node = 0; node < masks.size (); ++node)
    codeNode (models, contexts[node], masks, surface, [&] (ModelPair model, std::uint32_t child) {
      const bool occupied = ((masks[node] >> child) & 1u) != 0;
      const std::uint32_t p0 = model.probabilityOfZero ();
      bits += cost[(occupied ? MixedBit::one - p0 : p0) >> 4];
      model.update (occupied);
      return occupied;
    });
  return bits;
}

bool
fail (std::string& error, const std::string& message)
{
  error = "points layer: " + message;
  return false;
}

/** \brief The octree levels of \a size bytes into \a cells; false on a malformed stream. */
bool
decodeOctree (RangeDecoder& decoder, const QuantizationGrid& grid, std::size_t cell_count, const SurfaceIndex& surface,
              const PointLayerOptions& options, std::vector<std::uint64_t>& cells, std::string& error)
{
  LayerOccupancyModels models (options.adaptation);
  AdaptiveBit surface_flag (options.adaptation);
  const int threads = threadCount (options.threads);
  std::vector<std::uint64_t> nodes (1, 0), next;
  std::vector<std::uint8_t> masks;
  std::vector<NodeContext> contexts (1), next_contexts;
  for (unsigned int level = 0; level < grid.depth; ++level)
  {
    if (options.surface_contexts)
      surface.surfaceClasses (nodes, level, threads, contexts);
    masks.assign (nodes.size (), 0);
    next.clear ();
    const bool use_surface = !surface.empty () && options.surface_contexts && decoder.decode (surface_flag);
    for (std::size_t node = 0; node < nodes.size (); ++node)
    {
      const std::uint32_t mask =
        codeNode (models, contexts[node], masks, use_surface, [&] (ModelPair model, std::uint32_t) {
          const bool bit = decoder.decodeWithProbability (model.probabilityOfZero ());
          model.update (bit);
          return bit;
        });
      masks[node] = static_cast<std::uint8_t> (mask);
      for (std::uint32_t child = 0; child < 8; ++child)
        if ((mask >> child) & 1u)
          next.push_back ((nodes[node] << 3) | child);
      if (next.size () > cell_count)
        return fail (error, "more occupied cells than the " + std::to_string (cell_count) + " announced");
      if (decoder.overrun () > 0)
        return fail (error, "the coded occupancy runs past the end of its data");
    }
    nodes.swap (next);
    detail::linkChildren (contexts, masks, next_contexts);
    contexts.swap (next_contexts);
  }
  if (nodes.size () != cell_count)
    return fail (error,
                 std::to_string (nodes.size ()) + " cells decoded, " + std::to_string (cell_count) + " announced");
  cells.swap (nodes);
  return true;
}

} // namespace

std::size_t
PointLayer::pointCount () const
{
  std::size_t total = 0;
  for (const std::uint32_t count : counts)
    total += count;
  return total;
}

PointLayer
quantizePointLayer (const std::vector<Eigen::Vector3d>& points, const QuantizationGrid& grid)
{
  PointLayer layer;
  layer.grid = grid;
  if (grid.depth == 0 || grid.depth > max_grid_depth || !(grid.step > 0.0))
    return layer;
  std::vector<std::uint64_t> codes;
  codes.reserve (points.size ());
  const double top = std::ldexp (1.0, static_cast<int> (grid.depth)) - 1.0;
  for (const auto& p : points)
  {
    if (!p.allFinite ())
      continue;
    std::array<std::uint32_t, 3> cell;
    for (int axis = 0; axis < 3; ++axis)
    {
      const double k = std::round ((p[axis] - grid.origin[axis]) / grid.step);
      cell[axis] = static_cast<std::uint32_t> (std::min (std::max (k, 0.0), top));
    }
    codes.push_back (detail::interleave (cell));
  }
  std::sort (codes.begin (), codes.end ());
  for (std::size_t i = 0; i < codes.size (); ++i)
    if (i > 0 && codes[i] == codes[i - 1] && layer.counts.back () < std::numeric_limits<std::uint32_t>::max ())
      ++layer.counts.back ();
    else if (i == 0 || codes[i] != codes[i - 1])
    {
      layer.codes.push_back (codes[i]);
      layer.counts.push_back (1);
    }
  return layer;
}

std::vector<Eigen::Vector3f>
pointLayerPositions (const PointLayer& layer)
{
  std::vector<Eigen::Vector3f> positions;
  positions.reserve (layer.pointCount ());
  for (std::size_t i = 0; i < layer.codes.size (); ++i)
  {
    const auto cell = detail::deinterleave (layer.codes[i]);
    const Eigen::Vector3f p = layer.grid.position (
      Eigen::Vector3i (static_cast<int> (cell[0]), static_cast<int> (cell[1]), static_cast<int> (cell[2])));
    const std::uint32_t count = i < layer.counts.size () ? layer.counts[i] : 1;
    positions.insert (positions.end (), count, p);
  }
  return positions;
}

std::vector<std::uint8_t>
encodePointLayer (const PointLayer& layer, const SurfaceHint& surface, const PointLayerOptions& options)
{
  std::vector<std::uint8_t> out;
  RangeEncoder encoder (out);
  const unsigned int depth = layer.grid.depth;
  const SurfaceIndex index (options.surface_contexts ? surface : SurfaceHint (), layer.grid);
  LayerOccupancyModels models (options.adaptation);
  AdaptiveBit surface_flag (options.adaptation);
  const int threads = threadCount (options.threads);
  std::vector<std::uint64_t> nodes (1, 0), next;
  std::vector<std::uint8_t> masks;
  std::vector<NodeContext> contexts (1), next_contexts;
  for (unsigned int level = 0; level < depth && !layer.codes.empty (); ++level)
  {
    if (options.surface_contexts)
      index.surfaceClasses (nodes, level, threads, contexts);
    levelMasks (layer.codes, 3 * (depth - level - 1), masks, next);
    bool use_surface = false;
    if (!index.empty () && options.surface_contexts)
    {
      // The encoder's choice, per level: the surface classes where they cost fewer bits than none.
      use_surface = trialCost (models, contexts, masks, true) < trialCost (models, contexts, masks, false);
      encoder.encode (surface_flag, use_surface);
    }
    for (std::size_t node = 0; node < nodes.size (); ++node)
      codeNode (models, contexts[node], masks, use_surface, [&] (ModelPair model, std::uint32_t child) {
        const bool occupied = ((masks[node] >> child) & 1u) != 0;
        encoder.encodeWithProbability (model.probabilityOfZero (), occupied);
        model.update (occupied);
        return occupied;
      });
    nodes.swap (next);
    detail::linkChildren (contexts, masks, next_contexts);
    contexts.swap (next_contexts);
  }
  if (options.code_counts)
  {
    CountModels count_models (options.adaptation);
    for (std::size_t i = 0; i < layer.codes.size (); ++i)
      count_models.encode (encoder, i < layer.counts.size () ? std::max (layer.counts[i], 1u) : 1u);
  }
  encoder.finish ();
  return out;
}

bool
decodePointLayer (const std::uint8_t* data, std::size_t size, const QuantizationGrid& grid, std::size_t cell_count,
                  std::size_t point_count, const SurfaceHint& surface, const PointLayerOptions& options,
                  PointLayer& layer, std::string& error)
{
  layer = PointLayer ();
  layer.grid = grid;
  if (grid.depth == 0 || grid.depth > max_grid_depth)
    return fail (error, "grid depth " + std::to_string (grid.depth) + " outside 1.." + std::to_string (max_grid_depth));
  if (cell_count > static_cast<std::size_t> (std::numeric_limits<std::int32_t>::max ()))
    return fail (error, std::to_string (cell_count) + " cells: more than the coder's 2^31 - 1");
  if (cell_count == 0 || point_count < cell_count)
    return fail (error, std::to_string (cell_count) + " cells holding " + std::to_string (point_count) +
                          " points: not a layer");
  if (!options.code_counts && point_count != cell_count)
    return fail (error, "counts not coded, yet " + std::to_string (point_count) + " points in " +
                          std::to_string (cell_count) + " cells");
  RangeDecoder decoder (data, size);
  const SurfaceIndex index (options.surface_contexts ? surface : SurfaceHint (), grid);
  if (!decodeOctree (decoder, grid, cell_count, index, options, layer.codes, error))
    return false;
  layer.counts.assign (layer.codes.size (), 1);
  if (options.code_counts)
  {
    CountModels count_models (options.adaptation);
    std::size_t total = 0;
    for (auto& count : layer.counts)
    {
      if (!count_models.decode (decoder, count) || count > point_count - total)
        return fail (error, "the counts hold more than the " + std::to_string (point_count) + " points announced");
      total += count;
    }
    if (total != point_count)
      return fail (error, std::to_string (total) + " points decoded, " + std::to_string (point_count) + " announced");
  }
  if (decoder.overrun () > 0)
    return fail (error, "the coded counts run past the end of their data");
  return true;
}

} // namespace codec
} // namespace pcl_ppss
