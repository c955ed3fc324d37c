// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file displacement_predictor.h
 * \brief Prediction and context of each displacement from what the decoder already has (docs/DESIGN.md 5):
 * the Gaussian-weighted mean of the quantized displacements of the level's already coded neighbours
 * predicts the value (the displacement field is smooth at the scale of rho_i), the neighbours' residual magnitudes give the coder's scale context.
 * Integer class boundaries and IEEE-only arithmetic (mls::expNonPositive), so both sides agree on
 * every machine.
 */
#pragma once

#include <pcl_ppss/codec/displacement_coder.h>
#include <pcl_ppss/common/detail/cell_hash.h>
#include <pcl_ppss/pcl_ppss_export.h>
#include <pcl_ppss/refine/hierarchy.h>
#include <pcl_ppss/refine/level_schedule.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

namespace pcl_ppss {
namespace codec {

/** \brief Neighbours within this x rho_i of the point predict its displacement. */
constexpr double prediction_radius_over_rho = 2.5;

/** \brief What the coder needs for one symbol. */
struct DisplacementPrediction
{
  std::int64_t value = 0; ///< predicted quantized displacement; the residual k - value is coded
  DisplacementContext context;
};

/** \brief Kept identically by encoder and decoder: per level, the coded points so far. */
class PCL_PPSS_EXPORT DisplacementPredictor
{
public:
  DisplacementPredictor (ContextMode mode, const std::vector<refine::LevelParameters>& schedule);

  /** \brief Prediction and context of the symbol for \a insertion (a new level resets the state). */
  DisplacementPrediction predict (const refine::InsertionContext& insertion);
  /** \brief Records the symbol just coded for \a insertion; \a k is its quantized value (ignored for
   * a skip). */
  void record (const refine::InsertionContext& insertion, const CodedDisplacement& symbol,
               const DisplacementPrediction& prediction);

private:
  using Cell = std::array<std::int64_t, 3>;
  Cell cellOf (const Eigen::Vector3d& p) const;

  ContextMode mode_;
  std::vector<refine::LevelParameters> schedule_;
  int level_ = -1;
  double radius_ = 1.0; ///< the prediction radius
  double cell_ = 2.0;   ///< grid cell: twice the radius (a query meets 2 cells per axis)
  double rho2_ = 1.0;   ///< rho_i^2, the weights' scale
  /** \brief The recorded points of each cell (pcl_ppss::detail::cellKey: 21 bits per axis, wrapping:
   * cells that share a key are told apart by the distance test). */
  pcl_ppss::detail::CellChains cells_;
  std::vector<Eigen::Vector3d> positions_;
  std::vector<std::int64_t> values_;
  std::vector<std::int64_t> residuals_;
  std::vector<std::uint32_t> near_; ///< the neighbours of the current query (kept to reuse its memory)
};

} // namespace codec
} // namespace pcl_ppss
