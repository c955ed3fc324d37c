// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/tile_binning.h>
#include <pcl_ppss/codec/tile_container.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <unordered_set>

namespace pcl_ppss {
namespace codec {

namespace {

/** One scratch record: the point's index in the cloud, and the point. */
struct Record
{
  std::uint64_t index;
  float xyz[3];
};
constexpr std::size_t record_bytes = 8 + 12;
constexpr std::size_t flush_records = 4096;

std::string
tilePath (const std::string& directory, std::uint32_t t)
{
  char name[32];
  std::snprintf (name, sizeof name, "/tile_%06u.bin", t);
  return directory + name;
}

bool
appendRecords (const std::string& path, const std::vector<Record>& records, std::string& error)
{
  std::vector<std::uint8_t> bytes (records.size () * record_bytes);
  for (std::size_t k = 0; k < records.size (); ++k)
  {
    std::memcpy (bytes.data () + k * record_bytes, &records[k].index, 8);
    std::memcpy (bytes.data () + k * record_bytes + 8, records[k].xyz, 12);
  }
  std::FILE* file = std::fopen (path.c_str (), "ab");
  const bool ok = file && std::fwrite (bytes.data (), 1, bytes.size (), file) == bytes.size ();
  if (file && std::fclose (file) != 0)
    return (error = path + ": " + std::strerror (errno), false);
  if (!ok)
    error = path + ": " + std::strerror (errno);
  return ok;
}

bool
readRecords (const std::string& path, std::vector<Record>& records, std::string& error)
{
  records.clear ();
  std::FILE* file = std::fopen (path.c_str (), "rb");
  if (!file)
    return (error = path + ": " + std::strerror (errno), false);
  std::uint8_t buffer[record_bytes];
  while (std::fread (buffer, 1, record_bytes, file) == record_bytes)
  {
    Record r;
    std::memcpy (&r.index, buffer, 8);
    std::memcpy (r.xyz, buffer + 8, 12);
    records.push_back (r);
  }
  const bool ok = !std::ferror (file);
  std::fclose (file);
  if (!ok)
    error = path + ": read error";
  return ok;
}

/** Pass 1: the box (as pcl::getMinMax3D) and the count. */
bool
measure (PointChunks& source, BinnedTiles& binned, std::string& error)
{
  CloudExtent extent;
  pcl::PointCloud<pcl::PointXYZ> chunk;
  binned.points = 0;
  if (!source.rewind (error))
    return false;
  while (source.next (chunk, error))
    extent.add (chunk);
  if (!error.empty ())
    return false;
  if (extent.points == 0)
    return (error = "the cloud is empty", false);
  binned.box_min = extent.min.cast<double> ();
  binned.box_max = extent.max.cast<double> ();
  binned.points = extent.points;
  return true;
}

/** Pass 2: the occupied cells of the grid, sorted. */
bool
occupiedCells (PointChunks& source, const TileGrid& grid, std::vector<std::uint64_t>& cells, std::string& error)
{
  std::unordered_set<std::uint64_t> seen;
  pcl::PointCloud<pcl::PointXYZ> chunk;
  if (!source.rewind (error))
    return false;
  while (source.next (chunk, error))
    for (const auto& p : chunk)
      seen.insert (grid.cellOf (p.x, p.y));
  if (!error.empty ())
    return false;
  cells.assign (seen.begin (), seen.end ());
  std::sort (cells.begin (), cells.end ());
  return true;
}

/** Pass 3: every point into its owner's file. */
bool
binPoints (PointChunks& source, const TileGrid& grid, const std::vector<std::uint64_t>& cells, BinnedTiles& binned,
           std::string& error)
{
  std::vector<std::vector<Record>> pending (cells.size ());
  binned.own_count.assign (cells.size (), 0);
  pcl::PointCloud<pcl::PointXYZ> chunk;
  std::uint64_t index = 0;
  if (!source.rewind (error))
    return false;
  while (source.next (chunk, error))
    for (const auto& p : chunk)
    {
      const auto cell = std::lower_bound (cells.begin (), cells.end (), grid.cellOf (p.x, p.y)) - cells.begin ();
      const std::uint32_t t = ownerOf (binned.plan, static_cast<std::uint32_t> (cell), p.x, p.y);
      pending[t].push_back ({index++, {p.x, p.y, p.z}});
      ++binned.own_count[t];
      if (pending[t].size () >= flush_records)
      {
        if (!appendRecords (tilePath (binned.directory, t), pending[t], error))
          return false;
        pending[t].clear ();
      }
    }
  if (!error.empty ())
    return false;
  for (std::uint32_t t = 0; t < pending.size (); ++t)
    if (!appendRecords (tilePath (binned.directory, t), pending[t], error))
      return false;
  return true;
}

} // namespace

bool
binTiles (PointChunks& source, double tile_size, double halo, const std::string& directory, BinnedTiles& binned,
          std::string& error, const ProgressCallback& progress)
{
  binned = BinnedTiles ();
  binned.directory = directory;
  if (!(tile_size > 0.0) || !(halo >= 0.0))
    return (error = "give a tile size > 0 and a halo >= 0", false);
  TileGrid grid;
  std::vector<std::uint64_t> cells;
  if (!measure (source, binned, error) || (progress && !progress (1, 3)) ||
      !tileGrid (binned.box_min.head<2> (), binned.box_max.head<2> (), tile_size, grid, error) ||
      !occupiedCells (source, grid, cells, error) || (progress && !progress (2, 3)))
    return error.empty () ? (error = "cancelled", false) : false;
  for (const std::uint64_t c : cells)
    binned.plan.boxes.push_back (grid.boxOf (c));
  linkNeighbours (binned.plan); // halo 0: the touching boxes, all that owners of own points need
  for (std::uint32_t t = 0; t < cells.size (); ++t)
    std::remove (tilePath (directory, t).c_str ());
  if (!binPoints (source, grid, cells, binned, error))
    return false;
  binned.plan.halo = halo;
  if (halo == 0.0)
  {
    const auto fullest = std::max_element (binned.own_count.begin (), binned.own_count.end ());
    std::vector<Record> records;
    if (!readRecords (tilePath (directory, static_cast<std::uint32_t> (fullest - binned.own_count.begin ())), records,
                      error))
      return false;
    pcl::PointCloud<pcl::PointXYZ> points;
    for (const auto& r : records)
      points.push_back (pcl::PointXYZ (r.xyz[0], r.xyz[1], r.xyz[2]));
    binned.plan.halo = defaultHalo (points);
  }
  linkNeighbours (binned.plan);
  return !progress || progress (3, 3) || (error = "cancelled", false);
}

bool
loadTile (const BinnedTiles& binned, std::uint32_t t, pcl::PointCloud<pcl::PointXYZ>& points, std::size_t& own_count,
          std::string& error)
{
  points.clear ();
  std::vector<Record> records, halo;
  if (!readRecords (tilePath (binned.directory, t), records, error))
    return false;
  for (const auto& r : records)
    points.push_back (pcl::PointXYZ (r.xyz[0], r.xyz[1], r.xyz[2]));
  own_count = points.size ();
  const TileBox& box = binned.plan.boxes[t];
  for (const std::uint32_t n : binned.plan.neighbours[t])
  {
    if (!readRecords (tilePath (binned.directory, n), records, error))
      return false;
    for (const auto& r : records)
      if (box.distance (r.xyz[0], r.xyz[1]) <= binned.plan.halo)
        halo.push_back (r);
  }
  std::sort (halo.begin (), halo.end (), [] (const Record& a, const Record& b) { return a.index < b.index; });
  for (const auto& r : halo)
    points.push_back (pcl::PointXYZ (r.xyz[0], r.xyz[1], r.xyz[2]));
  return true;
}

void
removeTileFiles (const BinnedTiles& binned)
{
  for (std::uint32_t t = 0; t < binned.plan.boxes.size (); ++t)
    std::remove (tilePath (binned.directory, t).c_str ());
}

} // namespace codec
} // namespace pcl_ppss
