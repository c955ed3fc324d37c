// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file byte_io.h
 * \brief Little-endian fixed-size fields and LEB128 varints in a byte vector, and a reader that never
 * reads past its end, plus the CRC-32 of the chunks (Boost.CRC's crc_32_type: the IEEE 802.3 / zlib polynomial).
 * Internal to the codec, not API: not installed.
 */
#pragma once

#include <boost/crc.hpp>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace pcl_ppss {
namespace codec {
namespace detail {

/** \brief CRC-32 (IEEE 802.3, as zlib and PNG) of \a size bytes. */
inline std::uint32_t
crc32 (const std::uint8_t* data, std::size_t size)
{
  boost::crc_32_type crc;
  crc.process_bytes (data, size);
  return crc.checksum ();
}

/** \brief Appends little-endian fields to a byte vector. */
class ByteWriter
{
public:
  explicit ByteWriter (std::vector<std::uint8_t>& out) : out_ (out) {}

  void u8 (std::uint8_t v) { out_.push_back (v); }
  void u16 (std::uint16_t v) { unsignedLE (v, 2); }
  void u32 (std::uint32_t v) { unsignedLE (v, 4); }
  void u64 (std::uint64_t v) { unsignedLE (v, 8); }
  /** \brief An IEEE-754 binary64, as its bit pattern. */
  void f64 (double v)
  {
    std::uint64_t bits;
    std::memcpy (&bits, &v, sizeof bits);
    u64 (bits);
  }
  /** \brief An IEEE-754 binary32, as its bit pattern. */
  void f32 (float v)
  {
    std::uint32_t bits;
    std::memcpy (&bits, &v, sizeof bits);
    u32 (bits);
  }
  /** \brief An unsigned LEB128 varint: 7 bits a byte, least significant first, bit 7 set on every
   * byte but the last (1 byte below 128, at most 10). */
  void varint (std::uint64_t v)
  {
    for (; v >= 0x80u; v >>= 7)
      out_.push_back (static_cast<std::uint8_t> (v | 0x80u));
    out_.push_back (static_cast<std::uint8_t> (v));
  }
  void bytes (const std::uint8_t* data, std::size_t size) { out_.insert (out_.end (), data, data + size); }
  std::size_t size () const { return out_.size (); }

private:
  void unsignedLE (std::uint64_t v, int count)
  {
    for (int k = 0; k < count; ++k)
      out_.push_back (static_cast<std::uint8_t> (v >> (8 * k)));
  }

  std::vector<std::uint8_t>& out_;
};

/** \brief Reads little-endian fields; every read checks the remaining size first and, when short,
 * fails (returns false) without moving and leaves the reader failed. */
class ByteReader
{
public:
  ByteReader (const std::uint8_t* data, std::size_t size) : data_ (data), size_ (size) {}

  bool u8 (std::uint8_t& v) { return unsignedLE (v, 1); }
  bool u16 (std::uint16_t& v) { return unsignedLE (v, 2); }
  bool u32 (std::uint32_t& v) { return unsignedLE (v, 4); }
  bool u64 (std::uint64_t& v) { return unsignedLE (v, 8); }
  bool f64 (double& v)
  {
    std::uint64_t bits = 0;
    if (!u64 (bits))
      return false;
    std::memcpy (&v, &bits, sizeof v);
    return true;
  }
  bool f32 (float& v)
  {
    std::uint32_t bits = 0;
    if (!u32 (bits))
      return false;
    std::memcpy (&v, &bits, sizeof v);
    return true;
  }
  /** \brief A varint as ByteWriter::varint writes it; fails on one cut short, longer than 10 bytes
   * or beyond 64 bits. */
  bool varint (std::uint64_t& v)
  {
    std::uint64_t value = 0;
    for (int shift = 0; shift < 64; shift += 7)
    {
      std::uint8_t byte = 0;
      if (!u8 (byte))
        return false;
      if (shift == 63 && byte > 1)
        return fail ();
      value |= static_cast<std::uint64_t> (byte & 0x7fu) << shift;
      if (!(byte & 0x80u))
      {
        v = value;
        return true;
      }
    }
    return fail ();
  }
  /** \brief Points \a data at the next \a size bytes and skips them. */
  bool span (std::size_t size, const std::uint8_t*& data)
  {
    if (failed_ || size > remaining ())
      return fail ();
    data = data_ + position_;
    position_ += size;
    return true;
  }
  std::size_t position () const { return position_; }
  std::size_t remaining () const { return size_ - position_; }
  bool failed () const { return failed_; }
  const std::uint8_t* data () const { return data_; }

private:
  bool fail ()
  {
    failed_ = true;
    return false;
  }
  template <typename T>
  bool unsignedLE (T& v, std::size_t count)
  {
    if (failed_ || count > remaining ())
      return fail ();
    std::uint64_t value = 0;
    for (std::size_t k = 0; k < count; ++k)
      value |= static_cast<std::uint64_t> (data_[position_ + k]) << (8 * k);
    position_ += count;
    v = static_cast<T> (value);
    return true;
  }

  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t position_ = 0;
  bool failed_ = false;
};

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
