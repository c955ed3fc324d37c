// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file range_coder.h
 * \brief A binary adaptive range coder (32-bit range, 64-bit low with carry propagation, 11-bit
 * probabilities) and the two ways symbols are built from its decisions: adaptive bit trees and
 * raw (equiprobable) bits. Integer arithmetic only, so encoder and decoder agree on every machine.
 * Internal to the codec, not API: installed only because codec/displacement_coder.h's
 * DisplacementModels holds its models; it may change in any release.
 */
#pragma once

#include <pcl_ppss/pcl_ppss_export.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pcl_ppss {
namespace codec {
namespace detail {

/** \brief Probability that the next decision is 0, in units of 2^-11, adapted after every decision. */
class AdaptiveBit
{
public:
  static constexpr unsigned int precision_bits = 11;
  static constexpr std::uint32_t one = 1u << precision_bits;
  /** \brief Adaptation speed: the estimate moves 1/2^adaptation_shift of the way to each outcome. */
  static constexpr unsigned int adaptation_shift = 5;

  std::uint32_t probability_of_zero = one / 2;

  void update (bool bit)
  {
    if (bit)
      probability_of_zero -= probability_of_zero >> adaptation_shift;
    else
      probability_of_zero += (one - probability_of_zero) >> adaptation_shift;
  }
};

/** \brief Writes decisions into a byte vector. finish() must be called once, at the end. */
class PCL_PPSS_EXPORT RangeEncoder
{
public:
  explicit RangeEncoder (std::vector<std::uint8_t>& out) : out_ (out) {}

  void encode (AdaptiveBit& model, bool bit);
  /** \brief \a count (<= 24) low bits of \a value, most significant first, each with probability 1/2. */
  void encodeRaw (std::uint32_t value, unsigned int count);
  /** \brief Flushes the state; the encoder must not be used afterwards. */
  void finish ();

private:
  void shiftLow ();
  void normalize ();

  std::vector<std::uint8_t>& out_;
  std::uint64_t low_ = 0;
  std::uint32_t range_ = 0xFFFFFFFFu;
  std::uint8_t cache_ = 0;
  std::uint64_t pending_ = 1; ///< bytes held back for a possible carry (the cache and its 0xFF run)
};

/** \brief Reads the decisions of a RangeEncoder's output. Reading past the end of the data yields
 * zero bytes and is counted (overrun()): a well-formed stream never does it. */
class PCL_PPSS_EXPORT RangeDecoder
{
public:
  RangeDecoder (const std::uint8_t* data, std::size_t size);

  bool decode (AdaptiveBit& model);
  std::uint32_t decodeRaw (unsigned int count);
  /** \brief Bytes requested beyond the end of the data. */
  std::size_t overrun () const { return overrun_; }
  /** \brief Bytes consumed so far (including the overrun). */
  std::size_t consumed () const { return position_; }

private:
  std::uint8_t nextByte ();
  void normalize ();

  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t position_ = 0;
  std::size_t overrun_ = 0;
  std::uint32_t range_ = 0xFFFFFFFFu;
  std::uint32_t code_ = 0;
};

/** \brief An adaptive model of symbols with \a bits bits: one AdaptiveBit per node of the binary
 * tree, so it learns any distribution over the 2^bits symbols. */
class PCL_PPSS_EXPORT BitTreeModel
{
public:
  explicit BitTreeModel (unsigned int bits = 8);

  void encode (RangeEncoder& encoder, std::uint32_t symbol);
  std::uint32_t decode (RangeDecoder& decoder);
  unsigned int bits () const { return bits_; }

private:
  unsigned int bits_;
  std::vector<AdaptiveBit> nodes_;
};

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
