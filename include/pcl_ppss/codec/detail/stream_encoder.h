// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file stream_encoder.h
 * \brief The stream's encoder (codec/stream_codec.h), one base scale at a time: the checks and the
 * header's start, R prepared once, the base set, the schedule, the levels and the stream's bytes.
 * Internal to the codec, not API: not installed.
 */
#pragma once

#include <pcl_ppss/codec/detail/range_coder.h>
#include <pcl_ppss/codec/detail/stream_attributes.h>
#include <pcl_ppss/codec/detail/stream_common.h>
#include <pcl_ppss/codec/displacement_coder.h>
#include <pcl_ppss/codec/displacement_predictor.h>
#include <pcl_ppss/codec/spacing_coder.h>
#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/codec/stream_header.h>
#include <pcl_ppss/mls/cell_grid.h>
#include <pcl_ppss/refine/coverage.h>
#include <pcl_ppss/refine/hierarchy.h>
#include <pcl_ppss/refine/spacing_map.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace codec {
namespace detail {

/** \brief EncoderOptions::base_scale as one encoding uses it: 1 when the encoder chooses. */
double baseScaleOf (const EncoderOptions& options);

/** \brief R as every encoding of it uses it, whatever the base scale: prepared once per cloud
 * (prepareReference), read by each encodeAtScale. */
struct PreparedReference
{
  bool local = false;  ///< the local schedule (format 3 and later); format 1 has no spacing chunk
  StreamHeader header; ///< the fields R and the options fix (startHeader)
  Eigen::Vector3d origin = Eigen::Vector3d::Zero (); ///< the box's corner with the local schedule (moveBack)
  pcl::PointCloud<pcl::PointXYZ>::ConstPtr cloud;    ///< R relative to origin
  double spacing = 0.0;                              ///< R's mean spacing
  /** \brief referenceGridOf R, shared by the encoder's own measures of R (its local spacings, its
   * noise); null when neither is taken. */
  std::unique_ptr<mls::CellGrid> grid;
  double noise = 0.0;             ///< relativeNoise of R (0: EncoderOptions::reference_width is given)
  refine::CoverageSites coverage; ///< R's side of measureReconstruction (with measure_coverage only)
};

/** \brief The work on R that does not depend on the base scale: the checks, the header's start, R
 * relative to the box's corner (format 3), its spacing, its grid and noise, and (with
 * \a measure_coverage and the local schedule) its coverage sites. */
bool prepareReference (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference, const EncoderOptions& options,
                       bool measure_coverage, PreparedReference& prepared, std::string& error);

/** \brief The base sampler's width h: EncoderOptions::base_width, or default_base_width_over_spacing x
 * R's \a spacing x the base scale. Base points are more than h apart. */
double baseWidthOf (const EncoderOptions& options, double spacing);

/** \brief The indices of the first point of \a cloud (in its order) in each occupied cube of side \a side
 * (cubes at integer multiples of it), in increasing order: an even subset whose spacing is about
 * max (side, the cloud's). Sorted, not hashed, so that no two cubes ever share an entry. */
std::vector<std::size_t> firstPointPerCube (const pcl::PointCloud<pcl::PointXYZ>& cloud, double side);

/** \brief The indices of R's base set (refine::selectBaseSet), in increasing order; above
 * largest_undecimated_base_scale sampled from firstPointPerCube's subset of R. */
bool sampleBaseSet (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud, const EncoderOptions& options,
                    double spacing, std::vector<std::size_t>& base_indices, std::string& error);

/** \brief With a refine region, the base points within its margin x rho_0 of its box in x and y (as
 * targetWithinRegion, positions relative to \a origin): the first step adds no point beyond, so no
 * point of the stream lies there; the base points beyond would only be coded to support the fits of
 * the halo's level points. All of them when fewer than 3 are within. */
void keepBaseWithinRegion (const pcl::PointCloud<pcl::PointXYZ>& cloud, const EncoderOptions& options, double spacing,
                           const Eigen::Vector3d& origin, std::vector<std::size_t>& base_indices);

/** \brief The base set's grid cells, and in \a base its decoded form (the only one used from here on). */
bool quantizeBaseSet (const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<std::size_t>& base_indices,
                      const Eigen::Vector3d& origin, StreamHeader& header, std::vector<std::uint64_t>& cells,
                      pcl::PointCloud<pcl::PointXYZ>::Ptr& base, std::string& error);

/** \brief The encoder's schedule, fixed here and written to the header; with the local schedule also
 * its spacing codes and the map both sides interpolate from them. \a reference_grid: referenceGridOf R. */
bool fixSchedule (const pcl::PointCloud<pcl::PointXYZ>& base, const mls::CellGrid* reference_grid, double spacing,
                  const EncoderOptions& options, bool local, StreamHeader& header, SpacingCodes& spacing_codes,
                  refine::SpacingMap& spacing_map, std::string& error);

/** \brief The encoder's side of the levels: every displacement quantized, predicted and range coded
 * per level (the closed loop: the hook returns the value the decoder will place). */
struct LevelEncoders
{
  LevelEncoders (const StreamHeader& header)
    : quantizer{header.displacement_step}, predictor (header.context_mode, header.schedule),
      coded (header.schedule.size ()), models (header.schedule.size (), DisplacementModels (header.adaptation ())),
      symbols (header.schedule.size (), 0), points (header.schedule.size (), 0)
  {
    for (auto& bytes : coded)
      encoders.push_back (std::make_unique<RangeEncoder> (bytes));
  }

  /** \brief The refine::DisplacementHook: code Delta (NaN: a skip), return the quantized value. */
  double place (const refine::InsertionContext& insertion, double delta)
  {
    const auto level = static_cast<std::size_t> (insertion.level);
    const DisplacementPrediction prediction = predictor.predict (insertion);
    CodedDisplacement symbol, residual;
    symbol.skip = residual.skip = std::isnan (delta);
    if (!symbol.skip)
    {
      symbol.k = quantizer.index (delta);
      residual.k = symbol.k - prediction.value;
    }
    models[level].encode (*encoders[level], prediction.context, residual);
    return recordDisplacement (predictor, insertion, symbol, prediction, quantizer, symbols[level], points[level]);
  }

  const DisplacementQuantizer quantizer;
  DisplacementPredictor predictor;
  std::vector<std::vector<std::uint8_t>> coded;
  std::vector<std::unique_ptr<RangeEncoder>> encoders;
  std::vector<DisplacementModels> models;
  std::vector<std::uint32_t> symbols, points;
};

/** \brief The levels: the refinement from the decoded base set towards R (\a reference.cloud), every
 * displacement quantized in \a coders' hook; the width of S_R in \a statistics. */
bool encodeLevels (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& base, const PreparedReference& reference,
                   const refine::SpacingMap& spacing_map, const EncoderOptions& options, const StreamHeader& header,
                   LevelEncoders& coders, refine::Hierarchy& reconstruction, CodecStatistics& statistics,
                   std::string& error);

/** \brief The stream: header, base chunk (and its attribute chunk), spacing chunk (local schedule), one
 * chunk per level (each followed by its attribute chunk); the sizes into \a statistics. */
void writeStream (const StreamHeader& header, const std::vector<std::uint64_t>& cells,
                  const SpacingCodes* spacing_codes, LevelEncoders& coders, const AttributePayloads* attributes,
                  std::vector<std::uint8_t>& stream, CodecStatistics& statistics);

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
