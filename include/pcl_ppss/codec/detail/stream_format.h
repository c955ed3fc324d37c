// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file stream_format.h
 * \brief The .ppss stream (docs/FORMAT.md): a versioned header, the base-set chunk and one chunk per
 * level, each chunk with its byte length and CRC-32. Reading validates every field before anything
 * is allocated from it.
 * Written in src/codec/stream_format_write.cpp, read in stream_format_read.cpp, the header's fields'
 * ranges in stream_header_checks.cpp.
 * Internal to the codec, not API: not installed. The header's fields are public (codec/stream_header.h).
 */
#pragma once

#include <pcl_ppss/codec/stream_header.h>
#include <pcl_ppss/pcl_ppss_export.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace codec {
namespace detail {

constexpr std::uint8_t stream_magic[4] = {'P', 'P', 'S', 'S'};
/** \brief The largest h_i / rho_i a stream may ask for (bounds the candidates per point). */
constexpr double max_h_over_rho = 16.0;
/** \brief The largest base set a stream may announce. */
constexpr std::uint32_t max_stream_base_points = 1u << 24;

/** \brief Field ranges a header must satisfy (docs/FORMAT.md, "Validation"): empty when it does, else
 * what is wrong. readHeader applies it; the encoder checks its parameters with it before coding. */
PCL_PPSS_EXPORT std::string checkHeaderFields (const StreamHeader& header);

/** \brief Empty when \a region is a finite, non-empty box with a margin in [0, 64] rho, else why not
 * (the header's check, and the encoder's of EncoderOptions::refine_region). */
PCL_PPSS_EXPORT std::string checkRefineRegion (const RefineRegion& region);

/** \brief Bits of a version-6 header's layout byte: the final width follows; the schedule is rho_1, h_1
 * halved at every later level (refine::halvingSchedule), so only they follow. */
constexpr std::uint8_t final_width_field = 1;
constexpr std::uint8_t halving_schedule_field = 2;

/** \brief Appends the header (with its own CRC-32). */
PCL_PPSS_EXPORT void writeHeader (const StreamHeader& header, std::vector<std::uint8_t>& out);

/** \brief A level chunk's payload: how many symbols it codes (insertions and left-out candidates),
 * how many points it inserts, then the range coder's bytes. */
struct LevelPayload
{
  std::uint32_t symbols = 0;
  std::uint32_t points = 0;
  const std::uint8_t* coded = nullptr;
  std::size_t coded_size = 0;
};

/** \brief Bytes of a level payload before the range coder's: the two counts. */
constexpr std::size_t level_payload_prefix = 8;

/** \brief Splits a level chunk's payload; false when it is shorter than its two counts or they disagree
 * (more points than symbols). */
PCL_PPSS_EXPORT bool parseLevelPayload (const std::uint8_t* payload, std::size_t size, LevelPayload& level,
                                        std::string& error);

/** \brief Appends a chunk: tag, byte length, CRC-32 of the payload, payload. */
PCL_PPSS_EXPORT void writeChunk (std::uint8_t tag, const std::vector<std::uint8_t>& payload,
                                 std::vector<std::uint8_t>& out);

constexpr std::uint8_t base_chunk_tag = 'B';
constexpr std::uint8_t level_chunk_tag = 'L';
constexpr std::uint8_t spacing_chunk_tag = 'S';
constexpr std::uint8_t attribute_chunk_tag = 'A';
/** \brief Bytes of a chunk before its payload: tag (1), length (4), CRC-32 (4). */
constexpr std::size_t chunk_overhead = 9;

/** \brief Outcome of reading one part of a stream. */
enum class ReadStatus
{
  Ok,
  Truncated, ///< the data end inside it
  Invalid    ///< wrong magic, version, CRC or a field out of range (error says which)
};

/** \brief Reads and validates the header; \a header_bytes is its size on success. */
PCL_PPSS_EXPORT ReadStatus readHeader (const std::uint8_t* data, std::size_t size, StreamHeader& header,
                                       std::size_t& header_bytes, std::string& error);

/** \brief Reads the chunk at the reader's position: checks the tag, the length against what is left
 * and the CRC; \a payload points into the data. */
PCL_PPSS_EXPORT ReadStatus readChunk (const std::uint8_t* data, std::size_t size, std::size_t& position,
                                      std::uint8_t expected_tag, const std::uint8_t*& payload,
                                      std::size_t& payload_size, std::string& error);

/** \brief Moves the reader past the chunk at its position by the chunk's length, checking the tag and
 * the length against what is left but not the CRC (a decoder that does not want the chunk). */
PCL_PPSS_EXPORT ReadStatus skipChunk (const std::uint8_t* data, std::size_t size, std::size_t& position,
                                      std::uint8_t expected_tag, std::string& error);

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
