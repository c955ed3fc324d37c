// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file stream_header.h
 * \brief The header of a .ppss stream (docs/FORMAT.md, "Header") as describeStream reports it, and
 * the versions and level count a stream may have. Writing and reading it, and the chunks, are the
 * codec's internals (codec/detail/stream_format.h).
 */
#pragma once

#include <pcl_ppss/codec/base_set_coder.h>
#include <pcl_ppss/codec/detail/range_coder.h>
#include <pcl_ppss/codec/displacement_coder.h>
#include <pcl_ppss/mls/weight_kernel.h>
#include <pcl_ppss/refine/level_schedule.h>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace pcl_ppss {
namespace codec {

/** \brief Version 3: version 2 (fits weighted by the compact kernel, neighbourhoods from a cell grid:
 * mls::WeightKernel::Compact) with a spacing chunk after the base chunk, the local level schedule
 * (codec/spacing_coder.h). The encoder writes version 2 for the uniform schedule, 1 for the Gaussian
 * kernel. */
constexpr std::uint16_t local_schedule_stream_version = 3;
/** \brief Version 4: version 3 with an attribute chunk after the base chunk and after every level
 * chunk (codec/attribute_coder.h). */
constexpr std::uint16_t attribute_stream_version = 4;
/** \brief Version 5: version 4 whose flags may also be 0 (no attribute chunks), and whose adaptive
 * models warm up (detail::AdaptiveBit: the first decisions move an estimate 1/2, 1/4, ... of the way). */
constexpr std::uint16_t warm_up_stream_version = 5;
/** \brief Version 6: version 5 with a compact header (varint counts; no cutoff; the final width, a
 * halving schedule's later levels and the attribute bounds only where they say something). */
constexpr std::uint16_t compact_header_stream_version = 6;
/** \brief Version 7: version 6 whose flags may also hold points_layer_flag: a points chunk follows the
 * last level (codec/point_layer_coder.h), R's own points within a bound (EncoderOptions::bound). */
constexpr std::uint16_t points_layer_stream_version = 7;
/** \brief Version 8: version 7 whose decoded normals and curvatures (and so a points chunk's
 * contexts) come from each point's latest projection in the levels (refine::BuildOptions::fit_normals),
 * not from a final projection onto S_{P_L}. */
constexpr std::uint16_t fit_normals_stream_version = 8;
/** \brief The version this encoder writes with the local schedule (with or without attributes or a
 * points chunk): 8. */
constexpr std::uint16_t stream_version = fit_normals_stream_version;
/** \brief The newest version this decoder reads. */
constexpr std::uint16_t newest_stream_version = fit_normals_stream_version;
/** \brief The bits of the flags that name the attribute (versions 4, 5). */
constexpr std::uint16_t attribute_flag_mask = 3;
/** \brief Bit 2 of a version-5 or 6 header's flags: a refine region follows the attribute fields. */
constexpr std::uint16_t refine_region_flag = 4;
/** \brief Bit 3 of a version-7 header's flags: a points chunk follows the last level chunk. */
constexpr std::uint16_t points_layer_flag = 8;
/** \brief The oldest version this decoder reads: 1, fits weighted by the Gaussian cut at the header's
 * cutoff, neighbourhoods in PCL's kd-tree order. A version selects the surface the displacements refer to. */
constexpr std::uint16_t oldest_stream_version = 1;
/** \brief The most levels a stream may hold (above the base set). */
constexpr unsigned int max_stream_levels = 16;

/** \brief Where a stream's levels refine (a tile's own box, docs/DESIGN.md 5.2): a step of interval rho
 * adds points only within margin x rho of the box in x and y (+infinity as the target spacing beyond),
 * and does not project the points of P_i beyond it. Absolute coordinates, as the header's box. */
struct RefineRegion
{
  Eigen::Vector2d min = Eigen::Vector2d::Zero ();
  Eigen::Vector2d max = Eigen::Vector2d::Zero ();
  double margin = 0.0; ///< in units of each step's rho
};

/** \brief Everything the decoder needs before the chunks (docs/FORMAT.md, "Header"). */
struct StreamHeader
{
  std::uint16_t version = stream_version;
  /** \brief Versions 1-3: 0. Version 4: the attribute it holds (AttributeKind: bit 0 colour, bit 1
   * intensity; exactly one). Version 5: 0 (geometry only) or as version 4. */
  std::uint16_t flags = 0;
  std::uint64_t input_points = 0; ///< |R| (finite points), for statistics
  Eigen::Vector3d box_min = Eigen::Vector3d::Zero ();
  Eigen::Vector3d box_max = Eigen::Vector3d::Zero ();
  double error_bound = 0.0;          ///< e, relative to the diagonal D of the box
  double displacement_step = 0.0;    ///< quantizer step (2 e D)
  double grid_step = 0.0;            ///< base-set grid step
  std::uint8_t grid_depth = 0;       ///< bits per axis of the base-set grid
  std::uint8_t polynomial_order = 2; ///< m of every fit
  std::uint8_t max_rounds = 16;      ///< reference-plane rounds of every projection
  ContextMode context_mode = ContextMode::Neighbourhood;
  double cutoff = 3.0;                           ///< neighbourhood radius of every fit, in units of its h
  double final_h = 0.0;                          ///< width of the final normals/curvature pass (0: default)
  std::uint32_t base_points = 0;                 ///< |P_0|
  std::vector<refine::LevelParameters> schedule; ///< (rho_i, h_i) of every level
  std::uint8_t luma_error = 0;                   ///< version 4, colour: bound on Y, in levels (0..127)
  std::uint8_t chroma_error = 0;                 ///< version 4, colour: bound on Co and Cg, in levels (0..127)
  double intensity_error = 0.0;                  ///< version 4, intensity: bound in intensity units (> 0)
  RefineRegion region;                           ///< versions 5, 6 with refine_region_flag

