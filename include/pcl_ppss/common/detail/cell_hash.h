// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file cell_hash.h
 * \brief (internal) The one spatial hash of the library: 64-bit keys of grid cells (21 bits per axis),
 * splitmix64's finalizer, an open-addressing table of cells (mls::CellGrid's sparse tiles,
 * refine::SpacingMap's lattice nodes) and, on it, chains of the items of a growing point set per cell
 * (refine::detail::PointGridHash, codec::DisplacementPredictor). Which slot a cell lands in changes
 * only the speed: every user asks for cells by key, never for the table's order.
 *
 * Installed, unlike most detail/ headers, because installed headers hold these tables
 * (mls/cell_grid.h, refine/spacing_map.h, codec/displacement_predictor.h). Not API.
 */
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pcl_ppss {
namespace detail {

/** \brief splitmix64's finalizer (Steele, Lea and Flood 2014): a bijection of 64-bit words whose
 * every output bit depends on every input bit. The home slot of a cell key, and the dither of
 * refine::candidateDither (whose values streams depend on: do not change it). */
inline std::uint64_t
mix64 (std::uint64_t x)
{
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

/** \brief Bits of each cell coordinate in a cell key. */
constexpr int cell_key_bits = 21;
/** \brief The mask of one coordinate's field. */
constexpr std::uint64_t cell_key_field_mask = (std::uint64_t (1) << cell_key_bits) - 1;

/** \brief The key of cell (a, b, c): the low 21 bits of each coordinate (two's complement: -1 is
 * 0x1FFFFF, and a coordinate wraps every 2^21 cells), a in bits 0-20, b in 21-41, c in 42-62. Bit
 * 63 is never set. A user whose coordinates may be out of [0, 2^21) keeps cells that share a key
 * apart by a distance test (2^21 cells away is never within a query's reach). */
inline std::uint64_t
cellKey (std::int64_t a, std::int64_t b, std::int64_t c)
{
  const auto field = [] (std::int64_t v) { return static_cast<std::uint64_t> (v) & cell_key_field_mask; };
  return field (a) | (field (b) << cell_key_bits) | (field (c) << (2 * cell_key_bits));
}

/** \brief Field \a f (0: a, 1: b, 2: c) of a cell key: the coordinate's low 21 bits, in [0, 2^21). */
inline std::int64_t
cellKeyField (std::uint64_t key, int f)
{
  return static_cast<std::int64_t> ((key >> (cell_key_bits * f)) & cell_key_field_mask);
}

/** \brief An open-addressing table from cell keys (cellKey's: bit 63 clear) to values: a power-of-two
 * number of slots, at most half full, linear probing from mix64 (key). Cells are only added (a new
 * cell doubles the table first when it would be more than half full). A default-constructed table
 * has no slot: reset it (or construct it with a cell count) before any find or insert. */
template <typename Value>
class CellTable
{
public:
  CellTable () = default;
  /** \brief An empty table of slotsFor (\a cells) slots. */
  explicit CellTable (std::size_t cells) { reset (slotsFor (cells)); }

  /** \brief The fewest slots, a power of two and at least 16, that hold \a cells cells at most half full. */
  static std::size_t slotsFor (std::size_t cells)
  {
    std::size_t slots = 16;
    while (slots < 2 * cells)
      slots *= 2;
    return slots;
  }

  /** \brief Empties the table to \a slots slots (a power of two). */
  void reset (std::size_t slots)
  {
    slots_.assign (slots, Slot ());
    mask_ = slots - 1;
    size_ = 0;
  }

  /** \brief The value of cell \a key, or nullptr when the table does not hold it. */
  const Value* find (std::uint64_t key) const
  {
    for (std::size_t slot = static_cast<std::size_t> (mix64 (key)) & mask_;; slot = (slot + 1) & mask_)
    {
      const Slot& s = slots_[slot];
      if (s.key == key)
        return &s.value;
      if (s.key == empty_key)
        return nullptr;
    }
  }

  /** \brief The value of cell \a key; a new cell gets \a initial. */
  Value& insert (std::uint64_t key, const Value& initial = Value ())
  {
    std::size_t slot = slotOf (key);
    if (slots_[slot].key == key)
      return slots_[slot].value;
    if (2 * (size_ + 1) > slots_.size ())
    {
      grow ();
      slot = slotOf (key);
    }
    ++size_;
    slots_[slot].key = key;
    slots_[slot].value = initial;
    return slots_[slot].value;
  }

  /** \brief The cells held. */
  std::size_t size () const { return size_; }

private:
  /** \brief No cell key has bit 63 set. */
  static constexpr std::uint64_t empty_key = ~std::uint64_t (0);
  struct Slot
  {
    std::uint64_t key = empty_key;
    Value value{};
  };

  /** \brief The slot holding \a key, or the empty one where it would go. */
  std::size_t slotOf (std::uint64_t key) const
  {
    std::size_t slot = static_cast<std::size_t> (mix64 (key)) & mask_;
    while (slots_[slot].key != key && slots_[slot].key != empty_key)
      slot = (slot + 1) & mask_;
    return slot;
  }

  void grow ()
  {
    std::vector<Slot> old (2 * slots_.size ());
    old.swap (slots_);
    mask_ = slots_.size () - 1;
    for (const Slot& s : old)
      if (s.key != empty_key)
        slots_[slotOf (s.key)] = s;
  }

  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
  std::size_t size_ = 0;
};

/** \brief The items of a growing point set, 0, 1, 2, ... in the order added, chained per cell (newest
 * first): a query walks the chains of the cells about it. */
class CellChains
{
public:
  /** \brief Drops every item; the table restarts at \a slots slots (a power of two). */
  void reset (std::size_t slots)
  {
    heads_.reset (slots);
    next_.clear ();
  }

  /** \brief Adds item size () to cell \a key. */
  void add (std::uint64_t key)
  {
    std::int64_t& head = heads_.insert (key, -1);
    next_.push_back (head);
    head = static_cast<std::int64_t> (next_.size () - 1);
  }

  /** \brief The newest item of cell \a key, -1 when the cell holds none. */
  std::int64_t first (std::uint64_t key) const
  {
    const std::int64_t* head = heads_.find (key);
    return head ? *head : -1;
  }

  /** \brief The item added to the same cell before \a item, -1 after the cell's oldest. */
  std::int64_t next (std::int64_t item) const { return next_[static_cast<std::size_t> (item)]; }

  /** \brief The items added. */
  std::size_t size () const { return next_.size (); }
  /** \brief The cells holding an item. */
  std::size_t cells () const { return heads_.size (); }

private:
  CellTable<std::int64_t> heads_;
  std::vector<std::int64_t> next_;
};

} // namespace detail
} // namespace pcl_ppss
