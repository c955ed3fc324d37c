// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file stream_format_write.cpp
 * \brief A stream's header (versions 1-5 at fixed widths, version 6 and later compact) and its chunks
 * written, each with its CRC-32 (writeHeader, writeChunk; docs/FORMAT.md).
 */
#include <pcl_ppss/codec/detail/byte_io.h>
#include <pcl_ppss/codec/detail/stream_format.h>
#include <pcl_ppss/refine/level_schedule.h>

#include <vector>

namespace pcl_ppss {
namespace codec {
namespace detail {

namespace {

/** Whether \a schedule is refine::halvingSchedule of its first level, bit for bit. */
bool
isHalving (const std::vector<refine::LevelParameters>& schedule)
{
  if (schedule.empty ())
    return false;
  const auto halving = refine::halvingSchedule (static_cast<int> (schedule.size ()), schedule[0].rho, schedule[0].h);
  for (std::size_t k = 0; k < schedule.size (); ++k)
    if (halving[k].rho != schedule[k].rho || halving[k].h != schedule[k].h)
      return false;
  return true;
}

/** The fields of a version 1-5 header, each at its fixed width. */
void
writeFixedHeaderFields (const StreamHeader& header, ByteWriter& w)
{
  w.u64 (header.input_points);
  for (int k = 0; k < 3; ++k)
    w.f64 (header.box_min[k]);
  for (int k = 0; k < 3; ++k)
    w.f64 (header.box_max[k]);
  w.f64 (header.error_bound);
  w.f64 (header.displacement_step);
  w.f64 (header.grid_step);
  w.u8 (header.grid_depth);
  w.u8 (header.polynomial_order);
  w.u8 (header.max_rounds);
  w.u8 (static_cast<std::uint8_t> (header.context_mode));
  w.f64 (header.cutoff);
  w.f64 (header.final_h);
  w.u32 (header.base_points);
  w.u8 (static_cast<std::uint8_t> (header.schedule.size ()));
  for (const auto& level : header.schedule)
  {
    w.f64 (level.rho);
    w.f64 (level.h);
  }
  if (header.hasAttributeFields ())
  {
    w.u8 (header.luma_error);
    w.u8 (header.chroma_error);
    w.f64 (header.intensity_error);
  }
}

/** The fields of a version-6 header: a layout byte, the counts as varints, no cutoff (the compact
 * kernel has none), the final width only when it is not 0, the first level only of a halving
 * schedule, and the attribute bounds only with an attribute. */
void
writeCompactHeaderFields (const StreamHeader& header, ByteWriter& w)
{
  const bool halving = isHalving (header.schedule);
  w.u8 (static_cast<std::uint8_t> ((header.final_h != 0.0 ? final_width_field : 0) |
                                   (halving ? halving_schedule_field : 0)));
  w.varint (header.input_points);
  for (const auto* corner : {&header.box_min, &header.box_max})
    for (int k = 0; k < 3; ++k)
      w.f64 ((*corner)[k]);
  for (const double v : {header.error_bound, header.displacement_step, header.grid_step})
    w.f64 (v);
  for (const std::uint8_t v :
       {header.grid_depth, header.polynomial_order, header.max_rounds, static_cast<std::uint8_t> (header.context_mode)})
    w.u8 (v);
  if (header.final_h != 0.0)
    w.f64 (header.final_h);
  w.varint (header.base_points);
  w.u8 (static_cast<std::uint8_t> (header.schedule.size ()));
  for (std::size_t k = 0; k < (halving ? std::size_t (1) : header.schedule.size ()); ++k)
  {
    w.f64 (header.schedule[k].rho);
    w.f64 (header.schedule[k].h);
  }
  if (header.attributeFlags () != 0)
  {
    w.u8 (header.luma_error);
    w.u8 (header.chroma_error);
    w.f64 (header.intensity_error);
  }
}

} // namespace

void
writeHeader (const StreamHeader& header, std::vector<std::uint8_t>& out)
{
  const std::size_t start = out.size ();
  ByteWriter w (out);
  w.bytes (stream_magic, 4);
  w.u16 (header.version);
  w.u16 (header.flags);
  const std::size_t size_field = out.size ();
  w.u32 (0); // header size, filled below
  if (header.compactHeader ())
    writeCompactHeaderFields (header, w);
  else
    writeFixedHeaderFields (header, w);
  if (header.hasRefineRegion ())
  {
    for (const double v : {header.region.min.x (), header.region.min.y (), header.region.max.x (),
                           header.region.max.y (), header.region.margin})
      w.f64 (v);
  }
  const auto size = static_cast<std::uint32_t> (out.size () - start + 4);
  for (int k = 0; k < 4; ++k)
    out[size_field + k] = static_cast<std::uint8_t> (size >> (8 * k));
  w.u32 (crc32 (out.data () + start, out.size () - start));
}

void
writeChunk (std::uint8_t tag, const std::vector<std::uint8_t>& payload, std::vector<std::uint8_t>& out)
{
  ByteWriter w (out);
  w.u8 (tag);
  w.u32 (static_cast<std::uint32_t> (payload.size ()));
  w.u32 (crc32 (payload.data (), payload.size ()));
  w.bytes (payload.data (), payload.size ());
}

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
