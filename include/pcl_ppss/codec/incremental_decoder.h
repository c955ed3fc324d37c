// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file incremental_decoder.h
 * \brief Progressive transmission (Sec. 5): a .ppss stream decoded as its bytes arrive, each level as
 * soon as its chunk is complete, continuing from the level before (no level is decoded twice). The
 * non-template core behind PPSSStreamDecoder (docs/DESIGN.md 5.9).
 */
#pragma once

#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/codec/stream_header.h>
#include <pcl_ppss/pcl_ppss_export.h>
#include <pcl_ppss/refine/hierarchy.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace pcl_ppss {
namespace codec {

/** \brief Decodes a stream from its bytes as they arrive (append): the header when it is complete,
 * the base set P_0 when its chunks are (base, spacing), then level k (P_k) as soon as the last byte of
 * its level chunk is in, by one more refinement step from P_{k-1} (refine::HierarchyStepper).
 *
 * Level k's hierarchy (hierarchy ()) is decodePointSet's of the stream's first k levels, bit for bit
 * (positions, normals, curvatures), for any split of the bytes into appends and any thread count.
 *
 * What it decodes is the geometry: a stream's attribute chunks (format 4 and later with attributes)
 * are skipped by their length, as DecoderOptions::geometry_only does, and a points chunk (format 7 and
 * later, `-bound points`) is not read, as DecoderOptions::points_layer false does; skipped () says so.
 * Level gains and adaptive levels are refused (they filter or refine the whole decoded stream).
 * Bad input (not a stream, another version, a failed CRC, a corrupt chunk) sets error () and every
 * later append returns false. Bytes after the last level wanted are not read. */
class PCL_PPSS_EXPORT IncrementalDecoder
{
public:
  /** \brief Called with each level k as it becomes ready (0: the base set), from inside append. */
  using LevelCallback = std::function<void (int level)>;

  /** \brief \a options: threads, max_points, max_level, final_geometry, final_pass and
   * curvature_field as decodePointSet reads them (progress is not reported). */
  explicit IncrementalDecoder (const DecoderOptions& options = DecoderOptions ());
  ~IncrementalDecoder ();
  IncrementalDecoder (IncrementalDecoder&&) noexcept;
  IncrementalDecoder& operator= (IncrementalDecoder&&) noexcept;

  void setLevelCallback (LevelCallback callback);
  /** \brief The next \a size bytes of the stream; decodes every part they complete. False when the
   * stream is (or was already) bad: error () says why. */
  bool append (const std::uint8_t* data, std::size_t size);
  /** \brief Point sets ready: 0 before the base set, k + 1 once P_0..P_k are. */
  int levelsReady () const;
  /** \brief Levels to decode (the header's, at most max_level), -1 before the header is in. */
  int levelsWanted () const;
  /** \brief Every level wanted is decoded. */
  bool complete () const;
  /** \brief The header was read (header () is then valid). */
  bool headerReady () const;
  const StreamHeader& header () const;
  /** \brief The latest ready hierarchy P_0..P_{levelsReady () - 1} with its normals and curvatures
   * (computed on the first call for a level: with format 8 a copy, with older formats or final_pass one
   * projection of every point); empty before the base set or after an error. */
  const refine::Hierarchy& hierarchy ();
  /** \brief Bytes received so far, and those of the complete parts read. */
  std::size_t bytesReceived () const;
  std::size_t bytesRead () const;
  /** \brief Sizes and rates of the parts read (as decodePointSet's statistics of the same prefix). */
  const CodecStatistics& statistics () const;
  /** \brief Empty unless append failed: why. */
  const std::string& error () const;
  /** \brief What of the stream is not decoded (its attributes, its points chunk), empty when nothing. */
  const std::string& skipped () const;

private:
  struct State;
  std::unique_ptr<State> state_;
};

} // namespace codec
} // namespace pcl_ppss
