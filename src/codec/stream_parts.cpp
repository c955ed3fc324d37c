// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/detail/stream_common.h>
#include <pcl_ppss/codec/detail/stream_parts.h>

#include <algorithm>
#include <string>

namespace pcl_ppss {
namespace codec {
namespace detail {

namespace {

/** \brief The attribute chunk at \a position (read, or skipped when \a chunks.skip), its size in \a bytes. */
ReadStatus
readAttributeChunk (const std::uint8_t* data, std::size_t size, std::size_t& position, const AttributeChunks& chunks,
                    ChunkView& view, std::size_t& bytes, std::string& error)
{
  const std::size_t start = position;
  const ReadStatus status =
    chunks.skip ? detail::skipChunk (data, size, position, detail::attribute_chunk_tag, error)
                : readChunk (data, size, position, detail::attribute_chunk_tag, view.data, view.size, error);
  bytes = position - start;
  return status;
}

/** \brief The level chunks after the base set's chunks, up to \a wanted, each followed by its attribute
 * chunk in format 4; stops at a cut (statistics.truncated), keeping a level whose attribute chunk is cut. */
bool
readLevelChunks (const std::uint8_t* data, std::size_t size, std::size_t wanted, const StreamHeader& header,
                 std::size_t& position, std::vector<LevelPayload>& levels, AttributeChunks& attributes,
                 CodecStatistics& statistics, std::string& error)
{
  for (std::size_t level = 0; level < std::min (wanted, header.schedule.size ()); ++level)
  {
    const std::size_t chunk_start = position;
    const std::uint8_t* payload = nullptr;
    std::size_t payload_size = 0;
    std::string chunk_error;
    const ReadStatus status = readChunk (data, size, position, level_chunk_tag, payload, payload_size, chunk_error);
    if (status == ReadStatus::Truncated)
    {
      statistics.truncated = true;
      break;
    }
    LevelPayload parsed;
    if (status == ReadStatus::Invalid || !parseLevelPayload (payload, payload_size, parsed, chunk_error))
    {
      error = "level " + std::to_string (level + 1) + ": " + chunk_error;
      return false;
    }
    levels.push_back (parsed);
    LevelCodeStatistics level_statistics;
    level_statistics.rho = header.schedule[level].rho;
    level_statistics.h = header.schedule[level].h;
    level_statistics.symbols = parsed.symbols;
    level_statistics.points = parsed.points;
    level_statistics.bytes = position - chunk_start;
    statistics.levels.push_back (level_statistics);
    if (!header.hasAttributes ())
      continue;
    ChunkView view;
    const ReadStatus attribute_status = readAttributeChunk (data, size, position, attributes, view,
                                                            statistics.levels.back ().attribute_bytes, chunk_error);
    if (attribute_status == ReadStatus::Truncated)
    { // the level's geometry is complete: it is decoded, its attributes and the later levels are not
      statistics.levels.back ().attribute_bytes = 0;
      statistics.truncated = true;
      break;
    }
    if (attribute_status == ReadStatus::Invalid)
    {
      error = "level " + std::to_string (level + 1) + " attributes: " + chunk_error;
      return false;
    }
    statistics.attribute_bytes += statistics.levels.back ().attribute_bytes;
    if (!attributes.skip)
      attributes.levels.push_back (view);
  }
  return true;
}

} // namespace

bool
readStreamParts (const std::uint8_t* data, std::size_t size, std::size_t wanted, StreamHeader& header,
                 const std::uint8_t*& base_payload, std::size_t& base_size, ChunkView& spacing,
                 std::vector<LevelPayload>& levels, AttributeChunks& attributes, CodecStatistics& statistics,
                 std::string& error)
{
  levels.clear ();
  attributes.levels.clear ();
  if (data == nullptr && size > 0)
  {
    error = "no data";
    return false;
  }
  std::size_t position = 0;
  const ReadStatus header_status = readHeader (data, size, header, position, error);
  if (header_status != ReadStatus::Ok)
  {
    if (header_status == ReadStatus::Truncated)
      error = "truncated stream: " + error;
    return false;
  }
  describeHeader (header, statistics);
  statistics.header_bytes = position;
  ReadStatus status = readChunk (data, size, position, base_chunk_tag, base_payload, base_size, error);
  if (status != ReadStatus::Ok)
  {
    error = (status == ReadStatus::Truncated ? "truncated stream: " : "base set: ") + error;
    return false;
  }
  statistics.base_bytes = position - statistics.header_bytes;
  if (header.hasAttributes () &&
      (status = readAttributeChunk (data, size, position, attributes, attributes.base, statistics.base_attribute_bytes,
                                    error)) != ReadStatus::Ok)
  {
    error = (status == ReadStatus::Truncated ? "truncated stream: " : "base set attributes: ") + error;
    return false;
  }
  statistics.attribute_bytes = statistics.base_attribute_bytes;
  spacing = ChunkView ();
  if (header.localSchedule ())
  {
    const std::size_t chunk_start = position;
    status = readChunk (data, size, position, spacing_chunk_tag, spacing.data, spacing.size, error);
    if (status != ReadStatus::Ok)
    {
      error = (status == ReadStatus::Truncated ? "truncated stream: " : "spacing chunk: ") + error;
      return false;
    }
    statistics.spacing_bytes = position - chunk_start;
  }
  if (!readLevelChunks (data, size, wanted, header, position, levels, attributes, statistics, error))
    return false;
  statistics.total_bytes = position;
  return true;
}

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
