// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file fuzz_decoder.cpp
 * \brief libFuzzer target of the .ppss decoder (fuzz/README.md).
 *
 * The first input byte picks the target (byte % 5) and, for the whole-decoder targets, a few decoder
 * options (byte / 5); the rest of the input is the target's data:
 *   0  decodePointSet and describeStream on the data as they are
 *   1  decodeCells: depth (1..21) from the next byte, count (<= 4096) from the two after, then the bytes
 *   2  RangeDecoder + DisplacementModels: up to 2000 symbols, contexts from the input's bytes
 *   3  readHeader, then readChunk along the chunks (base, spacing in version 3, levels; on the data,
 *      then with CRCs recomputed)
 *   4  as 0, after recomputing every CRC of the header and of the chunks (so that mutations of the
 *      content reach the decoder instead of stopping at a CRC mismatch)
 * and bytes 250-252 and 253-255 the points layer's decoder and its round trip with the bound
 * (fuzz_points.h).
 * Targets 0 and 4 also feed the data to the incremental decoder, which must decode what decodePointSet
 * does (checkIncremental).
 * Besides "no crash, no sanitizer report", each target checks what the interfaces promise (a decoded
 * stream respects max_points, a decoded octree round-trips through the encoder, ...); a broken promise
 * aborts with "fuzz_decoder: check failed".
 */
#include "fuzz_check.h"
#include "fuzz_points.h"

#include <pcl_ppss/codec/base_set_coder.h>
#include <pcl_ppss/codec/detail/byte_io.h>
#include <pcl_ppss/codec/detail/range_coder.h>
#include <pcl_ppss/codec/detail/stream_format.h>
#include <pcl_ppss/codec/displacement_coder.h>
#include <pcl_ppss/codec/incremental_decoder.h>
#include <pcl_ppss/codec/stream_codec.h>

#include <pcl/console/print.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

using namespace pcl_ppss::codec;
using namespace pcl_ppss::codec::detail;

/** \brief The name FUZZ_CHECK reports (fuzz_check.h). */
constexpr char fuzz_target_name[] = "fuzz_decoder";

/** \brief FUZZ_DECODER_VERBOSE set (to anything): each target prints its outcome to stderr (for
 * reproducing a report, and for checking that the seeds decode). */
bool verbose = false;

/** \brief max_points of target 0 (the stream as it is: mutations rarely get past the CRCs). */
constexpr std::size_t fuzz_max_points = 20000;
/** \brief max_points of target 4 (the CRCs fixed: every mutation reaches the decoder), smaller so that
 * one input decodes in milliseconds. */
constexpr std::size_t fuzz_fixed_max_points = 2000;
/** \brief Symbols of the displacement-coder target. */
constexpr std::size_t fuzz_max_symbols = 2000;
/** \brief Cells of the octree target. */
constexpr std::size_t fuzz_max_cells = 4096;

std::uint32_t
loadU32 (const std::uint8_t* p)
{
  return static_cast<std::uint32_t> (p[0]) | (static_cast<std::uint32_t> (p[1]) << 8) |
         (static_cast<std::uint32_t> (p[2]) << 16) | (static_cast<std::uint32_t> (p[3]) << 24);
}

void
storeU32 (std::uint8_t* p, std::uint32_t v)
{
  for (int k = 0; k < 4; ++k)
    p[k] = static_cast<std::uint8_t> (v >> (8 * k));
}

/** \brief A copy of \a data with the 'PPSS' signature and every CRC-32 made right, read leniently along
 * the layout of src/codec/stream_format_write.cpp: header = magic, u16 version, u16 flags, u32 header size,
 * fields, and as its last 4 bytes the CRC-32 of the header bytes before them; then chunks of u8 tag,
 * u32 length, u32 CRC-32 of the payload, payload. Nothing else is changed: a header size that cannot
 * hold its CRC stops the patching, a chunk that runs past the end is left cut (and unpatched). */
