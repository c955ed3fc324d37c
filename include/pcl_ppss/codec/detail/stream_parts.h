// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file stream_parts.h
 * \brief A stream's parts before decoding (codec/stream_codec.h): its header and chunks, read and their
 * CRCs checked, with their sizes.
 * Internal to the codec, not API: not installed.
 */
#pragma once

#include <pcl_ppss/codec/detail/stream_format.h>
#include <pcl_ppss/codec/stream_codec.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace codec {
namespace detail {

/** \brief A chunk's payload inside the stream's bytes. */
struct ChunkView
{
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

/** \brief A format-4 stream's attribute chunks: read (every CRC checked) or skipped by their length. */
struct AttributeChunks
{
  bool skip = false; ///< DecoderOptions::geometry_only: skip them (no CRC check)
  ChunkView base;
  std::vector<ChunkView> levels; ///< of the levels whose attribute chunk is complete (none when skipped)
};

/** \brief The parts of a stream before decoding: header, base chunk (and its attribute chunk, format 4),
 * spacing chunk (format 3 and 4) and up to \a wanted complete level chunks, every CRC checked (but those
 * of skipped attribute chunks), with their sizes in \a statistics (truncated set when a level chunk is
 * cut). False (\a error set) where decodePointSet must refuse the stream. */
bool readStreamParts (const std::uint8_t* data, std::size_t size, std::size_t wanted, StreamHeader& header,
                      const std::uint8_t*& base_payload, std::size_t& base_size, ChunkView& spacing,
                      std::vector<LevelPayload>& levels, AttributeChunks& attributes, CodecStatistics& statistics,
                      std::string& error);

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
