// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file stream_format_read.cpp
 * \brief A stream's header and chunks read: the header's frame, CRC and fields, then its fields'
 * ranges checked (readHeader); a chunk's tag, length and CRC (readChunk, skipChunk); a level chunk's
 * counts (parseLevelPayload). Nothing is allocated from a field before it is checked (docs/FORMAT.md).
 */
#include <pcl_ppss/codec/detail/byte_io.h>
#include <pcl_ppss/codec/detail/stream_format.h>
#include <pcl_ppss/refine/level_schedule.h>

#include <algorithm>
#include <string>

namespace pcl_ppss {
namespace codec {
namespace detail {

namespace {

constexpr std::size_t max_header_bytes = 4096;

/** The header's frame: its signature, version and flags, its declared size (\a declared_size, the
 * whole header) within the stream, and its CRC-32 (the last 4 bytes of the header). \a fields_begin is
 * where the fields start. */
ReadStatus
readHeaderFrame (const std::uint8_t* data, std::size_t size, StreamHeader& header, std::uint32_t& declared_size,
                 std::size_t& fields_begin, std::string& error)
{
  // Byte by byte: data may be null when size is 0 (memcmp's pointers must be valid even then).
  bool signature = true;
  for (std::size_t k = 0; k < 4 && k < size; ++k)
    signature = signature && data[k] == stream_magic[k];
  if (!signature)
  {
    error = "not a ppss stream (no 'PPSS' signature)";
    return ReadStatus::Invalid;
  }
  ByteReader r (data, size);
  const std::uint8_t* magic = nullptr;
  if (!r.span (4, magic) || !r.u16 (header.version) || !r.u16 (header.flags) || !r.u32 (declared_size))
  {
    error = "the stream ends inside its header";
    return ReadStatus::Truncated;
  }
  if (header.version < oldest_stream_version || header.version > newest_stream_version)
  {
    error = "ppss format version " + std::to_string (header.version) + "; this decoder reads versions " +
            std::to_string (oldest_stream_version) + " to " + std::to_string (newest_stream_version);
    return ReadStatus::Invalid;
  }
  if (declared_size < r.position () + 4 || declared_size > max_header_bytes)
  {
    error = "the header size field is invalid (" + std::to_string (declared_size) + " bytes)";
    return ReadStatus::Invalid;
  }
  if (declared_size > size)
  {
    error = "the stream ends inside its header";
    return ReadStatus::Truncated;
  }
  std::uint32_t stored_crc = 0;
  ByteReader crc_reader (data + declared_size - 4, 4);
  crc_reader.u32 (stored_crc);
  if (crc32 (data, declared_size - 4) != stored_crc)
  {
    error = "the header is corrupt (CRC-32 mismatch)";
    return ReadStatus::Invalid;
  }
  fields_begin = r.position ();
  return ReadStatus::Ok;
}

/** The levels of a header: their count, then (rho, h) of each, or of the first only when \a halving
 * (the rest halve it); false (\a error set) when there are more than max_stream_levels. */
bool
readSchedule (ByteReader& fields, bool halving, StreamHeader& header, std::string& error)
{
  std::uint8_t levels = 0;
  if (!fields.u8 (levels))
    return false;
  if (levels > max_stream_levels)
  {
    error = "the header announces " + std::to_string (levels) + " levels (at most " +
            std::to_string (max_stream_levels) + ")";
    return false;
  }
  const unsigned int stored = halving ? std::min (1u, unsigned (levels)) : levels;
  for (unsigned int k = 0; k < stored; ++k)
  {
    refine::LevelParameters level;
    if (!fields.f64 (level.rho) || !fields.f64 (level.h))
      return false;
    header.schedule.push_back (level);
  }
  if (halving && levels > 0)
    header.schedule = refine::halvingSchedule (levels, header.schedule[0].rho, header.schedule[0].h);
  return true;
}

/** The fields of a version 1-5 header, in writeFixedHeaderFields' order, up to the refine region. */
bool
readFixedHeaderFields (ByteReader& fields, StreamHeader& header, std::string& error)
{
  std::uint8_t context_mode = 0;
  bool ok = fields.u64 (header.input_points);
  for (int k = 0; k < 3; ++k)
    ok = ok && fields.f64 (header.box_min[k]);
  for (int k = 0; k < 3; ++k)
    ok = ok && fields.f64 (header.box_max[k]);
  ok = ok && fields.f64 (header.error_bound) && fields.f64 (header.displacement_step) &&
       fields.f64 (header.grid_step) && fields.u8 (header.grid_depth) && fields.u8 (header.polynomial_order) &&
       fields.u8 (header.max_rounds) && fields.u8 (context_mode) && fields.f64 (header.cutoff) &&
       fields.f64 (header.final_h) && fields.u32 (header.base_points);
  header.context_mode = static_cast<ContextMode> (context_mode);
  if (!ok || !readSchedule (fields, false, header, error))
    return false;
  if (header.hasAttributeFields ())
    return fields.u8 (header.luma_error) && fields.u8 (header.chroma_error) && fields.f64 (header.intensity_error);
  return true;
}

/** The fields of a version-6 header, in writeCompactHeaderFields' order, up to the refine region. */
bool
readCompactHeaderFields (ByteReader& fields, StreamHeader& header, std::string& error)
{
  std::uint8_t layout = 0, context_mode = 0;
  std::uint64_t base_points = 0;
  bool ok = fields.u8 (layout) && fields.varint (header.input_points);
  if (ok && (layout & ~(final_width_field | halving_schedule_field)) != 0)
  {
    error = "the header's layout byte " + std::to_string (layout) + " uses bits other than 0 and 1";
    return false;
  }
  for (auto* corner : {&header.box_min, &header.box_max})
    for (int k = 0; k < 3; ++k)
      ok = ok && fields.f64 ((*corner)[k]);
  ok = ok && fields.f64 (header.error_bound) && fields.f64 (header.displacement_step) &&
       fields.f64 (header.grid_step) && fields.u8 (header.grid_depth) && fields.u8 (header.polynomial_order) &&
       fields.u8 (header.max_rounds) && fields.u8 (context_mode);
  header.context_mode = static_cast<ContextMode> (context_mode);
  if (ok && (layout & final_width_field))
    ok = fields.f64 (header.final_h) && header.final_h != 0.0; // 0 is written by leaving it out
  ok = ok && fields.varint (base_points);
  header.base_points = static_cast<std::uint32_t> (std::min<std::uint64_t> (base_points, 0xffffffffu));
  if (!ok || !readSchedule (fields, (layout & halving_schedule_field) != 0, header, error))
    return false;
  if (header.attributeFlags () != 0)
    return fields.u8 (header.luma_error) && fields.u8 (header.chroma_error) && fields.f64 (header.intensity_error);
  return true;
}

/** The header's fields, in writeHeader's order; false (\a error set) when they do not fill \a fields
 * exactly or announce too many levels. */
bool
readHeaderFields (ByteReader& fields, StreamHeader& header, std::string& error)
{
  error.clear (); // set below only by a field that is read but refused
  bool ok = header.compactHeader () ? readCompactHeaderFields (fields, header, error)
                                    : readFixedHeaderFields (fields, header, error);
  if (!error.empty ())
    return false;
  if (ok && header.hasRefineRegion ())
    ok = fields.f64 (header.region.min.x ()) && fields.f64 (header.region.min.y ()) &&
         fields.f64 (header.region.max.x ()) && fields.f64 (header.region.max.y ()) &&
         fields.f64 (header.region.margin);
  if (!ok || fields.remaining () != 0)
  {
    error = "the header's fields do not fill its declared size";
    return false;
  }
  return true;
}

} // namespace

ReadStatus
readHeader (const std::uint8_t* data, std::size_t size, StreamHeader& header, std::size_t& header_bytes,
            std::string& error)
{
  header = StreamHeader ();
  header_bytes = 0;
  std::uint32_t declared_size = 0;
  std::size_t fields_begin = 0;
  if (const ReadStatus frame = readHeaderFrame (data, size, header, declared_size, fields_begin, error);
      frame != ReadStatus::Ok)
    return frame;
  ByteReader fields (data + fields_begin, declared_size - 4 - fields_begin);
  if (!readHeaderFields (fields, header, error))
    return ReadStatus::Invalid;
  const std::string field_error = checkHeaderFields (header);
  if (!field_error.empty ())
  {
    error = "invalid header: " + field_error;
    return ReadStatus::Invalid;
  }
  header_bytes = declared_size;
  return ReadStatus::Ok;
}

namespace {

/** The framing of the chunk at \a position: its tag checked, its length and stored CRC read and its
 * payload inside the data; the CRC is not checked. \a chunk_bytes: the whole chunk's size. */
ReadStatus
readChunkFrame (const std::uint8_t* data, std::size_t size, std::size_t position, std::uint8_t expected_tag,
                const std::uint8_t*& payload, std::uint32_t& length, std::uint32_t& stored_crc,
                std::size_t& chunk_bytes, std::string& error)
{
  payload = nullptr;
  if (position > size)
  {
    error = "chunk position past the end";
    return ReadStatus::Invalid;
  }
  ByteReader r (data + position, size - position);
  std::uint8_t tag = 0;
  if (!r.u8 (tag))
  {
    error = "the stream ends before the chunk";
    return ReadStatus::Truncated;
  }
  if (tag != expected_tag)
  {
    error =
      std::string ("expected a '") + static_cast<char> (expected_tag) + "' chunk, found tag " + std::to_string (tag);
    return ReadStatus::Invalid;
  }
  if (!r.u32 (length) || !r.u32 (stored_crc) || !r.span (length, payload))
  {
    error = "the stream ends inside the chunk";
    payload = nullptr;
    return ReadStatus::Truncated;
  }
  chunk_bytes = r.position ();
  return ReadStatus::Ok;
}

} // namespace

ReadStatus
readChunk (const std::uint8_t* data, std::size_t size, std::size_t& position, std::uint8_t expected_tag,
           const std::uint8_t*& payload, std::size_t& payload_size, std::string& error)
{
  payload_size = 0;
  std::uint32_t length = 0, stored_crc = 0;
  std::size_t chunk_bytes = 0;
  const ReadStatus status =
    readChunkFrame (data, size, position, expected_tag, payload, length, stored_crc, chunk_bytes, error);
  if (status != ReadStatus::Ok)
    return status;
  if (crc32 (payload, length) != stored_crc)
  {
    error = "the chunk is corrupt (CRC-32 mismatch)";
    payload = nullptr;
    return ReadStatus::Invalid;
  }
  payload_size = length;
  position += chunk_bytes;
  return ReadStatus::Ok;
}

ReadStatus
skipChunk (const std::uint8_t* data, std::size_t size, std::size_t& position, std::uint8_t expected_tag,
           std::string& error)
{
  const std::uint8_t* payload = nullptr;
  std::uint32_t length = 0, stored_crc = 0;
  std::size_t chunk_bytes = 0;
  const ReadStatus status =
    readChunkFrame (data, size, position, expected_tag, payload, length, stored_crc, chunk_bytes, error);
  if (status == ReadStatus::Ok)
    position += chunk_bytes;
  return status;
}

bool
parseLevelPayload (const std::uint8_t* payload, std::size_t size, LevelPayload& level, std::string& error)
{
  level = LevelPayload ();
  ByteReader r (payload, size);
  if (!r.u32 (level.symbols) || !r.u32 (level.points))
  {
    error = "a level chunk is shorter than its counts";
    return false;
  }
  if (level.points > level.symbols)
  {
    error = "a level chunk announces more points than symbols";
    return false;
  }
  level.coded = payload + r.position ();
  level.coded_size = r.remaining ();
  return true;
}

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
