// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file container_index.h
 * \brief The bytes between a tiled container's header and its streams (docs/FORMAT.md, "Tiled
 * container"): the directory and the tiles' entries of versions 2 and 3 (version 3: the same fields
 * as varints and binary32), written for writeContainer (src/codec/container_index_write.cpp), read
 * by readContainerIndex, readContainerDirectory and readTileEntry (container_index_read.cpp), their
 * fields' ranges checked in container_checks.cpp. Internal to the codec, not API: not installed.
 */
#pragma once

#include <pcl_ppss/codec/tile_container.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace codec {
namespace detail {

/** \brief Bytes of a version-2 entry without its levels (its CRC included) and of each of its levels. */
constexpr std::size_t entry_bytes = 2 * 8 + 4 * 8 + 4;
constexpr std::size_t level_entry_bytes = 3 * 8;

/** \brief Bytes of a version-2 entry of \a levels levels. */
inline std::uint64_t
entryBytes (std::size_t levels)
{
  return entry_bytes + level_entry_bytes * levels;
}

/** \brief The directory and the entries of \a tiles in container \a version (2 or 3), their streams
 * starting right after them; \a directory_size is set to the directory's bytes (with its CRC). */
std::vector<std::uint8_t> writeIndex (const std::vector<EncodedTile>& tiles, std::uint16_t version,
                                      std::uint64_t& directory_size);

/** \brief The header's fields in range (src/codec/container_checks.cpp; FORMAT.md "Tiled container"):
 * \a flags 0, an error bound in (0, 1), a finite box (min <= max) whose diagonal the header's is, a
 * halo >= 0, at least one tile and as many input points; false (\a error set, naming the field). */
bool checkHeaderFields (const ContainerIndex& index, std::uint16_t flags, std::string& error);

/** \brief The tiles' boxes: finite, wider and higher than 0, in order of their lower corner (y, then
 * x), their interiors disjoint (edges may be shared). */
bool checkTileBoxes (const ContainerIndex& index, std::string& error);

/** \brief Tile \a t's entry (read) in range: its z range ordered and within the header's box, 1 to the
 * header's input points of its own, 1 to 17 levels whose prefix bytes grow, own points do not shrink and
 * spacings (finite, >= 0) do not grow, its stream after \a streams_begin (the end of the entries). */
bool checkTileEntry (const ContainerIndex& index, std::uint32_t t, std::uint64_t streams_begin, std::string& error);

/** \brief Every entry read: the streams follow each other in tile order from \a streams_begin to the
 * end of the container (\a container_size), and the tiles own no more points than the header has. */
bool checkStreamsAddUp (const ContainerIndex& index, std::uint64_t streams_begin, std::uint64_t container_size,
                        std::string& error);

/** \brief Whether the stream of tile \a a (read) ends before that of tile \a b (read, a < b) begins. */
bool streamsInOrder (const ContainerIndex& index, std::uint32_t a, std::uint32_t b, std::string& error);

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
