// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file points_chunk.h
 * \brief A format-7 stream's points chunk (docs/FORMAT.md, "Points chunk"): R on its grid, coded by
 * codec/point_layer_coder.h against the decoded surface, written after the last level and read back.
 * Internal to the codec, not API: not installed.
 */
#pragma once

#include <pcl_ppss/codec/detail/stream_format.h>
#include <pcl_ppss/codec/point_layer_coder.h>
#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/pcl_ppss_export.h>
#include <pcl_ppss/refine/hierarchy.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace codec {
namespace detail {

constexpr std::uint8_t points_chunk_tag = 'P';
/** \brief Bit 0 of the chunk's flags: each cell's count of points is coded. */
constexpr std::uint8_t points_counts_flag = 1;
/** \brief Bit 1 of the chunk's flags: the points are a depth image (codec/depth_image_coder.h), not the
 * octree of the grid's cells. */
constexpr std::uint8_t points_image_flag = 2;

/** \brief The surface the points' contexts see: every point of \a surface (absolute coordinates, as
 * decoded) with its normal. Encoder and decoder build it from the same hierarchy, bit for bit. */
PCL_PPSS_EXPORT SurfaceHint surfaceHintOf (const refine::Hierarchy& surface);

/** \brief The points grid of a header: cells every \a step from the box's corner over the box. */
PCL_PPSS_EXPORT bool pointsGridOf (const StreamHeader& header, double step, QuantizationGrid& grid, std::string& error);

/** \brief Appends the points chunk of \a reference (its finite points) coded against \a reconstruction
 * (the encoder's, after moveBack) on the grid of \a step, with \a off_surface (what the chunk reports
 * of R's fit, CodecStatistics::off_surface_points); its sizes into \a statistics. */
PCL_PPSS_EXPORT bool appendPointsChunk (const pcl::PointCloud<pcl::PointXYZ>& reference,
                                        const refine::Hierarchy& reconstruction, const StreamHeader& header,
                                        const EncoderOptions& options, double step, std::size_t off_surface,
                                        std::vector<std::uint8_t>& stream, CodecStatistics& statistics,
                                        std::string& error);

/** \brief Reads and decodes the points chunk at \a position against \a surface (the decoded hierarchy,
 * unfiltered, after moveBack). Truncated: \a points stays empty and statistics.truncated is set; false
 * (\a error set) when the chunk is corrupt or announces more than \a max_points points. */
PCL_PPSS_EXPORT bool readPointsChunk (const std::uint8_t* data, std::size_t size, std::size_t position,
                                      const StreamHeader& header, const refine::Hierarchy& surface,
                                      std::size_t max_points, unsigned int threads, DecodedPoints& points,
                                      CodecStatistics& statistics, std::string& error);

/** \brief The rows of \a table at \a indices, in their order. */
PCL_PPSS_EXPORT refine::AttributeTable rowsAt (const refine::AttributeTable& table,
                                               const std::vector<std::uint32_t>& indices);

/** \brief The header and counts of a points chunk without decoding it (describeStream). */
PCL_PPSS_EXPORT ReadStatus describePointsChunk (const std::uint8_t* data, std::size_t size, std::size_t position,
                                                const StreamHeader& header, CodecStatistics& statistics,
                                                std::string& error);

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
