// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/detail/byte_io.h>
#include <pcl_ppss/codec/tile_container.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

namespace pcl_ppss {
namespace codec {

namespace {

constexpr char container_signature[4] = {'P', 'P', 'S', 'T'};
/** Bytes of a version-1 entry before its levels; of a version-2 entry without its levels (its CRC
 * included); of each level; of a version-2 directory without its tables and tiles (its CRC included). */
constexpr std::size_t v1_entry_bytes = 4 * 8 + 2 * 8 + 4 * 8 + 1;
constexpr std::size_t entry_bytes = 2 * 8 + 4 * 8 + 4;
constexpr std::size_t level_entry_bytes = 3 * 8;
constexpr std::size_t directory_bytes = 4 + 4 + 1 + 4;

/** Bytes of a version-2 entry of \a levels levels. */
std::uint64_t
entryBytes (std::size_t levels)
{
  return entry_bytes + level_entry_bytes * levels;
}

/** The 3D box diagonal of \a cloud. */
double
diagonalOf (const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  Eigen::Vector3d lo = Eigen::Vector3d::Constant (std::numeric_limits<double>::max ());
  Eigen::Vector3d hi = -lo;
  for (const auto& p : cloud)
  {
    lo = lo.cwiseMin (p.getVector3fMap ().cast<double> ());
    hi = hi.cwiseMax (p.getVector3fMap ().cast<double> ());
  }
  return (hi - lo).norm ();
}

/** The level table of an encoded tile: prefix bytes, own points and spacing of every level. */
std::vector<TileLevel>
levelTable (const TilePlan& plan, std::uint32_t t, const refine::Hierarchy& reconstruction, const CodecStatistics& s)
{
  std::vector<TileLevel> levels (s.levels.size () + 1);
  levels[0].prefix_bytes = s.header_bytes + s.base_bytes + s.spacing_bytes + s.base_attribute_bytes;
  for (std::size_t k = 1; k < levels.size (); ++k)
    levels[k].prefix_bytes = levels[k - 1].prefix_bytes + s.levels[k - 1].bytes + s.levels[k - 1].attribute_bytes;
  const auto owned = ownedPoints (plan, t, reconstruction, reconstruction.points.size ());
  for (std::size_t k = 0; k < levels.size (); ++k)
  {
    const std::size_t end = reconstruction.prefixSize (static_cast<int> (k));
    levels[k].points =
      static_cast<std::uint64_t> (std::lower_bound (owned.begin (), owned.end (), end) - owned.begin ());
    levels[k].spacing = s.levels.empty () ? 0.0 : k == 0 ? 1.6 * s.levels[0].rho : 0.8 * s.levels[k - 1].rho;
  }
  return levels;
}

} // namespace

void
CloudExtent::add (const pcl::PointCloud<pcl::PointXYZ>& chunk)
{
  for (const auto& p : chunk)
    if (std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z))
    {
      min = min.cwiseMin (p.getVector3fMap ());
      max = max.cwiseMax (p.getVector3fMap ());
    }
  points += chunk.size ();
}

void
setExtent (ContainerIndex& header, const Eigen::Vector3d& box_min, const Eigen::Vector3d& box_max,
           std::uint64_t input_points)
{
  header.box_min = box_min;
  header.box_max = box_max;
  header.diagonal = (box_max - box_min).norm ();
  header.input_points = input_points;
}

void
setExtent (ContainerIndex& header, const CloudExtent& extent)
{
  if ((extent.min.array () > extent.max.array ()).any ())
    setExtent (header, Eigen::Vector3d::Zero (), Eigen::Vector3d::Zero (), extent.points);
  else
    setExtent (header, extent.min.cast<double> (), extent.max.cast<double> (), extent.points);
}

TilePlan
ContainerIndex::plan () const
{
  TilePlan p;
  p.halo = halo;
  for (const auto& tile : tiles)
    p.boxes.push_back (tile.box);
  linkNeighbours (p);
  return p;
}

std::vector<std::uint32_t>
ownedPoints (const TilePlan& plan, std::uint32_t t, const refine::Hierarchy& hierarchy, std::size_t count)
{
  std::vector<std::uint32_t> owned;
  const std::size_t n = std::min (count, hierarchy.points.size ());
  for (std::size_t i = 0; i < n; ++i)
  {
    const auto& p = hierarchy.points[i];
    if (plan.boxes[t].distance (p.x, p.y) <= plan.halo && ownerOf (plan, t, p.x, p.y) == t)
      owned.push_back (static_cast<std::uint32_t> (i));
  }
  return owned;
}

bool
encodeTile (const pcl::PointCloud<pcl::PointXYZ>& cloud, const TilePlan& plan, std::uint32_t t,
            const std::vector<std::uint32_t>& own, const std::vector<std::uint32_t>& halo, double diagonal,
            const EncoderOptions& options, EncodedTile& tile, std::string& error)
{
  auto points = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  points->reserve (own.size () + halo.size ());
  tile.entry = TileEntry ();
  tile.entry.box = plan.boxes[t];
  tile.entry.z_min = std::numeric_limits<double>::max ();
  tile.entry.z_max = std::numeric_limits<double>::lowest ();
  for (const std::uint32_t i : own)
  {
    points->push_back (cloud[i]);
    tile.entry.z_min = std::min (tile.entry.z_min, double (cloud[i].z));
    tile.entry.z_max = std::max (tile.entry.z_max, double (cloud[i].z));
  }
  for (const std::uint32_t i : halo)
    points->push_back (cloud[i]);
  tile.entry.input_points = own.size ();
  tile.entry.halo_points = halo.size ();
  // One absolute bound for every tile: e relative to the whole cloud's diagonal.
  EncoderOptions o = options;
  o.refine_region = RefineRegion{plan.boxes[t].min, plan.boxes[t].max, region_margin_over_rho};
  const double scale = diagonal / std::max (diagonalOf (*points), 1e-300);
  o.error_bound = std::min (0.5, options.error_bound * scale);
  o.base_error_bound = std::min (0.5, options.base_error_bound * scale);
  refine::Hierarchy reconstruction;
  CodecStatistics statistics;
  if (!encodePointSet (points, o, tile.stream, reconstruction, statistics, error))
  {
    error = "tile " + std::to_string (t) + ": " + error;
    return false;
  }
  tile.entry.size = tile.stream.size ();
  tile.entry.levels = levelTable (plan, t, reconstruction, statistics);
  return true;
}

bool
encodeTile (const pcl::PointCloud<pcl::PointXYZ>& points, std::size_t own_count, const TilePlan& plan, std::uint32_t t,
            double diagonal, const EncoderOptions& options, EncodedTile& tile, std::string& error)
{
  std::vector<std::uint32_t> own (std::min (own_count, points.size ())), halo (points.size () - own.size ());
  std::iota (own.begin (), own.end (), 0u);
  std::iota (halo.begin (), halo.end (), static_cast<std::uint32_t> (own.size ()));
  return encodeTile (points, plan, t, own, halo, diagonal, options, tile, error);
}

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

/** The directory of \a tiles (FORMAT.md): the boxes' x and y tables, every box as indices into
 * them with its level count, and its CRC. */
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
    const TileBox& b = tile.entry.box;
    const std::pair<double, const std::vector<double>*> corners[] = {
      {b.min.x (), &xs}, {b.min.y (), &ys}, {b.max.x (), &xs}, {b.max.y (), &ys}};
    for (const auto& [v, table] : corners)
    {
      const auto i =
        static_cast<std::uint32_t> (std::lower_bound (table->begin (), table->end (), v) - table->begin ());
      narrow ? w.u16 (static_cast<std::uint16_t> (i)) : w.u32 (i);
    }
    w.u8 (static_cast<std::uint8_t> (tile.entry.levels.size ()));
  }
  w.u32 (detail::crc32 (out.data (), out.size ()));
  return out;
}