std::vector<std::uint8_t>
withValidCrcs (const std::uint8_t* data, std::size_t size)
{
  std::vector<std::uint8_t> s (data, data + size);
  constexpr std::size_t fixed_prefix = 12; // magic, version, flags, header size
  if (s.size () < fixed_prefix)
    return s;
  std::memcpy (s.data (), stream_magic, sizeof stream_magic);
  const std::uint32_t header_size = loadU32 (s.data () + 8);
  if (header_size < fixed_prefix + 4 || header_size > s.size ())
    return s;
  storeU32 (s.data () + header_size - 4, crc32 (s.data (), header_size - 4));
  std::size_t position = header_size;
  while (s.size () - position >= chunk_overhead)
  {
    const std::uint32_t length = loadU32 (s.data () + position + 1);
    if (length > s.size () - position - chunk_overhead)
      break;
    storeU32 (s.data () + position + 5, crc32 (s.data () + position + chunk_overhead, length));
    position += chunk_overhead + length;
  }
  return s;
}

/** \brief The promises of a format-7 stream's decoded points: as many as its chunk announces, within
 * max_points, each with a normal and its nearest surface point, all finite. */
void
checkPoints (const DecodedPoints& points, const CodecStatistics& statistics, const DecoderOptions& options)
{
  if (!points.present)
  {
    FUZZ_CHECK (points.positions.empty ());
    return;
  }
  FUZZ_CHECK (points.positions.size () == statistics.points_count);
  FUZZ_CHECK (points.positions.size () <= options.max_points);
  FUZZ_CHECK (points.normals.size () == points.positions.size ());
  FUZZ_CHECK (points.nearest.size () == points.positions.size ());
  for (std::size_t i = 0; i < points.positions.size (); ++i)
  {
    FUZZ_CHECK (points.positions[i].allFinite () && points.normals[i].allFinite ());
    FUZZ_CHECK (points.nearest[i] < statistics.output_points || statistics.output_points == 0);
  }
}

/** \brief The promises of a decoded format-4 stream's attributes: at most one row per decoded point,
 * exactly the rows of the prefix of the levels they cover. */
void
checkAttributes (const pcl_ppss::refine::Hierarchy& result, const DecodedAttributes& attributes,
                 const CodecStatistics& statistics, const DecoderOptions& options)
{
  if (attributes.kind == AttributeKind::None)
  {
    FUZZ_CHECK (attributes.values.values.empty () && attributes.levels == -1);
    return;
  }
  FUZZ_CHECK (!options.geometry_only);
  FUZZ_CHECK (attributes.values.channels == attributeChannels (attributes.kind));
  FUZZ_CHECK (attributes.levels >= 0 && static_cast<std::size_t> (attributes.levels) <= statistics.levels.size ());
  FUZZ_CHECK (attributes.values.values.size () ==
              attributes.values.channels * result.level_offsets[static_cast<std::size_t> (attributes.levels) + 1]);
  for (const float v : attributes.values.values)
    FUZZ_CHECK (std::isfinite (v));
}

/** \brief The incremental decoder on the same bytes, fed in chunks of 1 + size % 1024: never a crash,
 * never an error on what decodePointSet decoded (\a decoded), and then its levels and hierarchy (bit
 * for bit); a stream whose points chunk was decoded is compared only for its levels (the points' contexts
 * ask the surface's normals of a final pass). */
void
checkIncremental (const std::uint8_t* data, std::size_t size, const DecoderOptions& options, bool decoded,
                  const pcl_ppss::refine::Hierarchy& result, const CodecStatistics& statistics, bool points_present)
{
  IncrementalDecoder incremental (options);
  const std::size_t chunk = 1 + size % 1024;
  bool fed = true;
  for (std::size_t at = 0; fed && at < size; at += chunk)
    fed = incremental.append (data + at, std::min (chunk, size - at));
  FUZZ_CHECK (fed == incremental.error ().empty ());
  if (!decoded)
    return;
  FUZZ_CHECK (fed);
  FUZZ_CHECK (incremental.levelsReady () == static_cast<int> (statistics.levels.size ()) + 1);
  if (points_present)
    return;
  const pcl_ppss::refine::Hierarchy& levels = incremental.hierarchy ();
  FUZZ_CHECK (levels.points.size () == result.points.size () && levels.normals.size () == result.normals.size ());
  FUZZ_CHECK (levels.level_offsets == result.level_offsets);
  FUZZ_CHECK (
    std::memcmp (levels.points.data (), result.points.data (), result.points.size () * sizeof (result.points[0])) == 0);
  FUZZ_CHECK (std::memcmp (levels.normals.data (), result.normals.data (),
                           result.normals.size () * sizeof (result.normals[0])) == 0);
}

