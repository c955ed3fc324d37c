// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file stream_decoder.h
 * \brief The stream's decoder (codec/stream_codec.h): the base set, the coded levels, the band filter and the
 * adaptive steps after them.
 * Internal to the codec, not API: not installed.
 */
#pragma once

#include <pcl_ppss/codec/detail/range_coder.h>
#include <pcl_ppss/codec/detail/stream_format.h>
#include <pcl_ppss/codec/detail/stream_parts.h>
#include <pcl_ppss/codec/displacement_coder.h>
#include <pcl_ppss/codec/displacement_predictor.h>
#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/codec/stream_header.h>
#include <pcl_ppss/refine/hierarchy.h>
#include <pcl_ppss/refine/refinement.h>
#include <pcl_ppss/refine/spacing_map.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace codec {
namespace detail {

/** \brief The decoder's side of the levels: place () is the refine::DisplacementHook that returns the
 * decoded displacements, and refuses (infinity: stops the refinement, \c error set) a level that runs out
 * of symbols or is corrupt. Levels are added in order, each before the refinement step that reads it
 * (the incremental decoder adds each as its chunk arrives); the payloads' bytes must outlive their step. */
struct LevelDecoders
{
  explicit LevelDecoders (const StreamHeader& header);
  LevelDecoders (const StreamHeader& header, const std::vector<LevelPayload>& payloads);
  /** \brief The next level's payload. */
  void addLevel (const LevelPayload& level);
  /** \brief The refine::DisplacementHook: the next decoded displacement of the insertion's level. */
  double place (const refine::InsertionContext& insertion);
  /** \brief Empty when \a level decoded exactly the symbols and points it announces, else why not. */
  std::string checkLevel (std::size_t level) const;
  /** \brief Empty when every level added did (checkLevel). */
  std::string checkCounts () const;

  const DisplacementQuantizer quantizer;
  DisplacementPredictor predictor;
  const ModelAdaptation adaptation;
  std::vector<LevelPayload> levels;
  std::vector<std::unique_ptr<RangeDecoder>> decoders;
  std::vector<DisplacementModels> models;
  std::vector<std::uint32_t> symbols, points;
  std::string error;
};
/** \brief Empty when the points the stream announces fit the decoder's limit, else why not. */
std::string checkAnnouncedPoints (const StreamHeader& header, const std::vector<LevelPayload>& levels,
                                  const DecoderOptions& options);

/** \brief The decoded base set and, with the local schedule, the spacing map of its codes (the base
 * set's spacing measured with \a threads). */
bool decodeBaseSet (const StreamHeader& header, const std::uint8_t* base_payload, std::size_t base_size,
                    const ChunkView& spacing_chunk, unsigned int threads, pcl::PointCloud<pcl::PointXYZ>::Ptr& base,
                    refine::SpacingMap& spacing_map, std::string& error);

/** \brief How the decoder runs after the levels: band filter after moving back (format 3 with gains),
 * adaptive steps. */
struct DecodePlan
{
  bool adaptive = false;     ///< adaptive steps after the coded levels
  bool filter_after = false; ///< filterHierarchy of the moved-back hierarchy
};

/** \brief The refinement again, without a reference: the hook returns the decoded displacements. */
bool decodeLevels (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& base, const refine::SpacingMap& spacing_map,
                   const StreamHeader& header, const std::vector<LevelPayload>& levels, const DecoderOptions& options,
                   const DecodePlan& plan, refine::Hierarchy& decoded, refine::RefinementRun& run, std::string& error);

/** \brief The decoded hierarchy's band filter (format 3, after moveBack: the result is filterHierarchy
 * of the encoder's reconstruction). */
bool filterDecoded (refine::Hierarchy& decoded, const StreamHeader& header, const DecoderOptions& options,
                    const DecodePlan& plan, double final_width, std::string& error);

/** \brief The adaptive steps after the coded levels (refine::refineAdaptively). */
bool refineDecodedAdaptively (const refine::Hierarchy& decoded, const StreamHeader& header,
                              const DecoderOptions& options, double final_width, refine::Hierarchy& result,
                              std::string& error);

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