/** Tile \a tile's version-2 entry, its stream at \a offset, with its CRC, appended to \a out. */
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

/** The directory and the entries of \a tiles, their streams starting right after them. */
std::vector<std::uint8_t>
writeIndex (const std::vector<EncodedTile>& tiles, std::uint64_t& directory_size)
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

} // namespace

std::vector<std::uint8_t>
writeContainer (const ContainerIndex& header, const std::vector<EncodedTile>& tiles)
{
  std::uint64_t directory_size = 0;
  const std::vector<std::uint8_t> index = writeIndex (tiles, directory_size);
  std::vector<std::uint8_t> out;
  out.reserve (container_header_bytes + index.size ());
  detail::ByteWriter h (out);
  for (const char c : container_signature)
    h.u8 (static_cast<std::uint8_t> (c));
  h.u16 (container_version);
  h.u16 (0);
  h.u32 (static_cast<std::uint32_t> (tiles.size ()));
  h.u64 (directory_size);
  h.u64 (header.input_points);
  for (const double v : {header.error_bound, header.diagonal, header.halo})
    h.f64 (v);
  for (int a = 0; a < 3; ++a)
    h.f64 (header.box_min[a]);
  for (int a = 0; a < 3; ++a)
    h.f64 (header.box_max[a]);
  h.u32 (detail::crc32 (out.data (), out.size ()));
  out.insert (out.end (), index.begin (), index.end ());
  for (const auto& tile : tiles)
    out.insert (out.end (), tile.stream.begin (), tile.stream.end ());
  return out;
}

