// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/common/thread_count.h>
#include <pcl_ppss/mls/cell_grid.h>
#include <pcl_ppss/refine/level_attributes.h>

#include "parallel_for.h"

#include <cmath>
#include <cstdint>

namespace pcl_ppss {
namespace refine {

namespace {

/** Why \a base and \a hierarchy do not fit together ("" when they do). */
std::string
tableMismatch (const Hierarchy& hierarchy, const AttributeTable& base)
{
  if (hierarchy.level_offsets.size () < 2 || hierarchy.statistics.size () + 2 != hierarchy.level_offsets.size ())
    return "the hierarchy has no base level or its statistics do not match its levels";
  if (base.channels == 0)
    return "the attribute table has no channel";
  if (base.values.size () != base.channels * hierarchy.level_offsets[1])
    return "the attribute table has " + std::to_string (base.size ()) + " rows for " +
           std::to_string (hierarchy.level_offsets[1]) + " base points";
  return "";
}

/** The positions of P_i (the prefix of \a count points), for its cell grid. */
std::vector<Eigen::Vector3f>
prefixPositions (const Hierarchy& hierarchy, std::size_t count)
{
  std::vector<Eigen::Vector3f> positions (count);
  for (std::size_t k = 0; k < count; ++k)
    positions[k] = hierarchy.points[k].getVector3fMap ();
  return positions;
}

/** The scratch of one thread: the neighbours found, their weights, the channel sums. */
struct Scratch
{
  std::vector<std::uint32_t> found;
  std::vector<double> weights, sums;
};

/** Per channel, sum w |a - mean| / sum w over the weighted neighbours of \a s (in their order). */
void
weightedDeviation (const AttributeTable& out, const float* mean, double weight_sum, float* spread, Scratch& s)
{
  s.sums.assign (out.channels, 0.0);
  for (std::size_t j = 0; j < s.found.size (); ++j)
  {
    if (!(s.weights[j] > 0.0))
      continue;
    const float* a = out.row (s.found[j]);
    for (std::size_t c = 0; c < out.channels; ++c)
      s.sums[c] += s.weights[j] * std::abs (static_cast<double> (a[c]) - static_cast<double> (mean[c]));
  }
  for (std::size_t c = 0; c < out.channels; ++c)
    spread[c] = static_cast<float> (s.sums[c] / weight_sum);
}

/** One inserted point's row: the theta-weighted mean over \a s.found (Eq. 1's weights), or its
 * parent's row when no neighbour has weight; with \a spread, per channel the theta-weighted mean
 * absolute deviation of the neighbours' values from that mean (0 for a parent's row). */
void
interpolatePoint (const Hierarchy& hierarchy, std::size_t k, const mls::MLSParameters& level, AttributeTable& out,
                  float* spread, Scratch& s)
{
  const Eigen::Vector3d x = hierarchy.points[k].getVector3fMap ().cast<double> ();
  const double inverse_h2 = 1.0 / (level.h * level.h);
  s.sums.assign (out.channels, 0.0);
  s.weights.resize (s.found.size ());
  double weight_sum = 0.0;
  for (std::size_t j = 0; j < s.found.size (); ++j)
  {
    const Eigen::Vector3d position = hierarchy.points[s.found[j]].getVector3fMap ().cast<double> ();
    const double w = mls::kernelWeight (level.kernel, (position - x).squaredNorm () * inverse_h2);
    s.weights[j] = w > 0.0 ? w : 0.0;
    if (!(w > 0.0))
      continue;
    weight_sum += w;
    const float* a = out.row (s.found[j]);
    for (std::size_t c = 0; c < out.channels; ++c)
      s.sums[c] += w * static_cast<double> (a[c]);
  }
  float* row = out.row (k);
  if (!(weight_sum > 0.0))
  {
    const float* parent = out.row (static_cast<std::size_t> (hierarchy.parents[k]));
    std::copy (parent, parent + out.channels, row);
    if (spread)
      std::fill (spread, spread + out.channels, 0.0f);
    return;
  }
  for (std::size_t c = 0; c < out.channels; ++c)
    row[c] = static_cast<float> (s.sums[c] / weight_sum);
  if (spread)
    weightedDeviation (out, row, weight_sum, spread, s);
}

/** The rows of level \a step + 1 from those of P_step (and their spread, rows of the level only). */
void
interpolateLevel (const Hierarchy& hierarchy, std::size_t step, const mls::MLSParameters& params, int threads,
                  AttributeTable& out, AttributeTable* spread)
{
  const std::size_t begin = hierarchy.level_offsets[step + 1];
  const std::size_t end = hierarchy.level_offsets[step + 2];
  if (spread)
  {
    spread->channels = out.channels;
    spread->values.assign (out.channels * (end - begin), 0.0f);
  }
  mls::MLSParameters level = params;
  level.h = hierarchy.statistics[step].parameters.h;
  if (begin == end || !(level.h > 0.0) || !std::isfinite (level.h))
    return;
  const mls::CellGrid grid (prefixPositions (hierarchy, begin), level.searchRadius ());
  const auto interpolate = [&] (std::size_t i, Scratch& s) {
    const std::size_t k = begin + i;
    grid.gatherIndices (hierarchy.points[k].getVector3fMap ().cast<double> (), level.searchRadius (), s.found);
    interpolatePoint (hierarchy, k, level, out, spread ? spread->row (i) : nullptr, s);
  };
  detail::parallelForPoints<Scratch> (end - begin, threads, interpolate, [] (double) { return true; });
}

} // namespace

void
predictLevelAttributes (const Hierarchy& hierarchy, std::size_t step, const mls::MLSParameters& params,
                        unsigned int threads, AttributeTable& table, AttributeTable* spread)
{
  interpolateLevel (hierarchy, step, params, threadCount (threads), table, spread);
}

bool
interpolateLevelAttributes (const Hierarchy& hierarchy, const AttributeTable& base, const mls::MLSParameters& params,
                            unsigned int threads, AttributeTable& out, std::string& error)
{
  error = tableMismatch (hierarchy, base);
  if (!error.empty ())
    return false;
  out.channels = base.channels;
  out.values.assign (base.channels * hierarchy.points.size (), 0.0f);
  std::copy (base.values.begin (), base.values.end (), out.values.begin ());
  const int thread_count = threadCount (threads);
  for (std::size_t step = 0; step < hierarchy.statistics.size (); ++step)
    interpolateLevel (hierarchy, step, params, thread_count, out, nullptr);
  return true;
}

} // namespace refine
} // namespace pcl_ppss
