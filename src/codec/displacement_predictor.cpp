// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/displacement_predictor.h>
#include <pcl_ppss/mls/gaussian_weight.h>

#include <algorithm>
#include <cmath>

namespace pcl_ppss {
namespace codec {

namespace {

using detail::magnitudeOf;

/** \brief Classes of a non-negative scale in half-octaves of 4 x scale: 0, 1, 2, 3 | 4-5, 6-7 | ... */
unsigned int
scaleClass (double scale)
{
  const double clamped = std::min (std::max (scale, 0.0), 1e9);
  auto v = static_cast<std::uint64_t> (4.0 * clamped);
  if (v < 4)
    return static_cast<unsigned int> (v);
  unsigned int length = 0;
  for (std::uint64_t w = v; w != 0; w >>= 1)
    ++length;
  const unsigned int half = static_cast<unsigned int> ((v >> (length - 2)) & 1u);
  return 2 * length - 2 + half; // length 3 (v = 4..7) -> 4, 5; length 4 -> 6, 7; ...
}

} // namespace

DisplacementPredictor::DisplacementPredictor (ContextMode mode, const std::vector<refine::LevelParameters>& schedule)
  : mode_ (mode), schedule_ (schedule)
{}

DisplacementPredictor::Cell
DisplacementPredictor::cellOf (const Eigen::Vector3d& p) const
{
  return {static_cast<std::int64_t> (std::floor (p.x () / cell_)),
          static_cast<std::int64_t> (std::floor (p.y () / cell_)),
          static_cast<std::int64_t> (std::floor (p.z () / cell_))};
}

DisplacementPrediction
DisplacementPredictor::predict (const refine::InsertionContext& insertion)
{
  if (insertion.level != level_)
  {
    level_ = insertion.level;
    const double rho = schedule_[static_cast<std::size_t> (level_)].rho;
    radius_ = prediction_radius_over_rho * rho;
    cell_ = 2.0 * radius_;
    rho2_ = rho * rho;
    cells_.reset (1024);
    positions_.clear ();
    values_.clear ();
    residuals_.clear ();
  }
  DisplacementPrediction prediction;
  const double h = schedule_[static_cast<std::size_t> (level_)].h;
  if (mode_ == ContextMode::PerLevel)
  {
    prediction.context = makeDisplacementContext (mode_, 0.0);
    return prediction;
  }
  // The coded neighbours within the prediction radius, in coding order (so the sums are the same on
  // both sides), weighted by exp(-d^2 / rho^2).
  const Eigen::Vector3d& p = insertion.on_surface;
  const Cell c = cellOf (p);
  const double radius2 = radius_ * radius_;
  std::vector<std::uint32_t>& near = near_;
  near.clear ();
  // Per axis the query's cell and its neighbour on the side of the half the query is in: cells are
  // twice the radius, so the ball reaches no farther. (Which cells hold a point never matters: the
  // neighbours are sorted below.)
  std::int64_t side[3];
  for (int a = 0; a < 3; ++a)
    side[a] = p[a] / cell_ - static_cast<double> (c[a]) < 0.5 ? -1 : 1;
  for (int corner = 0; corner < 8; ++corner)
  {
    const std::uint64_t key = pcl_ppss::detail::cellKey (
      c[0] + ((corner & 1) ? side[0] : 0), c[1] + ((corner & 2) ? side[1] : 0), c[2] + ((corner & 4) ? side[2] : 0));
    for (std::int64_t j = cells_.first (key); j >= 0; j = cells_.next (j))
      if ((positions_[static_cast<std::size_t> (j)] - p).squaredNorm () <= radius2)
        near.push_back (static_cast<std::uint32_t> (j));
  }
  std::sort (near.begin (), near.end ());
  double weight_sum = 0.0, value_sum = 0.0, residual_sum = 0.0;
  for (const auto j : near)
  {
    const double w = mls::expNonPositive (-(positions_[j] - p).squaredNorm () / rho2_);
    weight_sum += w;
    value_sum += w * static_cast<double> (values_[j]);
    residual_sum += w * static_cast<double> (magnitudeOf (residuals_[j]));
  }
  DisplacementContext context = makeDisplacementContext (mode_, insertion.mean_curvature * h);
  if (weight_sum > 1e-12)
  {
    prediction.value = static_cast<std::int64_t> (std::round (value_sum / weight_sum));
    const double limit = static_cast<double> (max_quantized_magnitude);
    prediction.value =
      std::min (std::max (prediction.value, -static_cast<std::int64_t> (limit)), static_cast<std::int64_t> (limit));
    // Scale classes 1..; class 0 is "no neighbour yet" (the level's start, or isolated points).
    context.activity = std::min (1 + scaleClass (residual_sum / weight_sum), DisplacementModels::activity_classes - 1);
  }
  else
    context.activity = 0;
  prediction.context = context;
  return prediction;
}

void
DisplacementPredictor::record (const refine::InsertionContext& insertion, const CodedDisplacement& symbol,
                               const DisplacementPrediction& prediction)
{
  if (symbol.skip || mode_ == ContextMode::PerLevel)
    return;
  const Cell c = cellOf (insertion.on_surface);
  cells_.add (pcl_ppss::detail::cellKey (c[0], c[1], c[2])); // item positions_.size (): its index below
  positions_.push_back (insertion.on_surface);
  values_.push_back (symbol.k);
  residuals_.push_back (symbol.k - prediction.value);
}

} // namespace codec
} // namespace pcl_ppss
