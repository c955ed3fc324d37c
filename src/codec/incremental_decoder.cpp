// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file incremental_decoder.cpp
 * \brief codec::IncrementalDecoder: the stream's parts read in order as their bytes arrive (header,
 * base, base attributes, spacing, then level and level attributes), the refinement stepped once per
 * complete level chunk (docs/DESIGN.md 5.9).
 */
#include <pcl_ppss/codec/detail/local_schedule.h>
#include <pcl_ppss/codec/detail/stream_common.h>
#include <pcl_ppss/codec/detail/stream_decoder.h>
#include <pcl_ppss/codec/detail/stream_format.h>
#include <pcl_ppss/codec/incremental_decoder.h>
#include <pcl_ppss/mls/point_spacing.h>
#include <pcl_ppss/refine/band_filter.h>
#include <pcl_ppss/refine/hierarchy_builder.h>
#include <pcl_ppss/refine/refinement.h>

#include <algorithm>
#include <vector>

namespace pcl_ppss {
namespace codec {

using detail::ReadStatus;

namespace detail {

/** \brief The part of the stream the incremental decoder waits for. */
enum class StreamPart
{
  Header,
  Base,
  BaseAttributes,
  Spacing,
  Level,
  LevelAttributes,
  Done,
  Failed
};

} // namespace detail

namespace {

/** \brief Empty when the incremental decoder can decode with \a options, else why not. */
std::string
checkIncrementalOptions (const DecoderOptions& options)
{
  if (!refine::isIdentityGains (options.level_gains))
    return "the incremental decoder has no band filter (level gains): decode the whole stream with "
           "decodePointSet for it";
  if (options.adaptive_levels > 0)
    return "the incremental decoder has no adaptive levels: decode the whole stream with decodePointSet for them";
  return {};
}

} // namespace

namespace detail {

/** \brief A chunk read: where its payload is in the bytes (an offset: the bytes grow), its size, and
 * the whole chunk's size. */
struct ChunkAt
{
  std::size_t begin = 0, size = 0, bytes = 0;
};

} // namespace detail

using Part = detail::StreamPart;
using detail::ChunkAt;

/** \brief Everything between appends: the bytes, where the next part starts, the decoded state. */
struct IncrementalDecoder::State
{
  explicit State (const DecoderOptions& o) : options (o) {}

  bool fail (const std::string& why);
  bool advance ();
  bool readHeaderPart ();
  ReadStatus readPart (std::uint8_t tag, const std::string& name, ChunkAt& chunk);
  bool readBasePart ();
  bool startLevels ();
  bool readLevel ();
  bool readLevelAttributes ();
  bool levelReady ();
  double finalWidthAt (std::size_t levels, std::string& why) const;

