// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file cloud_header.h
 * \brief The header of a PCD or PLY file, read once for every use: the guarded reader's checks that a
 * file holds what its header declares and is of a kind PCL reads (io::checkDeclaredSize,
 * io::readCloudFile: cloud_reader.h), and the chunked reader's record layout (cloud_chunks.h).
 */
#pragma once

#include <pcl_ppss/io/pcl_ppss_io_export.h>

#include <cstddef>
#include <cstdint>
#include <istream>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace io {

/** \brief One field of a PCD record, or one property of a PLY element, as the header declares it. */
struct CloudField
{
  std::string name;         ///< "" when a PCD header lists fewer FIELDS than SIZEs
  std::uint64_t size = 0;   ///< bytes of one value (of a PLY list: of its item count)
  char type = '?';          ///< 'F' floating point, 'I' signed, 'U' unsigned integer; '?' not declared
  std::uint64_t count = 1;  ///< values of the field (PCD's COUNT; 1 in PLY)
  std::uint64_t offset = 0; ///< bytes before it in the record (meaningless after a PLY list)
  bool list = false;        ///< a PLY list: its item count, then as many items
};

/** \brief Records of one layout: the points of a PCD file, or one element of a PLY file. */
struct PCL_PPSS_IO_EXPORT CloudElement
{
  std::string name;               ///< PLY's element name ("vertex", "face", ...); "points" in PCD
  std::uint64_t records = 0;      ///< PCD: the larger of POINTS and WIDTH x HEIGHT
  std::uint64_t record_bytes = 0; ///< bytes of a record; with lists, at least this (each list its count)
  std::vector<CloudField> fields; ///< in the order of the record

  /** \brief Whether a record's size varies (a PLY list). */
  bool hasList () const;
};

/** \brief How the records are stored. */
enum class CloudData
{
  ascii,             ///< PCD's ascii, PLY's ascii
  binary,            ///< PCD's binary (the host's byte order), PLY's binary_little_endian
  binary_big_endian, ///< PLY's binary_big_endian
  binary_compressed, ///< PCD's binary_compressed (LZF)
  unknown            ///< any other DATA kind or format, or none declared
};

/** \brief What a PCD or PLY header declares. */
struct CloudHeader
{
  bool ply = false;
  CloudData data = CloudData::unknown;
  std::size_t header_bytes = 0;       ///< the header's bytes, its last line's newline included
  std::vector<CloudElement> elements; ///< PCD: one; PLY: every element, in order
  /** \brief PCD: whether FIELDS, SIZE, TYPE (and COUNT when given) list as many fields and POINTS is
   * WIDTH x HEIGHT, as PCL's reader requires (always true for PLY). */
  bool consistent = true;
};

/** \brief Reads the header of a PCD (\a ply false) or PLY file from the start of \a in, leaving \a in
 * at the first byte after it. False with \a error (a phrase, e.g. "no PCD header (no DATA line)") on
 * a header that is missing, or whose counts, sizes or types are not readable (a PLY property of a
 * type PLY does not define is one: "the header has a property of unknown type 'T'"). */
PCL_PPSS_IO_EXPORT bool readCloudHeader (std::istream& in, bool ply, CloudHeader& header, std::string& error);

/** \brief Whether a file of \a file_bytes holds the data its \a header (as readCloudHeader read it
 * from \a in, which is left after the header) declares: binary, the records' bytes; ascii, at least
 * 2 bytes per value; binary_compressed, its two sizes (read from \a in), consistent with the records
 * and the file. False with \a error (a phrase) otherwise, so that PCL never allocates for a count
 * the file cannot back. */
PCL_PPSS_IO_EXPORT bool holdsDeclaredData (const CloudHeader& header, std::istream& in, std::uint64_t file_bytes,
                                           std::string& error);

} // namespace io
} // namespace pcl_ppss