bool
readContainerHeader (const std::uint8_t* data, std::size_t size, ContainerIndex& index, std::string& error)
{
  index = ContainerIndex ();
  if (size < container_header_bytes)
  {
    error = "truncated container: the file ends inside its header";
    return false;
  }
  if (std::memcmp (data, container_signature, 4) != 0)
  {
    error = "not a ppss container (no 'PPST' signature)";
    return false;
  }
  detail::ByteReader r (data + 4, container_header_bytes - 4);
  std::uint16_t flags = 0;
  std::uint32_t tiles = 0, crc = 0;
  r.u16 (index.version);
  r.u16 (flags);
  r.u32 (tiles);
  r.u64 (index.index_bytes);
  r.u64 (index.input_points);
  r.f64 (index.error_bound);
  r.f64 (index.diagonal);
  r.f64 (index.halo);
  for (int a = 0; a < 3; ++a)
    r.f64 (index.box_min[a]);
  for (int a = 0; a < 3; ++a)
    r.f64 (index.box_max[a]);
  r.u32 (crc);
  if (crc != detail::crc32 (data, container_header_bytes - 4))
  {
    error = "the container's header is corrupt (CRC-32 mismatch)";
    return false;
  }
  if (index.version < 1 || index.version > container_version)
  {
    error = "container version " + std::to_string (index.version) +
            " is not supported (this build reads versions 1 to " + std::to_string (container_version) + ")";
    return false;
  }
  if (!std::isfinite (index.halo) || !(index.halo >= 0.0))
  {
    error = "the container's halo is not a width (" + std::to_string (index.halo) + ")";
    return false;
  }
  index.tile_count = tiles;
  return true;
}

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
  for (auto& e : index.tiles)
  {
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
    if (!fitsContainer (e, container_size, error))
      return false;
    e.loaded = true;
  }
  return true;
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

bool
readContainerDirectory (const std::uint8_t* data, std::size_t size, std::size_t container_size, ContainerIndex& index,
                        std::string& error)
{
  if (size < directory_bytes || size != index.index_bytes)
  {
    error = "truncated container: the file ends inside its directory";
    return false;
  }
  if (!crcMatches (data, size))
  {
    error = "the container's directory is corrupt (CRC-32 mismatch)";
    return false;
  }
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
  if (!readEntryBody (r, false, e))
  {
    error = "the entry of tile " + std::to_string (t) + " is cut short";
    return false;
  }
  if (!fitsContainer (e, container_size, error))
    return false;
  e.loaded = true;
  return true;
}

} // namespace codec
} // namespace pcl_ppss
