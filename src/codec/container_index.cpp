// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/detail/byte_io.h>
#include <pcl_ppss/codec/detail/container_index.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace pcl_ppss {
namespace codec {

namespace {

/** Bytes of a version-1 entry before its levels; of a version-2 entry without its levels (its CRC
 * included); of each level; of a version-2 directory without its tables and tiles (its CRC included). */
constexpr std::size_t v1_entry_bytes = 4 * 8 + 2 * 8 + 4 * 8 + 1;
constexpr std::size_t entry_bytes = 2 * 8 + 4 * 8 + 4;
constexpr std::size_t level_entry_bytes = 3 * 8;
constexpr std::size_t directory_bytes = 4 + 4 + 1 + 4;
/** Version 3: the fewest bytes of a tile in the directory (five one-byte varints), of an entry without
 * its levels (z range, five one-byte varints, CRC) and of one of its levels (two varints, binary32). */
constexpr std::size_t compact_tile_bytes = 5;
constexpr std::size_t compact_entry_bytes = 2 * 4 + 5 + 4;
constexpr std::size_t compact_level_bytes = 2 + 4;

/** Bytes of a version-2 entry of \a levels levels. */
std::uint64_t
entryBytes (std::size_t levels)
{
  return entry_bytes + level_entry_bytes * levels;
}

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

namespace {

/** An entry's fields after its box (version 1) or its whole entry but the CRC (version 2): z range,
 * point counts, byte range, and its levels (their count read first in version 1 only). */
bool
readEntryBody (detail::ByteReader& r, bool level_count, TileEntry& e)
{
  r.f64 (e.z_min);
  r.f64 (e.z_max);
  r.u64 (e.input_points);
  r.u64 (e.halo_points);
  r.u64 (e.offset);
  r.u64 (e.size);
  if (level_count)
  {
    std::uint8_t levels = 0;
    r.u8 (levels);
    e.levels.resize (levels);
  }
  for (auto& l : e.levels)
  {
    r.u64 (l.prefix_bytes);
    r.u64 (l.points);
    r.f64 (l.spacing);
  }
  return !r.failed ();
}

/** Whether \a e's stream and its prefixes lie within a container of \a container_size bytes. */
bool
fitsContainer (const TileEntry& e, std::size_t container_size, std::string& error)
{
  const bool fits =
    e.offset <= container_size && e.size <= container_size - e.offset &&
    std::all_of (e.levels.begin (), e.levels.end (), [&] (const TileLevel& l) { return l.prefix_bytes <= e.size; });
  if (!fits)
    error = "the container's index names bytes beyond its end";
  return fits;
}

/** Whether the last 4 of \a size bytes at \a data are the CRC-32 of the bytes before them. */
bool
crcMatches (const std::uint8_t* data, std::size_t size)
{
  std::uint32_t crc = 0;
  detail::ByteReader tail (data + size - 4, 4);
  tail.u32 (crc);
  return crc == detail::crc32 (data, size - 4);
}

} // namespace

bool
readContainerIndex (const std::uint8_t* data, std::size_t size, std::size_t container_size, ContainerIndex& index,
                    std::string& error)
{
  if (index.version != 1)
  {
    error = "a version-" + std::to_string (index.version) + " container has a directory, not a version-1 index";
    return false;
  }
  if (size < 4 || size != index.index_bytes)
  {
    error = "truncated container: the file ends inside its index";
    return false;
  }
  if (!crcMatches (data, size))
  {
    error = "the container's index is corrupt (CRC-32 mismatch)";
    return false;
  }
  // Every entry has at least v1_entry_bytes: a forged tile count cannot allocate beyond the index read.
  if (static_cast<std::uint64_t> (index.tile_count) * v1_entry_bytes > size - 4)
  {
    error = "the container's index is shorter than its tiles";
    return false;
  }
  index.tiles.assign (index.tile_count, TileEntry ());
  detail::ByteReader r (data, size - 4);
  for (std::uint32_t t = 0; t < index.tile_count; ++t)
  {
    TileEntry& e = index.tiles[t];
    double box[4] = {0.0, 0.0, 0.0, 0.0};
    for (double& v : box)
      r.f64 (v);
    e.box.min = Eigen::Vector2d (box[0], box[1]);
    e.box.max = Eigen::Vector2d (box[2], box[3]);
    if (!readEntryBody (r, true, e))
    {
      error = "the container's index is shorter than its tiles";
      return false;
    }
    if (!fitsContainer (e, container_size, error) ||
        !detail::checkTileEntry (index, t, container_header_bytes + size, error))
      return false;
    e.loaded = true;
  }
  return detail::checkTileBoxes (index, error);
}

namespace {

/** The directory's coordinate tables (ascending, finite), after its counts and width. */
bool
readCoordinateTables (detail::ByteReader& r, std::uint32_t xs, std::uint32_t ys, std::vector<double> tables[2])
{
  tables[0].resize (xs);
  tables[1].resize (ys);
  for (int a = 0; a < 2; ++a)
    for (std::size_t i = 0; i < tables[a].size (); ++i)
      if (!r.f64 (tables[a][i]) || !std::isfinite (tables[a][i]) || (i > 0 && !(tables[a][i] > tables[a][i - 1])))
        return false;
  return true;
}

/** One tile's box and level count of the directory; false when an index lies outside its table or
 * the box is inverted. */
bool
readDirectoryTile (detail::ByteReader& r, std::uint8_t width, const std::vector<double> tables[2], TileEntry& e)
{
  std::uint32_t corner[4] = {0, 0, 0, 0};
  for (std::uint32_t& c : corner)
    if (width == 2)
    {
      std::uint16_t narrow = 0;
      r.u16 (narrow);
      c = narrow;
    }
    else
      r.u32 (c);
  std::uint8_t levels = 0;
  r.u8 (levels);
  for (int k = 0; k < 4; ++k)
    if (corner[k] >= tables[k % 2].size ())
      return false;
  if (r.failed () || corner[0] > corner[2] || corner[1] > corner[3])
    return false;
  e.box.min = Eigen::Vector2d (tables[0][corner[0]], tables[1][corner[1]]);
  e.box.max = Eigen::Vector2d (tables[0][corner[2]], tables[1][corner[3]]);
  e.levels.resize (levels);
  return true;
}

} // namespace

namespace {

/** Version 2: the directory's tiles, its CRC checked. */
bool
readDirectoryV2 (const std::uint8_t* data, std::size_t size, std::size_t container_size, ContainerIndex& index,
                 std::string& error)
{
  detail::ByteReader r (data, size - 4);
  std::uint32_t xs = 0, ys = 0;
  std::uint8_t width = 0;
  r.u32 (xs);
  r.u32 (ys);
  r.u8 (width);
  // Its size follows from its counts: a forged count cannot allocate beyond the directory read.
  const std::uint64_t expected =
    directory_bytes + 8 * (std::uint64_t (xs) + ys) + std::uint64_t (index.tile_count) * (4 * width + 1);
  std::vector<double> tables[2];
  if ((width != 2 && width != 4) || expected != size || !readCoordinateTables (r, xs, ys, tables))
  {
    error = "the container's directory does not match its tile count";
    return false;
  }
  index.tiles.assign (index.tile_count, TileEntry ());
  index.entry_offsets.assign (index.tile_count + std::size_t (1), container_header_bytes + size);
  for (std::uint32_t t = 0; t < index.tile_count; ++t)
  {
    if (!readDirectoryTile (r, width, tables, index.tiles[t]))
    {
      error = "the container's directory names a box outside its tables";
      return false;
    }
    index.entry_offsets[t + 1] = index.entry_offsets[t] + entryBytes (index.tiles[t].levels.size ());
  }
  if (index.entry_offsets.back () > container_size)
  {
    error = "the container's directory names bytes beyond its end";
    return false;
  }
  return true;
}

/** Version 3: one tile's box and its entry's bytes of the directory; false when a number lies outside
 * its table or the entry is shorter than any entry. */
bool
readCompactDirectoryTile (detail::ByteReader& r, const std::vector<double> tables[2], TileEntry& e,
                          std::uint64_t& entry_size)
{
  std::uint64_t v[4] = {0, 0, 0, 0};
  for (std::uint64_t& c : v)
    r.varint (c);
  r.varint (entry_size);
  if (r.failed () || v[0] >= tables[0].size () || v[1] >= tables[1].size () || v[2] >= tables[0].size () - v[0] ||
      v[3] >= tables[1].size () - v[1] || entry_size < compact_entry_bytes)
    return false;
  e.box.min = Eigen::Vector2d (tables[0][v[0]], tables[1][v[1]]);
  e.box.max = Eigen::Vector2d (tables[0][v[0] + v[2]], tables[1][v[1] + v[3]]);
  return true;
}

/** Version 3: the directory's tiles, its CRC checked. */
bool
readCompactDirectory (const std::uint8_t* data, std::size_t size, std::size_t container_size, ContainerIndex& index,
                      std::string& error)
{
  detail::ByteReader r (data, size - 4);
  std::uint64_t xs = 0, ys = 0;
  r.varint (xs);
  r.varint (ys);
  // Every coordinate takes 8 bytes and every tile at least 5: forged counts cannot allocate beyond
  // the directory read.
  std::vector<double> tables[2];
  if (r.failed () || xs > size / 8 || ys > size / 8 ||
      8 * (xs + ys) + compact_tile_bytes * std::uint64_t (index.tile_count) > r.remaining () ||
      !readCoordinateTables (r, static_cast<std::uint32_t> (xs), static_cast<std::uint32_t> (ys), tables))
  {
    error = "the container's directory does not match its tile count";
    return false;
  }
  index.tiles.assign (index.tile_count, TileEntry ());
  index.entry_offsets.assign (index.tile_count + std::size_t (1), container_header_bytes + size);
  for (std::uint32_t t = 0; t < index.tile_count; ++t)
  {
    std::uint64_t entry_size = 0;
    if (!readCompactDirectoryTile (r, tables, index.tiles[t], entry_size) || entry_size > container_size)
    {
      error = "the container's directory names a box outside its tables";
      return false;
    }
    index.entry_offsets[t + 1] = index.entry_offsets[t] + entry_size;
  }
  if (r.remaining () != 0)
  {
    error = "the container's directory does not match its tile count";
    return false;
  }
  if (index.entry_offsets.back () > container_size)
  {
    error = "the container's directory names bytes beyond its end";
    return false;
  }
  return true;
}

/** Version 3: an entry's fields but its CRC, its stream's offset counted from \a streams_begin; false
 * when it is cut short, has bytes left over, or a sum overflows. */
bool
readCompactEntryBody (detail::ByteReader& r, std::uint64_t streams_begin, TileEntry& e)
{
  constexpr std::uint64_t most = std::numeric_limits<std::uint64_t>::max ();
  float z[2] = {0.0f, 0.0f};
  std::uint64_t offset = 0, levels = 0, prefix = 0, points = 0, trailing = 0;
  r.f32 (z[0]);
  r.f32 (z[1]);
  r.varint (e.input_points);
  r.varint (e.halo_points);
  r.varint (offset);
  if (!r.varint (levels) || levels > r.remaining () / compact_level_bytes)
    return false;
  e.z_min = z[0];
  e.z_max = z[1];
  e.levels.resize (levels);
  for (auto& l : e.levels)
  {
    std::uint64_t level_bytes = 0, level_points = 0;
    float spacing = 0.0f;
    if (!r.varint (level_bytes) || !r.varint (level_points) || !r.f32 (spacing) || level_bytes > most - prefix ||
        level_points > most - points)
      return false;
    l.prefix_bytes = prefix += level_bytes;
    l.points = points += level_points;
    l.spacing = spacing;
  }
  if (!r.varint (trailing) || trailing > most - prefix || offset > most - streams_begin)
    return false;
  e.size = prefix + trailing;
  e.offset = streams_begin + offset;
  return r.remaining () == 0;
}

} // namespace

bool
readContainerDirectory (const std::uint8_t* data, std::size_t size, std::size_t container_size, ContainerIndex& index,
                        std::string& error)
{
  if (size < (index.version >= 3 ? 2 + 4 : directory_bytes) || size != index.index_bytes)
  {
    error = "truncated container: the file ends inside its directory";
    return false;
  }
  if (!crcMatches (data, size))
  {
    error = "the container's directory is corrupt (CRC-32 mismatch)";
    return false;
  }
  const bool read = index.version >= 3 ? readCompactDirectory (data, size, container_size, index, error)
                                       : readDirectoryV2 (data, size, container_size, index, error);
  return read && detail::checkTileBoxes (index, error);
}

bool
readTileEntry (const std::uint8_t* data, std::size_t size, std::size_t container_size, std::uint32_t t,
               ContainerIndex& index, std::string& error)
{
  if (t >= index.tiles.size () || index.entry_offsets.size () != index.tiles.size () + 1)
  {
    error = "tile " + std::to_string (t) + " is not in the container's directory";
    return false;
  }
  if (size != index.entry_offsets[t + 1] - index.entry_offsets[t])
  {
    error = "truncated container: the file ends inside the entry of tile " + std::to_string (t);
    return false;
  }
  if (!crcMatches (data, size))
  {
    error = "the entry of tile " + std::to_string (t) + " is corrupt (CRC-32 mismatch)";
    return false;
  }
  TileEntry& e = index.tiles[t];
  detail::ByteReader r (data, size - 4);
  const bool read =
    index.version >= 3 ? readCompactEntryBody (r, index.entry_offsets.back (), e) : readEntryBody (r, false, e);
  if (!read)
  {
    error = "the entry of tile " + std::to_string (t) + " is cut short";
    return false;
  }
  if (!fitsContainer (e, container_size, error) ||
      !detail::checkTileEntry (index, t, index.entry_offsets.back (), error))
    return false;
  e.loaded = true;
  return true;
}

} // namespace codec
} // namespace pcl_ppss
