// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file container_index.h
 * \brief The bytes between a tiled container's header and its streams (docs/FORMAT.md, "Tiled
 * container"): the directory and the tiles' entries of versions 2 and 3 (version 3: the same fields
 * as varints and binary32), written by writeContainer. Internal to the codec, not API: not installed.
 */
#pragma once

#include <pcl_ppss/codec/tile_container.h>

#include <cstdint>
#include <vector>

namespace pcl_ppss {
namespace codec {
namespace detail {

/** \brief The directory and the entries of \a tiles in container \a version (2 or 3), their streams
 * starting right after them; \a directory_size is set to the directory's bytes (with its CRC). */
std::vector<std::uint8_t> writeIndex (const std::vector<EncodedTile>& tiles, std::uint16_t version,
                                      std::uint64_t& directory_size);

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
