// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file container_index_read.cpp
 * \brief A tiled container's index (version 1), directory and entries (versions 2 and 3) read, every
 * CRC checked and every count bounded before it allocates (docs/FORMAT.md, "Tiled container").
 */
#include <pcl_ppss/codec/detail/byte_io.h>
#include <pcl_ppss/codec/detail/container_index.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace pcl_ppss {
namespace codec {

using detail::entryBytes;

namespace {

/** Bytes of a version-1 entry before its levels; of a version-2 directory without its tables and
 * tiles (its CRC included). */
constexpr std::size_t v1_entry_bytes = 4 * 8 + 2 * 8 + 4 * 8 + 1;
constexpr std::size_t directory_bytes = 4 + 4 + 1 + 4;
/** Version 3: the fewest bytes of a tile in the directory (five one-byte varints), of an entry without
 * its levels (z range, five one-byte varints, CRC) and of one of its levels (two varints, binary32). */
constexpr std::size_t compact_tile_bytes = 5;
constexpr std::size_t compact_entry_bytes = 2 * 4 + 5 + 4;
constexpr std::size_t compact_level_bytes = 2 + 4;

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
