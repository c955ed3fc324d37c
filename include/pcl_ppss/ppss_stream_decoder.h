// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file ppss_stream_decoder.h
 * \brief Progressive transmission (Fleishman et al. 2003, Sec. 5): a .ppss stream decoded as it
 * arrives, each level shown as soon as its bytes are in (codec::IncrementalDecoder's PCL shell).
 */
#pragma once

#include <pcl_ppss/codec/incremental_decoder.h>
#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/mls/curvature_field.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace pcl_ppss {

/** \brief Decodes a .ppss stream from its bytes as they arrive: append() what came in; the base set
 * P_0 is ready once its chunks are complete, and level k (P_k) as soon as the last byte of its chunk
 * is in, decoded by one refinement step from P_{k-1} (no level is decoded twice). Level k equals
 * PPSSCodec::decode of the stream to max_level k, bit for bit, however the bytes are split.
 *
 * The decoded points carry xyz, and normal and curvature where PointT has them; a stream's colour or
 * intensity and a format-7 points chunk are not decoded (getSkipped() names them; PPSSCodec decodes
 * them from the whole stream). So a stream with colour is refused for a PointT with rgb (and one with
 * intensity for a PointT with intensity), which would get points without their values. Bad input (not a stream, another version, corrupt) makes append()
 * return false with getErrorMessage() set (and one PCL_ERROR printed); later appends fail too.
 *
 * \code
 * pcl_ppss::PPSSStreamDecoder<pcl::PointNormal> decoder;
 * decoder.setLevelCallback ([] (int level, const pcl::PointCloud<pcl::PointNormal>& cloud) { show (level, cloud); });
 * while (receive (packet))
 *   if (!decoder.append (packet)) break;
 * \endcode */
template <typename PointT>
class PPSSStreamDecoder
{
public:
  using PointCloud = pcl::PointCloud<PointT>;
  /** \brief Called with each level as it becomes ready (0: the base set) and its cloud P_level, from
   * inside append(). */
  using LevelCallback = std::function<void (int level, const PointCloud& cloud)>;

  /** \brief The settings below apply from the next stream (after reset(), or the first append()). */
  void setNumberOfThreads (unsigned int threads) { options_.threads = threads; }
  /** \brief Decode levels 0..max_level only (-1, the default: all the stream holds). */
  void setMaxLevel (int max_level) { options_.max_level = max_level; }
  /** \brief Refuse streams announcing more points (default 2^26): a guard for untrusted input. */
  void setMaxDecodedPoints (std::size_t points) { options_.max_points = points; }
  /** \brief Normals and curvature (default on), as PPSSCodec::setComputeNormals. */
  void setComputeNormals (bool compute) { options_.final_geometry = compute; }
  /** \brief As PPSSCodec::setFinalPass (format 8: one more projection per point, per level shown). */
  void setFinalPass (bool final_pass) { options_.final_pass = final_pass; }
  void setCurvatureField (CurvatureField field) { options_.curvature_field = field; }
  void setLevelCallback (LevelCallback callback) { callback_ = std::move (callback); }

  /** \brief The next \a size bytes of the stream: decodes every level they complete (calling the
   * callback for each). False on bad input (getErrorMessage()). */
  bool append (const std::uint8_t* data, std::size_t size);
  bool append (const std::vector<std::uint8_t>& bytes) { return append (bytes.data (), bytes.size ()); }
  bool append (const std::string& bytes)
  {
    return append (reinterpret_cast<const std::uint8_t*> (bytes.data ()), bytes.size ());
  }
  /** \brief Forget the stream: the next append() starts a new one (with the current settings). */
  void reset ();

  /** \brief Point sets ready: 0 before the base set, k + 1 once P_0..P_k are. */
  int levelsReady () const { return decoder_ ? decoder_->levelsReady () : 0; }
  /** \brief Levels the stream will give (the header's, at most setMaxLevel's), -1 before its header. */
  int levelsWanted () const { return decoder_ ? decoder_->levelsWanted () : -1; }
  /** \brief Every level wanted is ready. */
  bool isComplete () const { return decoder_ && decoder_->complete (); }
  /** \brief P_level (-1: the latest ready) into \a out; false when it is not ready. Its positions are
   * the level's; a level before the latest gets the latest level's normals (the callback's cloud has
   * its own). */
  bool getCloud (PointCloud& out, int level = -1);
  /** \brief The latest ready hierarchy (codec::IncrementalDecoder::hierarchy). */
  const refine::Hierarchy& getHierarchy ();
  /** \brief Sizes of the parts read (codec::CodecStatistics). */
  const codec::CodecStatistics& getStatistics () const;
  std::size_t getBytesReceived () const { return decoder_ ? decoder_->bytesReceived () : 0; }
  /** \brief What of the stream is not decoded (attributes, points chunk), empty when nothing. */
  std::string getSkipped () const { return decoder_ ? decoder_->skipped () : std::string (); }
  /** \brief Why the stream was refused, "[pcl_ppss::PPSSStreamDecoder::append] ..." (empty while it is good). */
  const std::string& getErrorMessage () const { return error_; }

protected:
  std::string getClassName () const { return "PPSSStreamDecoder"; }
  /** \brief Why a stream with an attribute PointT has a field for is refused (empty: it is not). */
  std::string refusedAttributes () const;

private:
  codec::DecoderOptions options_;
  LevelCallback callback_;
  std::unique_ptr<codec::IncrementalDecoder> decoder_;
  std::string error_;
};

} // namespace pcl_ppss

#include <pcl_ppss/impl/ppss_stream_decoder.hpp>