  DecoderOptions options;
  LevelCallback callback;
  std::vector<std::uint8_t> bytes;
  std::size_t received = 0;
  std::size_t position = 0;  ///< where the part waited for starts, in \c bytes
  std::size_t discarded = 0; ///< bytes of the stream before \c bytes (read and no longer needed)
  Part part = Part::Header;
  StreamHeader header;
  std::size_t wanted = 0; ///< levels to decode
  ChunkAt base_chunk, spacing_chunk;
  pcl::PointCloud<pcl::PointXYZ>::Ptr base;
  refine::SpacingMap spacing_map;
  std::unique_ptr<detail::LevelDecoders> coders;
  refine::HierarchyStepper stepper;
  int ready = 0;
  bool current_valid = false; ///< current is the hierarchy of the latest ready level
  refine::Hierarchy current;
  CodecStatistics statistics;
  std::string error, skipped;
};

bool
IncrementalDecoder::State::fail (const std::string& why)
{
  error = why;
  part = Part::Failed;
  coders.reset ();
  stepper = refine::HierarchyStepper ();
  current = refine::Hierarchy ();
  current_valid = false;
  return false;
}

bool
IncrementalDecoder::State::advance ()
{
  switch (part)
  {
  case Part::Header:
    return readHeaderPart ();
  case Part::Base:
  case Part::BaseAttributes:
  case Part::Spacing:
    return readBasePart ();
  case Part::Level:
    return readLevel ();
  case Part::LevelAttributes:
    return readLevelAttributes ();
  default:
    return false;
  }
}

bool
IncrementalDecoder::State::readHeaderPart ()
{
  std::size_t header_bytes = 0;
  std::string why;
  const ReadStatus status = detail::readHeader (bytes.data (), bytes.size (), header, header_bytes, why);
  if (status != ReadStatus::Ok)
    return status == ReadStatus::Invalid ? fail (why) : false;
  detail::describeHeader (header, statistics);
  statistics.header_bytes = header_bytes;
  statistics.total_bytes = header_bytes;
  position = header_bytes;
  wanted = options.max_level < 0 ? header.schedule.size ()
                                 : std::min<std::size_t> (header.schedule.size (), options.max_level);
  if (header.hasAttributes ())
    skipped = "the attribute chunks (geometry only; decode the whole stream for the attributes)";
  if (header.hasPointsLayer ())
    skipped += std::string (skipped.empty () ? "" : "; ") +
               "the points chunk (the surface only; decode the whole stream for the points)";
  part = Part::Base;
  return true;
}

ReadStatus
IncrementalDecoder::State::readPart (std::uint8_t tag, const std::string& name, ChunkAt& chunk)
{
  std::size_t at = position;
  const std::uint8_t* payload = nullptr;
  std::string why;
  const ReadStatus status = tag == detail::attribute_chunk_tag
                              ? detail::skipChunk (bytes.data (), bytes.size (), at, tag, why)
                              : detail::readChunk (bytes.data (), bytes.size (), at, tag, payload, chunk.size, why);
  if (status == ReadStatus::Invalid)
    fail (name + ": " + why);
  if (status != ReadStatus::Ok)
    return status;
  chunk.begin = payload ? static_cast<std::size_t> (payload - bytes.data ()) : 0;
  chunk.bytes = at - position;
  position = at;
  statistics.total_bytes = discarded + position;
  return status;
}

/** The base set's chunks (base, its attributes, spacing), then the base set decoded. */
bool
IncrementalDecoder::State::readBasePart ()
{
  ChunkAt chunk;
  if (part == Part::Base)
  {
    if (readPart (detail::base_chunk_tag, "base set", base_chunk) != ReadStatus::Ok)
      return false;
    statistics.base_bytes = base_chunk.bytes;
    part = header.hasAttributes () ? Part::BaseAttributes : Part::Spacing;
    return header.hasAttributes () || header.localSchedule () ? true : startLevels ();
  }
  if (part == Part::BaseAttributes)
  {
    if (readPart (detail::attribute_chunk_tag, "base set attributes", chunk) != ReadStatus::Ok)
      return false;
    statistics.base_attribute_bytes = statistics.attribute_bytes = chunk.bytes;
    part = Part::Spacing;
    return header.localSchedule () ? true : startLevels ();
  }
  if (readPart (detail::spacing_chunk_tag, "spacing chunk", spacing_chunk) != ReadStatus::Ok)
    return false;
  statistics.spacing_bytes = spacing_chunk.bytes;
  return startLevels ();
}

/** P_0 decoded (the base chunk and with the local schedule the spacing map), the build started. */
bool
IncrementalDecoder::State::startLevels ()
{
  std::string why;
  if (why = detail::checkAnnouncedPoints (header, {}, options); !why.empty ())
    return fail (why);
  detail::ChunkView spacing;
  if (header.localSchedule ())
    spacing = detail::ChunkView{bytes.data () + spacing_chunk.begin, spacing_chunk.size};
  if (!detail::decodeBaseSet (header, bytes.data () + base_chunk.begin, base_chunk.size, spacing, options.threads, base,
                              spacing_map, why))
    return fail (why);
  // decodeLevels' settings, with every level of the stream: a step reads only its own level's.
  refine::RefinementSettings settings = detail::refinementSettingsOf (header, header.schedule.size (), options.threads);
  settings.final_geometry = options.final_geometry;
  settings.fit_normals = settings.fit_normals && !options.final_pass;
  settings.curvature_field = options.curvature_field;
  if (header.localSchedule ())
    detail::setLocalSchedule (settings, spacing_map, header);
  coders = std::make_unique<detail::LevelDecoders> (header);
  detail::LevelDecoders* levels = coders.get ();
  settings.hook = [levels] (const refine::InsertionContext& insertion, double) { return levels->place (insertion); };
  refine::RefinementRun run;
  refine::BuildOptions build;
  if (!refine::prepareBuild (*base, settings, run, build, why) ||
      !stepper.start (base, detail::viewpointHints (*base), nullptr, build, why))
    return fail ("refinement failed: " + why);
  part = Part::Level;
  return levelReady ();
}

/** Level k's chunk, then step k of the refinement from P_{k-1}. */
bool
IncrementalDecoder::State::readLevel ()
{
  const std::size_t k = stepper.steps ();
  const std::string name = "level " + std::to_string (k + 1);
  ChunkAt chunk;
  if (readPart (detail::level_chunk_tag, name, chunk) != ReadStatus::Ok)
    return false;
  detail::LevelPayload parsed;
  std::string why;
  if (!detail::parseLevelPayload (bytes.data () + chunk.begin, chunk.size, parsed, why))
    return fail (name + ": " + why);
  coders->addLevel (parsed);
  if (why = detail::checkAnnouncedPoints (header, coders->levels, options); !why.empty ())
    return fail (why);
  if (!stepper.step (why))
    return fail (!coders->error.empty () ? coders->error : "refinement failed: " + why);
  if (why = coders->checkLevel (k); !why.empty ())
    return fail (why);
  coders->decoders[k].reset (); // it points into the bytes, which the next append may move
  LevelCodeStatistics level;
  level.rho = header.schedule[k].rho;
  level.h = header.schedule[k].h;
  level.symbols = parsed.symbols;
  level.points = parsed.points;
  level.bytes = chunk.bytes;
  statistics.levels.push_back (level);
  part = header.hasAttributes () ? Part::LevelAttributes : Part::Level;
  return levelReady ();
}

bool
IncrementalDecoder::State::readLevelAttributes ()
{
  ChunkAt chunk;
  if (readPart (detail::attribute_chunk_tag, "level " + std::to_string (stepper.steps ()) + " attributes", chunk) !=
      ReadStatus::Ok)
    return false;
  statistics.levels.back ().attribute_bytes = chunk.bytes;
  statistics.attribute_bytes += chunk.bytes;
  part = Part::Level;
  return true;
}

/** The level just decoded is ready: its statistics, then the callback. */
bool
IncrementalDecoder::State::levelReady ()
{
  ready = static_cast<int> (stepper.steps ()) + 1;
  current_valid = false;
  if (stepper.steps () == wanted)
    part = Part::Done;
  statistics.truncated = stepper.steps () < wanted;
  detail::finishRates (statistics);
  if (callback)
    callback (ready - 1);
  return part != Part::Done && part != Part::Failed;
}

/** The final width decodePointSet uses for the stream's first \a levels levels (0: no final
 * geometry; -1, \a why set, where it cannot be derived). */
double
IncrementalDecoder::State::finalWidthAt (std::size_t levels, std::string& why) const
{
  if (!options.final_geometry)
    return 0.0;
  const refine::RefinementSettings settings = detail::refinementSettingsOf (header, levels, options.threads);
  refine::RefinementRun run;
  const bool need_spacing = settings.schedule.empty () && settings.h0 == 0.0;
  if (!refine::makeRefinementSchedule (
        settings, base->size (), need_spacing ? mls::estimatePointSpacing (*base, options.threads) : 0.0, run, why))
    return -1.0;
  return run.final_width;
}

IncrementalDecoder::IncrementalDecoder (const DecoderOptions& options) : state_ (std::make_unique<State> (options))
{
  if (const std::string refused = checkIncrementalOptions (options); !refused.empty ())
    state_->fail (refused);
}

IncrementalDecoder::~IncrementalDecoder () = default;
IncrementalDecoder::IncrementalDecoder (IncrementalDecoder&&) noexcept = default;
IncrementalDecoder& IncrementalDecoder::operator= (IncrementalDecoder&&) noexcept = default;

void
IncrementalDecoder::setLevelCallback (LevelCallback callback)
{
  state_->callback = std::move (callback);
}

bool
IncrementalDecoder::append (const std::uint8_t* data, std::size_t size)
{
  State& s = *state_;
  if (s.part == Part::Failed)
    return false;
  if (data == nullptr && size > 0)
    return s.fail ("no data");
  s.received += size;
  if (s.part == Part::Done)
    return true;
  if (s.part == Part::Level || s.part == Part::LevelAttributes)
  { // the parts read are decoded: only the one waited for is kept (the level steps read their own chunk)
    s.bytes.erase (s.bytes.begin (), s.bytes.begin () + static_cast<std::ptrdiff_t> (s.position));
    s.discarded += s.position;
    s.position = 0;
  }
  s.bytes.insert (s.bytes.end (), data, data + size);
  while (s.advance ())
  {}
  return s.part != Part::Failed;
}

int
IncrementalDecoder::levelsReady () const
{
  return state_->part == Part::Failed ? 0 : state_->ready;
}

int
IncrementalDecoder::levelsWanted () const
{
  return state_->part == Part::Header || state_->part == Part::Failed ? -1 : static_cast<int> (state_->wanted);
}

bool
IncrementalDecoder::complete () const
{
  return state_->part == Part::Done;
}

bool
IncrementalDecoder::headerReady () const
{
  return state_->part != Part::Header && state_->part != Part::Failed;
}

const StreamHeader&
IncrementalDecoder::header () const
{
  return state_->header;
}

const refine::Hierarchy&
IncrementalDecoder::hierarchy ()
{
  State& s = *state_;
  if (s.ready == 0 || s.part == Part::Failed || s.current_valid)
    return s.current;
  std::string why;
  const auto steps = static_cast<std::size_t> (s.ready - 1);
  // After the stream's last level, the build's own end (its final width is the whole stream's): no copy.
  const bool last = s.part == Part::Done && steps == s.header.schedule.size ();
  const double width = last ? 0.0 : s.finalWidthAt (steps, why);
  if (width < 0.0 || !(last ? s.stepper.finish (s.current, why) : s.stepper.snapshot (width, s.current, why)))
  {
    s.fail ("refinement failed: " + why);
    return s.current;
  }
  if (s.header.localSchedule ())
    detail::moveBack (s.current, s.header.box_min);
  s.current_valid = true;
  return s.current;
}

std::size_t
IncrementalDecoder::bytesReceived () const
{
  return state_->received;
}

std::size_t
IncrementalDecoder::bytesRead () const
{
  return state_->discarded + state_->position;
}

const CodecStatistics&
IncrementalDecoder::statistics () const
{
  return state_->statistics;
}

const std::string&
IncrementalDecoder::error () const
{
  return state_->error;
}

const std::string&
IncrementalDecoder::skipped () const
{
  return state_->skipped;
}

} // namespace codec
} // namespace pcl_ppss
