// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/container_reader.h>
#include <pcl_ppss/codec/detail/container_index.h>

#include <algorithm>
#include <iterator>

namespace pcl_ppss {
namespace codec {

bool
ContainerReader::open (ReadBytes read, std::uint64_t container_size, std::string& error)
{
  read_ = std::move (read);
  size_ = container_size;
  index_ = ContainerIndex ();
  loaded_.clear ();
  std::vector<std::uint8_t> bytes;
  if (!read_ (0, std::min<std::uint64_t> (size_, container_header_bytes), bytes))
  {
    error = "the container's header cannot be read";
    return false;
  }
  if (!readContainerHeader (bytes.data (), bytes.size (), index_, error))
    return false;
  const std::uint64_t available = std::min (index_.index_bytes, size_ - container_header_bytes);
  if (!read_ (container_header_bytes, available, bytes))
  {
    error = "the container's index cannot be read";
    return false;
  }
  const bool read_index = index_.version == 1
                            ? readContainerIndex (bytes.data (), bytes.size (), size_, index_, error)
                            : readContainerDirectory (bytes.data (), bytes.size (), size_, index_, error);
  if (!read_index || (index_.version == 1 &&
                      !detail::checkStreamsAddUp (index_, container_header_bytes + index_.index_bytes, size_, error)))
    return false;
  plan_ = index_.plan ();
  return true;
}

bool
ContainerReader::keepInOrder (std::uint32_t t, std::string& error)
{
  // The streams of the entries read so far lie in tile order without overlap: t's against the nearest
  // read before and after it.
  const auto next = loaded_.lower_bound (t);
  if (next != loaded_.end () && !detail::streamsInOrder (index_, t, *next, error))
  {
    index_.tiles[t].loaded = false;
    return false;
  }
  if (next != loaded_.begin () && !detail::streamsInOrder (index_, *std::prev (next), t, error))
  {
    index_.tiles[t].loaded = false; // refused: read again (and refused again) when asked for
    return false;
  }
  loaded_.insert (next, t);
  return true;
}

bool
ContainerReader::readEntry (std::uint32_t t, std::string& error)
{
  if (t >= index_.tiles.size ())
  {
    error = "tile " + std::to_string (t) + " is not in the container";
    return false;
  }
  if (index_.tiles[t].loaded)
    return true;
  const std::uint64_t begin = index_.entry_offsets[t], end = index_.entry_offsets[t + 1];
  std::vector<std::uint8_t> bytes;
  if (!read_ (begin, end - begin, bytes))
  {
    error = "the entry of tile " + std::to_string (t) + " cannot be read";
    return false;
  }
  return readTileEntry (bytes.data (), bytes.size (), size_, t, index_, error) && keepInOrder (t, error);
}

bool
ContainerReader::readEntries (std::string& error)
{
  const auto& tiles = index_.tiles;
  if (std::all_of (tiles.begin (), tiles.end (), [] (const TileEntry& e) { return e.loaded; }))
    return true;
  const std::uint64_t begin = index_.entry_offsets.front (), end = index_.entry_offsets.back ();
  std::vector<std::uint8_t> bytes;
  if (!read_ (begin, end - begin, bytes))
  {
    error = "the container's entries cannot be read";
    return false;
  }
  for (std::uint32_t t = 0; t < tiles.size (); ++t)
  {
    const std::uint64_t at = index_.entry_offsets[t] - begin;
    const std::uint64_t size = index_.entry_offsets[t + 1] - index_.entry_offsets[t];
    if (!readTileEntry (bytes.data () + at, size, size_, t, index_, error))
      return false;
  }
  return detail::checkStreamsAddUp (index_, end, size_, error);
}

bool
ContainerReader::reaches (std::uint32_t t, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, bool& reached,
                          std::string& error)
{
  reached = false;
  if (t >= index_.tiles.size ())
  {
    error = "tile " + std::to_string (t) + " is not in the container";
    return false;
  }
  if (!ownsPartOf (plan_, t, lo.head<2> (), hi.head<2> ()))
    return true;
  if (!readEntry (t, error))
    return false;
  const TileEntry& e = index_.tiles[t];
  reached = e.z_max + index_.halo >= lo.z () && e.z_min - index_.halo <= hi.z ();
  return true;
}

bool
ContainerReader::readPrefix (std::uint32_t t, std::size_t level, std::vector<std::uint8_t>& stream, std::string& error)
{
  if (!readEntry (t, error))
    return false;
  const TileEntry& e = index_.tiles[t];
  if (level >= e.levels.size ())
  {
    error = "tile " + std::to_string (t) + " has no level " + std::to_string (level);
    return false;
  }
  if (!read_ (e.offset, e.levels[level].prefix_bytes, stream))
  {
    error = "tile " + std::to_string (t) + " is cut short";
    return false;
  }
  return true;
}

ContainerReader::ReadBytes
bufferBytes (const std::vector<std::uint8_t>& bytes)
{
  return [&bytes] (std::uint64_t offset, std::uint64_t size, std::vector<std::uint8_t>& out) {
    if (offset > bytes.size () || size > bytes.size () - offset)
      return false;
    out.assign (bytes.begin () + static_cast<std::ptrdiff_t> (offset),
                bytes.begin () + static_cast<std::ptrdiff_t> (offset + size));
    return true;
  };
}

} // namespace codec
} // namespace pcl_ppss