/** \brief Targets 0 and 4. \a variant (the selector byte / 5): bit 0 turns the final normal/curvature
 * pass off, bits 1-2 ask for levels 0..max_level (0: all, 1..3: max_level 0..2), bit 3 decodes the
 * geometry only (format 4's attribute chunks skipped). */
void
fuzzWholeDecoder (const std::uint8_t* data, std::size_t size, unsigned int variant, std::size_t max_points)
{
  // No data at all as (nullptr, 0), which the interface accepts (fuzz/README.md, "Findings").
  if (size == 0)
    data = nullptr;
  DecoderOptions options;
  options.max_points = max_points;
  options.threads = 1;
  options.final_geometry = (variant & 1u) == 0;
  const unsigned int level_choice = (variant >> 1) & 3u;
  options.max_level = level_choice == 0 ? -1 : static_cast<int> (level_choice) - 1;
  options.geometry_only = (variant & 8u) != 0;

  pcl_ppss::refine::Hierarchy result;
  DecodedAttributes attributes;
  DecodedPoints points;
  CodecStatistics statistics;
  std::string error;
  const bool decoded = decodePointSet (data, size, options, result, attributes, points, statistics, error);

  StreamHeader header;
  CodecStatistics described;
  std::string describe_error;
  const bool description = describeStream (data, size, header, described, describe_error);

  if (verbose)
    std::fprintf (stderr,
                  "fuzz_decoder: decodePointSet (max_level %d, final_geometry %d, geometry_only %d): %s, %zu points, "
                  "%zu levels, attributes of %d%s%s; describeStream: %s%s%s\n",
                  options.max_level, options.final_geometry ? 1 : 0, options.geometry_only ? 1 : 0,
                  decoded ? "ok" : "failed", result.points.size (), statistics.levels.size (), attributes.levels,
                  decoded ? "" : ": ", decoded ? "" : error.c_str (), description ? "ok" : "failed",
                  description ? "" : ": ", description ? "" : describe_error.c_str ());
  checkIncremental (data, size, options, decoded, result, statistics, points.present);
  if (!decoded)
  {
    FUZZ_CHECK (!error.empty ());
    return;
  }
  FUZZ_CHECK (statistics.output_points <= options.max_points);
  FUZZ_CHECK (result.points.size () == statistics.output_points);
  FUZZ_CHECK (statistics.total_bytes <= size);
  FUZZ_CHECK (statistics.levels.size () <= static_cast<std::size_t> (statistics.levels_in_stream));
  if (options.max_level >= 0)
    FUZZ_CHECK (statistics.levels.size () <= static_cast<std::size_t> (options.max_level));
  checkAttributes (result, attributes, statistics, options);
  checkPoints (points, statistics, options);
  // A geometry-only decode does not check the attribute chunks' CRCs, which describeStream does.
  if (options.max_level < 0 && !options.geometry_only)
  {
    // describeStream rejects only what decodePointSet rejects before decoding, and reads every level.
    FUZZ_CHECK (description);
    FUZZ_CHECK (described.levels.size () == statistics.levels.size ());
    FUZZ_CHECK (described.total_bytes == statistics.total_bytes);
  }
}

