// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file container_index_write.cpp
 * \brief A tiled container's directory and entries written (detail::writeIndex; docs/FORMAT.md,
 * "Tiled container"): version 2 at fixed widths, version 3 (compact) as varints and binary32.
 */
#include <pcl_ppss/codec/detail/byte_io.h>
#include <pcl_ppss/codec/detail/container_index.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace pcl_ppss {
namespace codec {

using detail::entryBytes;

namespace {

/** The sorted distinct coordinates on \a axis (0: x, 1: y) of the boxes of \a tiles. */
std::vector<double>
boxCoordinates (const std::vector<EncodedTile>& tiles, int axis)
{
  std::vector<double> values;
  for (const auto& tile : tiles)
  {
    values.push_back (tile.entry.box.min[axis]);
    values.push_back (tile.entry.box.max[axis]);
  }
  std::sort (values.begin (), values.end ());
  values.erase (std::unique (values.begin (), values.end ()), values.end ());
  return values;
}

/** The numbers of \a box's corners (min x, min y, max x, max y) in the tables \a xs and \a ys. */
std::array<std::uint32_t, 4>
cornerNumbers (const TileBox& box, const std::vector<double>& xs, const std::vector<double>& ys)
{
  const auto number = [] (const std::vector<double>& table, double v) {
    return static_cast<std::uint32_t> (std::lower_bound (table.begin (), table.end (), v) - table.begin ());
  };
  return {number (xs, box.min.x ()), number (ys, box.min.y ()), number (xs, box.max.x ()), number (ys, box.max.y ())};
}

/** Version 2: the directory of \a tiles (FORMAT.md): the boxes' x and y tables, every box as numbers
 * into them with its level count, and its CRC. */
std::vector<std::uint8_t>
writeDirectory (const std::vector<EncodedTile>& tiles)
{
  const std::vector<double> xs = boxCoordinates (tiles, 0), ys = boxCoordinates (tiles, 1);
  const bool narrow = std::max (xs.size (), ys.size ()) <= 0x10000u;
  std::vector<std::uint8_t> out;
  detail::ByteWriter w (out);
  w.u32 (static_cast<std::uint32_t> (xs.size ()));
  w.u32 (static_cast<std::uint32_t> (ys.size ()));
  w.u8 (narrow ? 2 : 4);
  for (const auto* table : {&xs, &ys})
    for (const double v : *table)
      w.f64 (v);
  for (const auto& tile : tiles)
  {
    for (const std::uint32_t i : cornerNumbers (tile.entry.box, xs, ys))
      narrow ? w.u16 (static_cast<std::uint16_t> (i)) : w.u32 (i);
    w.u8 (static_cast<std::uint8_t> (tile.entry.levels.size ()));
  }
  w.u32 (detail::crc32 (out.data (), out.size ()));
  return out;
}

/** Version 2: tile \a tile's entry, its stream at \a offset, with its CRC, appended to \a out. */
void
writeEntry (const EncodedTile& tile, std::uint64_t offset, std::vector<std::uint8_t>& out)
{
  const std::size_t start = out.size ();
  detail::ByteWriter w (out);
  const TileEntry& e = tile.entry;
  w.f64 (e.z_min);
  w.f64 (e.z_max);
  w.u64 (e.input_points);
  w.u64 (e.halo_points);
  w.u64 (offset);
  w.u64 (tile.stream.size ());
  for (const auto& l : e.levels)
  {
    w.u64 (l.prefix_bytes);
    w.u64 (l.points);
    w.f64 (l.spacing);
  }
  w.u32 (detail::crc32 (out.data () + start, out.size () - start));
}

/** Version 2: the directory and the entries of \a tiles. */
std::vector<std::uint8_t>
writeIndexV2 (const std::vector<EncodedTile>& tiles, std::uint64_t& directory_size)
{
  std::vector<std::uint8_t> index = writeDirectory (tiles);
  directory_size = index.size ();
  std::uint64_t offset = container_header_bytes + index.size ();
  for (const auto& tile : tiles)
    offset += entryBytes (tile.entry.levels.size ());
  for (const auto& tile : tiles)
  {
    writeEntry (tile, offset, index);
    offset += tile.stream.size ();
  }
  return index;
}

/** The largest binary32 at most \a v (a z range read back as binary32 still holds its points). */
float
floatAtMost (double v)
{
  const float f = static_cast<float> (v);
  return static_cast<double> (f) > v ? std::nextafter (f, -std::numeric_limits<float>::infinity ()) : f;
}

/** The smallest binary32 at least \a v. */
float
floatAtLeast (double v)
{
  const float f = static_cast<float> (v);
  return static_cast<double> (f) < v ? std::nextafter (f, std::numeric_limits<float>::infinity ()) : f;
}

/** Version 3: tile \a tile's entry, its stream \a stream_offset bytes after the last entry's end, with
 * its CRC. Throws std::invalid_argument when its levels' prefixes or point counts decrease, or a
 * prefix is longer than the stream. */
std::vector<std::uint8_t>
compactEntry (const EncodedTile& tile, std::uint64_t stream_offset)
{
  std::vector<std::uint8_t> out;
  detail::ByteWriter w (out);
  const TileEntry& e = tile.entry;
  w.f32 (floatAtMost (e.z_min));
  w.f32 (floatAtLeast (e.z_max));
  w.varint (e.input_points);
  w.varint (e.halo_points);
  w.varint (stream_offset);
  w.varint (e.levels.size ());
  std::uint64_t prefix = 0, points = 0;
  for (const auto& l : e.levels)
  {
    if (l.prefix_bytes < prefix || l.points < points || l.prefix_bytes > tile.stream.size ())
      throw std::invalid_argument ("a tile's level table must grow level by level within its stream");
    w.varint (l.prefix_bytes - prefix); // the bytes of level k's chunks
    w.varint (l.points - points);       // the own points level k adds
    w.f32 (static_cast<float> (l.spacing));
    prefix = l.prefix_bytes;
    points = l.points;
  }
  w.varint (tile.stream.size () - prefix);
  w.u32 (detail::crc32 (out.data (), out.size ()));
  return out;
}

/** Version 3: the directory of \a tiles whose entries are \a entries: the coordinate tables, then per
 * tile its box's lower corner, its extent in table steps and its entry's bytes, as varints; its CRC. */
std::vector<std::uint8_t>
writeCompactDirectory (const std::vector<EncodedTile>& tiles, const std::vector<std::vector<std::uint8_t>>& entries)
{
  const std::vector<double> xs = boxCoordinates (tiles, 0), ys = boxCoordinates (tiles, 1);
  std::vector<std::uint8_t> out;
  detail::ByteWriter w (out);
  w.varint (xs.size ());
  w.varint (ys.size ());
  for (const auto* table : {&xs, &ys})
    for (const double v : *table)
      w.f64 (v);
  for (std::size_t t = 0; t < tiles.size (); ++t)
  {
    const auto c = cornerNumbers (tiles[t].entry.box, xs, ys);
    for (const std::uint32_t v : {c[0], c[1], c[2] - c[0], c[3] - c[1]})
      w.varint (v);
    w.varint (entries[t].size ());
  }
  w.u32 (detail::crc32 (out.data (), out.size ()));
  return out;
}

/** Version 3: the directory and the entries of \a tiles. */
std::vector<std::uint8_t>
writeCompactIndex (const std::vector<EncodedTile>& tiles, std::uint64_t& directory_size)
{
  std::vector<std::vector<std::uint8_t>> entries;
  std::uint64_t stream_offset = 0;
  for (const auto& tile : tiles)
  {
    entries.push_back (compactEntry (tile, stream_offset));
    stream_offset += tile.stream.size ();
  }
  std::vector<std::uint8_t> index = writeCompactDirectory (tiles, entries);
  directory_size = index.size ();
  for (const auto& entry : entries)
    index.insert (index.end (), entry.begin (), entry.end ());
  return index;
}

} // namespace

namespace detail {

std::vector<std::uint8_t>
writeIndex (const std::vector<EncodedTile>& tiles, std::uint16_t version, std::uint64_t& directory_size)
{
  if (version == 2)
    return writeIndexV2 (tiles, directory_size);
  if (version == 3)
    return writeCompactIndex (tiles, directory_size);
  throw std::invalid_argument ("a container of version " + std::to_string (version) +
                               " cannot be written (versions 2 and 3 can)");
}

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