  double diagonal () const { return (box_max - box_min).norm (); }
  /** \brief The weight of every fit, by the version (1: Gaussian, 2: compact). */
  mls::WeightKernel kernel () const { return version >= 2 ? mls::WeightKernel::Compact : mls::WeightKernel::Gaussian; }
  /** \brief A spacing chunk follows the base chunk and schedules the levels locally (version 3). */
  bool localSchedule () const { return version >= local_schedule_stream_version; }
  /** \brief The header holds the attribute bounds (version 4 on). */
  bool hasAttributeFields () const { return version >= attribute_stream_version; }
  /** \brief Attribute chunks follow the base chunk and every level chunk (version 4; versions 5, 6 with flags). */
  bool hasAttributes () const
  {
    return hasAttributeFields () && (version == attribute_stream_version || attributeFlags () != 0);
  }
  /** \brief The attribute bits of the flags (AttributeKind's values). */
  std::uint16_t attributeFlags () const { return flags & attribute_flag_mask; }
  /** \brief The levels refine only within \c region (versions 5, 6 with refine_region_flag). */
  bool hasRefineRegion () const { return version >= warm_up_stream_version && (flags & refine_region_flag) != 0; }
  /** \brief How the range coder's models adapt (versions 5, 6: they warm up; before: a fixed rate). */
  detail::ModelAdaptation adaptation () const
  {
    return version >= warm_up_stream_version ? detail::ModelAdaptation::WarmUp : detail::ModelAdaptation::Fixed;
  }
  /** \brief The header's fields are packed (version 6, docs/FORMAT.md "Header"). */
  bool compactHeader () const { return version >= compact_header_stream_version; }
  /** \brief The decoded normals come from the levels' own projections (version 8). */
  bool fitNormals () const { return version >= fit_normals_stream_version; }
  /** \brief A points chunk follows the last level (version 7 with points_layer_flag). */
  bool hasPointsLayer () const { return version >= points_layer_stream_version && (flags & points_layer_flag) != 0; }
  QuantizationGrid grid () const
  {
    QuantizationGrid g;
    g.origin = box_min;
    g.step = grid_step;
    g.depth = grid_depth;
    return g;
  }
};

} // namespace codec
} // namespace pcl_ppss