/** \brief Target 1: the base-set octree. */
void
fuzzCells (const std::uint8_t* data, std::size_t size)
{
  if (size < 3)
    return;
  const unsigned int depth = 1 + data[0] % max_grid_depth;
  const std::size_t count =
    (static_cast<std::size_t> (data[1]) | (static_cast<std::size_t> (data[2]) << 8)) % (fuzz_max_cells + 1);
  std::vector<std::uint64_t> codes;
  std::string error;
  const bool decoded = decodeCells (data + 3, size - 3, depth, count, codes, error);
  if (verbose)
    std::fprintf (stderr, "fuzz_decoder: decodeCells (depth %u, count %zu): %s%s\n", depth, count,
                  decoded ? "ok" : "failed: ", decoded ? "" : error.c_str ());
  if (!decoded)
  {
    FUZZ_CHECK (!error.empty ());
    return;
  }
  FUZZ_CHECK (codes.size () == count);
  for (std::size_t k = 0; k < codes.size (); ++k)
  {
    FUZZ_CHECK ((codes[k] >> (3 * depth)) == 0);
    FUZZ_CHECK (k == 0 || codes[k - 1] < codes[k]);
    FUZZ_CHECK (mortonCode (mortonCell (codes[k], depth), depth) == codes[k]);
  }
  // What decodes is what the encoder writes for those cells.
  const std::vector<std::uint8_t> again = encodeCells (codes, depth);
  std::vector<std::uint64_t> round_trip;
  FUZZ_CHECK (decodeCells (again.data (), again.size (), depth, count, round_trip, error));
  FUZZ_CHECK (round_trip == codes);
}

/** \brief The context of target 2's symbol \a index: through makeDisplacementContext from the
 * decoded history and a curvature from \a byte, or (when \a direct) straight from \a byte. */
DisplacementContext
contextFor (ContextMode mode, bool direct, std::uint8_t byte, std::size_t index,
            const std::vector<std::int64_t>& history)
{
  if (direct)
  {
    DisplacementContext context;
    context.activity = byte % DisplacementModels::activity_classes;
    context.curvature = (byte >> 3) % DisplacementModels::curvature_classes;
    context.bend = (byte >> 5) % 3;
    return context;
  }
  const std::size_t n = history.size ();
  // The last two values of the history, or (every other symbol, by the byte's low bit) an older one.
  const std::int64_t previous = n >= 1 ? history[(byte & 1u) ? (byte ^ index) % n : n - 1] : 0;
  const std::int64_t before_previous = n >= 2 ? history[n - 2] : 0;
  const double curvature_times_h = static_cast<std::int8_t> (byte) / 400.0; // |.| up to 0.32: every class
  DisplacementContext context = makeDisplacementContext (mode, curvature_times_h);
  if (mode != ContextMode::PerLevel)
  {
    // An activity from the history, as DisplacementPredictor derives one from the neighbours.
    std::uint64_t magnitude = static_cast<std::uint64_t> (previous < 0 ? -previous : previous) +
                              static_cast<std::uint64_t> (before_previous < 0 ? -before_previous : before_previous);
    unsigned int length = 0;
    for (; magnitude != 0; magnitude >>= 1)
      ++length;
    context.activity = std::min (length, DisplacementModels::activity_classes - 1);
  }
  return context;
}

/** \brief Target 2: the range decoder and the displacement models. data[0]: bit 0 context mode, bit 1
 * direct contexts, bits 2-4 the share (in eighths) of the rest that are context bytes (taken from
 * the end); the other bytes are the range coder's. */
