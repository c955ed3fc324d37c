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

/** One inserted point's row: the theta-weighted mean over \a found (Eq. 1's weights), or its
 * parent's row when no neighbour has weight. */
void
interpolatePoint (const Hierarchy& hierarchy, std::size_t k, const std::vector<std::uint32_t>& found,
                  const mls::MLSParameters& level, AttributeTable& out, std::vector<double>& sums)
{
  const Eigen::Vector3d x = hierarchy.points[k].getVector3fMap ().cast<double> ();
  const double inverse_h2 = 1.0 / (level.h * level.h);
  sums.assign (out.channels, 0.0);
  double weight_sum = 0.0;
  for (const std::uint32_t p : found)
  {
    const Eigen::Vector3d position = hierarchy.points[p].getVector3fMap ().cast<double> ();
    const double w = mls::kernelWeight (level.kernel, (position - x).squaredNorm () * inverse_h2);
    if (!(w > 0.0))
      continue;
    weight_sum += w;
    const float* a = out.row (p);
    for (std::size_t c = 0; c < out.channels; ++c)
      sums[c] += w * static_cast<double> (a[c]);
  }
  float* row = out.row (k);
  if (!(weight_sum > 0.0))
  {
    const float* parent = out.row (static_cast<std::size_t> (hierarchy.parents[k]));
    std::copy (parent, parent + out.channels, row);
    return;
  }
  for (std::size_t c = 0; c < out.channels; ++c)
    row[c] = static_cast<float> (sums[c] / weight_sum);
}

/** The rows of level \a step + 1 from those of P_step. */
void
interpolateLevel (const Hierarchy& hierarchy, std::size_t step, const mls::MLSParameters& params, int threads,
                  AttributeTable& out)
{
  const std::size_t begin = hierarchy.level_offsets[step + 1];
  const std::size_t end = hierarchy.level_offsets[step + 2];
  mls::MLSParameters level = params;
  level.h = hierarchy.statistics[step].parameters.h;
  if (begin == end || !(level.h > 0.0) || !std::isfinite (level.h))
    return;
  const mls::CellGrid grid (prefixPositions (hierarchy, begin), level.searchRadius ());
  struct Scratch
  {
    std::vector<std::uint32_t> found;
    std::vector<double> sums;
  };
  const auto interpolate = [&] (std::size_t i, Scratch& s) {
    const std::size_t k = begin + i;
    grid.gatherIndices (hierarchy.points[k].getVector3fMap ().cast<double> (), level.searchRadius (), s.found);
    interpolatePoint (hierarchy, k, s.found, level, out, s.sums);
  };
  detail::parallelFor<Scratch> (end - begin, threads, interpolate, [] (double) { return true; });
}

} // namespace

void
predictLevelAttributes (const Hierarchy& hierarchy, std::size_t step, const mls::MLSParameters& params,
                        unsigned int threads, AttributeTable& table)
{
  interpolateLevel (hierarchy, step, params, threadCount (threads), table);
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
    interpolateLevel (hierarchy, step, params, thread_count, out);
  return true;
}

} // namespace refine
} // namespace pcl_ppss
