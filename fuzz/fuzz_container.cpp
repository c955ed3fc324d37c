// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file fuzz_container.cpp
 * \brief libFuzzer target of the tiled container's reader (codec/container_reader.h; fuzz/README.md).
 *
 * The first input byte picks the mode (byte % 2); the rest is the container:
 *   0  ContainerReader on the data as they are
 *   1  the same after making the 'PPST' signature and every CRC-32 right (the header's, the
 *      directory's or version 1's index, and each version-2 or 3 entry's), so that mutations of the content
 *      reach the parsers instead of stopping at a CRC mismatch
 * The reader opens the container, reads every entry, asks whether each tile reaches a box taken from
 * the data, and reads each tile's last prefix. Besides "no crash, no sanitizer report", it checks what
 * the reader promises: the tiles the header announces, entries that lie within the container and do
 * not overlap, prefixes of the size their entry gives; a broken promise aborts with
 * "fuzz_container: check failed". The tiles' streams are the decoder's target (fuzz_decoder.cpp).
 */
#include "fuzz_check.h"

#include <pcl_ppss/codec/container_reader.h>
#include <pcl_ppss/codec/detail/byte_io.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

using namespace pcl_ppss::codec;

/** \brief The name FUZZ_CHECK reports (fuzz_check.h). */
constexpr char fuzz_target_name[] = "fuzz_container";

std::uint64_t
load (const std::vector<std::uint8_t>& s, std::size_t at, int bytes)
{
  std::uint64_t v = 0;
  for (int k = 0; k < bytes; ++k)
    v |= static_cast<std::uint64_t> (s[at + k]) << (8 * k);
  return v;
}

/** \brief The CRC-32 of [begin, end - 4) stored in its last 4 bytes, when the range lies in \a s. */
void
fixCrc (std::vector<std::uint8_t>& s, std::uint64_t begin, std::uint64_t end)
{
  if (end < begin + 4 || end > s.size ())
    return;
  const std::uint32_t crc = pcl_ppss::codec::detail::crc32 (s.data () + begin, end - begin - 4);
  for (int k = 0; k < 4; ++k)
    s[end - 4 + k] = static_cast<std::uint8_t> (crc >> (8 * k));
}

/** \brief The varint at \a at in [at, end) of \a s, leniently (0 past the end), and the position
 * after it. */
std::uint64_t
varintAt (const std::vector<std::uint8_t>& s, std::uint64_t& at, std::uint64_t end)
{
  std::uint64_t v = 0;
  for (int shift = 0; at < end && shift < 64; shift += 7)
  {
    const std::uint8_t byte = s[at++];
    v |= static_cast<std::uint64_t> (byte & 0x7fu) << shift;
    if (!(byte & 0x80u))
      break;
  }
  return v;
}

/** \brief Version 2: every entry's CRC, the entries' sizes from the directory's level counts. */
void
fixEntryCrcsV2 (std::vector<std::uint8_t>& s, std::uint64_t tiles, std::uint64_t directory_end)
{
  const std::uint64_t xs = load (s, container_header_bytes, 4), ys = load (s, container_header_bytes + 4, 4);
  const std::uint64_t width = s[container_header_bytes + 8];
  std::uint64_t row = container_header_bytes + 9 + 8 * (xs + ys), entry = directory_end;
  for (std::uint64_t t = 0; t < tiles && row + 4 * width + 1 <= directory_end; ++t, row += 4 * width + 1)
  {
    const std::uint64_t end = entry + 52 + 24 * std::uint64_t (s[row + 4 * width]);
    if (end > s.size ())
      break;
    fixCrc (s, entry, end);
    entry = end;
  }
}

/** \brief Version 3: every entry's CRC, the entries' sizes from the directory's varints. */
void
fixEntryCrcsV3 (std::vector<std::uint8_t>& s, std::uint64_t tiles, std::uint64_t directory_end)
{
  const std::uint64_t table_end = directory_end - 4;
  std::uint64_t at = container_header_bytes;
  const std::uint64_t xs = varintAt (s, at, table_end), ys = varintAt (s, at, table_end);
  if (xs > table_end || ys > table_end || 8 * (xs + ys) > table_end - at)
    return;
  at += 8 * (xs + ys);
  std::uint64_t entry = directory_end;
  for (std::uint64_t t = 0; t < tiles && at < table_end; ++t)
  {
    for (int k = 0; k < 4; ++k)
      varintAt (s, at, table_end);
    const std::uint64_t entry_size = varintAt (s, at, table_end);
    if (entry_size > s.size () - entry)
      break;
    fixCrc (s, entry, entry + entry_size);
    entry += entry_size;
  }
}

/** \brief A copy of \a data with the signature and every CRC made right, read leniently along
 * docs/FORMAT.md ("Tiled container"); a field that runs past the end stops the patching. */
std::vector<std::uint8_t>
withValidCrcs (const std::uint8_t* data, std::size_t size)
{
  std::vector<std::uint8_t> s (data, data + size);
  if (s.size () < container_header_bytes)
    return s;
  std::memcpy (s.data (), "PPST", 4);
  fixCrc (s, 0, container_header_bytes);
  const std::uint64_t version = load (s, 4, 2), tiles = load (s, 8, 4), index_bytes = load (s, 12, 8);
  if (index_bytes > s.size () - container_header_bytes)
    return s;
  const std::uint64_t directory_end = container_header_bytes + index_bytes;
  fixCrc (s, container_header_bytes, directory_end);
  if (version == 2 && index_bytes >= 13)
    fixEntryCrcsV2 (s, tiles, directory_end);
  if (version == 3 && index_bytes >= 6)
    fixEntryCrcsV3 (s, tiles, directory_end);
  return s;
}

/** \brief A box from the data's last 48 bytes (or the whole plane when shorter). */
void
regionOf (const std::vector<std::uint8_t>& s, Eigen::Vector3d& lo, Eigen::Vector3d& hi)
{
  lo = Eigen::Vector3d::Constant (-1e300);
  hi = Eigen::Vector3d::Constant (1e300);
  if (s.size () < 48 + container_header_bytes)
    return;
  double v[6];
  std::memcpy (v, s.data () + s.size () - 48, 48);
  lo = Eigen::Vector3d (v[0], v[1], v[2]);
  hi = Eigen::Vector3d (v[3], v[4], v[5]);
}

void
readContainer (const std::vector<std::uint8_t>& bytes)
{
  ContainerReader reader;
  std::string error;
  if (!reader.open (bufferBytes (bytes), bytes.size (), error))
    return;
  const ContainerIndex& index = reader.index ();
  FUZZ_CHECK (index.tiles.size () == index.tile_count);
  FUZZ_CHECK (reader.plan ().boxes.size () == index.tiles.size ());
  Eigen::Vector3d lo, hi;
  regionOf (bytes, lo, hi);
  for (std::uint32_t t = 0; t < index.tiles.size (); ++t)
  {
    bool reached = false;
    if (!reader.reaches (t, lo, hi, reached, error))
      return;
  }
  if (!reader.readEntries (error))
    return;
  for (std::uint32_t t = 0; t < index.tiles.size (); ++t)
  {
    const TileEntry& e = index.tiles[t];
    FUZZ_CHECK (e.loaded);
    FUZZ_CHECK (e.offset <= bytes.size () && e.size <= bytes.size () - e.offset);
    if (index.version > 1)
      FUZZ_CHECK (index.entry_offsets[t] < index.entry_offsets[t + 1] && index.entry_offsets[t + 1] <= bytes.size ());
    if (e.levels.empty ())
      continue;
    std::vector<std::uint8_t> prefix;
    FUZZ_CHECK (reader.readPrefix (t, e.levels.size () - 1, prefix, error));
    FUZZ_CHECK (prefix.size () == e.levels.back ().prefix_bytes);
  }
}

} // namespace

extern "C" int
LLVMFuzzerTestOneInput (const std::uint8_t* data, std::size_t size)
{
  if (size < 1)
    return 0;
  const std::vector<std::uint8_t> as_is (data + 1, data + size);
  readContainer (data[0] % 2 == 0 ? as_is : withValidCrcs (data + 1, size - 1));
  return 0;
}