void
fuzzDisplacements (const std::uint8_t* data, std::size_t size)
{
  if (size < 1)
    return;
  const std::uint8_t control = data[0];
  const ContextMode mode = (control & 1u) ? ContextMode::Neighbourhood : ContextMode::PerLevel;
  const bool direct = (control & 2u) != 0;
  const std::size_t rest = size - 1;
  const std::size_t context_bytes = rest * ((control >> 2) & 7u) / 8;
  const std::uint8_t* coded = data + 1;
  const std::size_t coded_size = rest - context_bytes;
  const std::uint8_t* context_data = coded + coded_size;

  RangeDecoder decoder (coded, coded_size);
  DisplacementModels models;
  std::vector<DisplacementContext> contexts;
  std::vector<CodedDisplacement> symbols;
  std::vector<std::int64_t> history;
  for (std::size_t index = 0; index < fuzz_max_symbols; ++index)
  {
    const std::uint8_t byte = context_bytes > 0 ? context_data[index % context_bytes] : 0;
    const DisplacementContext context = contextFor (mode, direct, byte, index, history);
    FUZZ_CHECK (context.activity < DisplacementModels::activity_classes);
    FUZZ_CHECK (context.curvature < DisplacementModels::curvature_classes);
    FUZZ_CHECK (context.bend < 3);
    CodedDisplacement symbol;
    if (!models.decode (decoder, context, symbol))
      break;
    if (!symbol.skip)
    {
      FUZZ_CHECK (symbol.k >= -max_quantized_magnitude && symbol.k <= max_quantized_magnitude);
      history.push_back (symbol.k);
    }
    contexts.push_back (context);
    symbols.push_back (symbol);
    FUZZ_CHECK (decoder.consumed () >= decoder.overrun ());
    if (decoder.overrun () > 16) // the real decoder stops at the first overrun; a little past it here
      break;
  }

  if (verbose)
    std::fprintf (stderr, "fuzz_decoder: DisplacementModels::decode: %zu symbols from %zu bytes (overrun %zu)\n",
                  symbols.size (), coded_size, decoder.overrun ());

  // The encoder writes those symbols so that a fresh decoder reads them back.
  std::vector<std::uint8_t> bytes;
  {
    RangeEncoder encoder (bytes);
    DisplacementModels encoding;
    for (std::size_t k = 0; k < symbols.size (); ++k)
      encoding.encode (encoder, contexts[k], symbols[k]);
    encoder.finish ();
  }
  RangeDecoder again (bytes.data (), bytes.size ());
  DisplacementModels decoding;
  for (std::size_t k = 0; k < symbols.size (); ++k)
  {
    CodedDisplacement symbol;
    FUZZ_CHECK (decoding.decode (again, contexts[k], symbol));
    FUZZ_CHECK (symbol == symbols[k]);
  }
  FUZZ_CHECK (again.overrun () == 0);
}

/** \brief The tag after chunk number \a index (tagged \a tag) of a stream with \a header (null: no header
 * read, level chunks after the base chunk): version 3 puts the spacing chunk after the base chunk,
 * version 4 an attribute chunk after the base chunk and after every level chunk. */
std::uint8_t
nextTag (std::uint8_t tag, const StreamHeader* header, unsigned int index)
{
  if (header == nullptr)
    return level_chunk_tag;
  if (header->hasAttributes () && (tag == base_chunk_tag || tag == level_chunk_tag))
    return attribute_chunk_tag;
  if (header->localSchedule () && (tag == base_chunk_tag || (tag == attribute_chunk_tag && index == 1)))
    return spacing_chunk_tag;
  return level_chunk_tag;
}

/** \brief Target 3's walk: the header, then the base chunk, the spacing chunk, the level chunks and the
 * attribute chunks in the order of the header's version, until one does not read. */
