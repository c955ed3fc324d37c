// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file container_reader.h
 * \brief Reading a tiled container (codec/tile_container.h) through a source of byte ranges, a file
 * or a buffer or a remote object: the header and the directory first, then only the entries and the
 * stream prefixes of the tiles and levels a reader needs. Version-1 containers (one index of whole
 * entries) read alike, their index at once.
 */
#pragma once

#include <pcl_ppss/codec/tile_container.h>
#include <pcl_ppss/pcl_ppss_export.h>

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <set>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace codec {

/** \brief A tiled container read in ranges: open, then readEntry / reaches / readPrefix per tile. */
class PCL_PPSS_EXPORT ContainerReader
{
public:
  /** \brief Fills \a out with the \a size bytes at \a offset of the container; false when the source
   * cannot give them all. */
  using ReadBytes = std::function<bool (std::uint64_t offset, std::uint64_t size, std::vector<std::uint8_t>& out)>;

  /** \brief Reads the header and the directory (versions 2, 3) or the whole index (version 1) of the
   * container of \a container_size bytes that \a read gives; false (\a error set) when either is
   * corrupt, cut short or names bytes beyond the container. */
  bool open (ReadBytes read, std::uint64_t container_size, std::string& error);

  /** \brief The header and the tiles: every box and level count; the rest of an entry once read. */
  const ContainerIndex& index () const { return index_; }

  /** \brief The plan of the tiles' boxes and the halo (for ownedPoints). */
  const TilePlan& plan () const { return plan_; }

  /** \brief Reads tile \a t's entry unless it is read already. */
  bool readEntry (std::uint32_t t, std::string& error);

  /** \brief Reads every tile's entry (versions 2, 3: in one range). */
  bool readEntries (std::string& error);

  /** \brief Whether tile \a t may own decoded points in the box [\a lo, \a hi]: it owns a place of the
   * box in x and y (ownsPartOf), and its own points' z range, grown by the halo, meets it in z. Reads
   * t's entry (for its z range) only when the first holds. */
  bool reaches (std::uint32_t t, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, bool& reached,
                std::string& error);

  /** \brief The prefix of tile \a t's stream that holds its levels 0..\a level (its entry read first). */
  bool readPrefix (std::uint32_t t, std::size_t level, std::vector<std::uint8_t>& stream, std::string& error);

private:
  /** \brief Whether tile \a t's stream (its entry just read) keeps the streams read so far in tile
   * order, without overlap; false (\a error set) when not. */
  bool keepInOrder (std::uint32_t t, std::string& error);

  std::set<std::uint32_t> loaded_; ///< tiles whose entries readEntry read (versions 2, 3)
  ReadBytes read_;
  std::uint64_t size_ = 0;
  ContainerIndex index_;
  TilePlan plan_;
};

/** \brief A ReadBytes over \a bytes (kept by reference: they must outlive the reader). */
PCL_PPSS_EXPORT ContainerReader::ReadBytes bufferBytes (const std::vector<std::uint8_t>& bytes);

} // namespace codec
} // namespace pcl_ppss