void
walkChunks (const std::uint8_t* data, std::size_t size)
{
  StreamHeader header;
  std::size_t header_bytes = 0;
  std::string error;
  const ReadStatus status = readHeader (data, size, header, header_bytes, error);
  std::size_t position = 0;
  std::uint8_t tag = size > 0 ? data[0] : base_chunk_tag; // without a header: chunks from the start
  if (verbose)
    std::fprintf (stderr, "fuzz_decoder: readHeader: %s%s\n",
                  status == ReadStatus::Ok ? "ok" : "failed: ", status == ReadStatus::Ok ? "" : error.c_str ());
  if (status == ReadStatus::Ok)
  {
    FUZZ_CHECK (header_bytes > 0 && header_bytes <= size);
    FUZZ_CHECK (header.schedule.size () <= max_stream_levels);
    FUZZ_CHECK (header.grid_depth >= 1 && header.grid_depth <= max_grid_depth);
    FUZZ_CHECK (header.base_points >= 3 && header.base_points <= max_stream_base_points);
    position = header_bytes;
    tag = base_chunk_tag;
  }
  else
    FUZZ_CHECK (!error.empty () && header_bytes == 0);

  for (unsigned int chunk = 0; chunk <= 2 * max_stream_levels + 2; ++chunk)
  {
    const std::size_t before = position;
    const std::uint8_t* payload = nullptr;
    std::size_t payload_size = 0;
    const ReadStatus chunk_status = readChunk (data, size, position, tag, payload, payload_size, error);
    if (verbose)
      std::fprintf (
        stderr, "fuzz_decoder: readChunk '%c' at %zu: %s%s\n", static_cast<char> (tag), before,
        chunk_status == ReadStatus::Ok ? "ok" : "failed: ", chunk_status == ReadStatus::Ok ? "" : error.c_str ());
    if (chunk_status != ReadStatus::Ok)
    {
      FUZZ_CHECK (position == before && payload == nullptr && payload_size == 0);
      break;
    }
    FUZZ_CHECK (payload != nullptr || payload_size == 0);
    FUZZ_CHECK (position == before + chunk_overhead + payload_size && position <= size);
    FUZZ_CHECK (payload == nullptr || (payload == data + before + chunk_overhead));
    if (tag == level_chunk_tag)
    {
      LevelPayload level;
      if (parseLevelPayload (payload, payload_size, level, error))
      {
        FUZZ_CHECK (level.points <= level.symbols);
        FUZZ_CHECK (level.coded + level.coded_size == payload + payload_size);
        FUZZ_CHECK (level.coded_size + level_payload_prefix == payload_size);
      }
    }
    tag = nextTag (tag, status == ReadStatus::Ok ? &header : nullptr, chunk);
  }
  // A position past the end is refused, not read.
  std::size_t past = size + 1;
  const std::uint8_t* payload = nullptr;
  std::size_t payload_size = 0;
  FUZZ_CHECK (readChunk (data, size, past, level_chunk_tag, payload, payload_size, error) == ReadStatus::Invalid);
}

} // namespace

extern "C" int
LLVMFuzzerInitialize (int*, char***)
{
  verbose = std::getenv ("FUZZ_DECODER_VERBOSE") != nullptr;
  // The library's PCL_ERROR/PCL_WARN on corrupt input would flood the fuzzer's output.
  pcl::console::setVerbosityLevel (verbose ? pcl::console::L_DEBUG : pcl::console::L_ALWAYS);
  return 0;
}

extern "C" int
LLVMFuzzerTestOneInput (const std::uint8_t* data, std::size_t size)
{
  if (size == 0)
    return 0;
  const unsigned int selector = data[0];
  // libFuzzer's buffer ends exactly at data + size: AddressSanitizer catches a read past the target's
  // bytes without another copy.
  const std::uint8_t* bytes = data + 1;
  const std::size_t count = size - 1;
  // Bytes 250-255 (never a seed's selector of targets 0-4, whose option bits stop at 79): a format-7
  // stream's points layer.
  if (selector >= 250)
  {
    if (selector < 253)
      pcl_ppss_fuzz::fuzzPointLayer (bytes, count);
    else
      pcl_ppss_fuzz::fuzzPointBound (bytes, count);
    return 0;
  }
  switch (selector % 5)
  {
  case 0:
    fuzzWholeDecoder (bytes, count, selector / 5, fuzz_max_points);
    break;
  case 1:
    fuzzCells (bytes, count);
    break;
  case 2:
    fuzzDisplacements (bytes, count);
    break;
  case 3:
  {
    walkChunks (bytes, count);
    const std::vector<std::uint8_t> fixed = withValidCrcs (bytes, count);
    walkChunks (fixed.empty () ? bytes : fixed.data (), fixed.size ());
    break;
  }
  default:
  {
    const std::vector<std::uint8_t> fixed = withValidCrcs (bytes, count);
    fuzzWholeDecoder (fixed.empty () ? bytes : fixed.data (), fixed.size (), selector / 5, fuzz_fixed_max_points);
    break;
  }
  }
  return 0;
}
