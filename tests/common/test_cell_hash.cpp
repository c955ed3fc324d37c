// SPDX-License-Identifier: BSD-3-Clause
// The one spatial hash (pcl_ppss/common/detail/cell_hash.h): the key packing of cells (negative ones
// and the wrap included), splitmix64's finalizer against the reference generator's outputs, and the
// table and chains against a std::map.
#include <pcl_ppss/common/detail/cell_hash.h>

#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <random>
#include <set>
#include <vector>

using namespace pcl_ppss::detail;

TEST (CellKey, PacksTheLow21BitsOfEachCoordinateLowFieldFirst)
{
  EXPECT_EQ (cellKey (0, 0, 0), 0u);
  EXPECT_EQ (cellKey (1, 2, 3), 1u | (2ull << 21) | (3ull << 42));
  EXPECT_EQ (cellKey (0x1FFFFF, 0, 0), 0x1FFFFFu);
  EXPECT_EQ (cellKey (0, 0, 0x1FFFFF), 0x1FFFFFull << 42);
  // Negative cells in two's complement: -1 is all ones in its field, and nothing spills over.
  EXPECT_EQ (cellKey (-1, 0, 0), 0x1FFFFFu);
  EXPECT_EQ (cellKey (0, -1, 0), 0x1FFFFFull << 21);
  EXPECT_EQ (cellKey (0, 0, -1), 0x1FFFFFull << 42);
  EXPECT_EQ (cellKey (-1, -1, -1), (std::uint64_t (1) << 63) - 1);
  EXPECT_EQ (cellKey (-2, 5, -3), 0x1FFFFEu | (5ull << 21) | (0x1FFFFDull << 42));
  // A coordinate wraps every 2^21 cells.
  EXPECT_EQ (cellKey (std::int64_t (1) << 21, 0, 0), cellKey (0, 0, 0));
  EXPECT_EQ (cellKey (-(std::int64_t (1) << 21) - 1, 7, 9), cellKey (-1, 7, 9));
  EXPECT_EQ (cellKeyField (cellKey (-1, 7, 0x1FFFFF), 0), 0x1FFFFF);
  EXPECT_EQ (cellKeyField (cellKey (-1, 7, 0x1FFFFF), 1), 7);
  EXPECT_EQ (cellKeyField (cellKey (-1, 7, 0x1FFFFF), 2), 0x1FFFFF);
}

TEST (CellKey, RoundTripsAndNeverSetsBit63)
{
  std::mt19937_64 rng (7);
  std::uniform_int_distribution<std::int64_t> any (-(std::int64_t (1) << 40), std::int64_t (1) << 40);
  for (int n = 0; n < 10000; ++n)
  {
    const std::int64_t c[3] = {any (rng), any (rng), any (rng)};
    const std::uint64_t key = cellKey (c[0], c[1], c[2]);
    ASSERT_EQ (key >> 63, 0u);
    for (int f = 0; f < 3; ++f)
      ASSERT_EQ (cellKeyField (key, f), c[f] & 0x1FFFFF) << n;
  }
}

TEST (CellKey, TheNeighboursOfACellHaveDistinctKeysAcrossTheWrap)
{
  // The 8-cell queries of PointGridHash and the displacement predictor need the cells about a query to
  // stay apart, also where the fields wrap (-1 and 2^21 - 1 are the same field value).
  for (const std::int64_t base : {std::int64_t (-1), std::int64_t (0), std::int64_t (0x1FFFFF), std::int64_t (1) << 21})
  {
    std::set<std::uint64_t> keys;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz)
          keys.insert (cellKey (base + dx, -base + dy, base + dz));
    EXPECT_EQ (keys.size (), 27u) << base;
  }
}

TEST (Mix64, IsSplitmix64sFinalizer)
{
  // splitmix64 seeded with 0 returns mix64 (n x 0x9E3779B97F4A7C15) as its n-th output (the reference
  // implementation's first outputs): candidateDither's values, and so the streams, depend on it.
  EXPECT_EQ (mix64 (0x9E3779B97F4A7C15ull), 0xE220A8397B1DCDAFull);
  EXPECT_EQ (mix64 (2 * 0x9E3779B97F4A7C15ull), 0x6E789E6AA1B965F4ull);
  EXPECT_EQ (mix64 (3 * 0x9E3779B97F4A7C15ull), 0x06C45D188009454Full);
  EXPECT_EQ (mix64 (0), 0u);
  EXPECT_EQ (mix64 (1), 0x5692161D100B05E5ull);
  EXPECT_EQ (mix64 (0x1FFFFF), 0xEFB95DBF284B5541ull);
}

TEST (CellTable, SlotCountsHoldTheCellsAtMostHalfFull)
{
  EXPECT_EQ (CellTable<int>::slotsFor (0), 16u);
  EXPECT_EQ (CellTable<int>::slotsFor (8), 16u);
  EXPECT_EQ (CellTable<int>::slotsFor (9), 32u);
  EXPECT_EQ (CellTable<int>::slotsFor (100), 256u);
  EXPECT_EQ (CellTable<int>::slotsFor (128), 256u);
}

TEST (CellTable, AgreesWithAMapThroughGrowth)
{
  // From 16 slots to thousands of cells: every growth keeps every cell and its value, negative cells
  // and key 0 among them.
  CellTable<std::int64_t> table;
  table.reset (16);
  std::map<std::uint64_t, std::int64_t> reference;
  std::mt19937_64 rng (11);
  std::uniform_int_distribution<std::int64_t> cell (-40, 40);
  for (int n = 0; n < 20000; ++n)
  {
    const std::uint64_t key = n == 0 ? cellKey (0, 0, 0) : cellKey (cell (rng), cell (rng), cell (rng) / 8);
    const bool known = reference.count (key) != 0;
    std::int64_t& value = table.insert (key, -1);
    ASSERT_EQ (value, known ? reference[key] : -1) << n;
    value = n;
    reference[key] = n;
    ASSERT_EQ (table.size (), reference.size ());
  }
  EXPECT_GT (reference.size (), 2000u);
  EXPECT_NE (reference.count (0), 0u);
  for (const auto& [key, value] : reference)
  {
    const std::int64_t* found = table.find (key);
    ASSERT_NE (found, nullptr) << key;
    EXPECT_EQ (*found, value);
  }
  EXPECT_EQ (table.find (cellKey (41, 0, 0)), nullptr);
  EXPECT_EQ (table.find (cellKey (0, 0, 6)), nullptr);
}

TEST (CellTable, ASizedTableDoesNotGrow)
{
  // mls::CellGrid and refine::SpacingMap size their tables once (slotsFor) and insert distinct cells.
  CellTable<double> table (100);
  for (int i = 0; i < 100; ++i)
    table.insert (cellKey (i, -i, 3), 0.5 * i);
  EXPECT_EQ (table.size (), 100u);
  for (int i = 0; i < 100; ++i)
  {
    const double* found = table.find (cellKey (i, -i, 3));
    ASSERT_NE (found, nullptr);
    EXPECT_EQ (*found, 0.5 * i);
  }
  EXPECT_EQ (table.find (cellKey (100, -100, 3)), nullptr);
}

TEST (CellChains, WalksEachCellNewestFirst)
{
  CellChains chains;
  chains.reset (16);
  EXPECT_EQ (chains.first (cellKey (0, 0, 0)), -1);
  // Items 0..299 in 7 cells, some negative; the table grows past 16 slots on the way.
  std::map<std::uint64_t, std::vector<std::int64_t>> reference;
  for (std::int64_t item = 0; item < 300; ++item)
  {
    const std::uint64_t key = cellKey (item % 7 - 3, -(item % 7), 2 * (item % 7));
    chains.add (key);
    reference[key].push_back (item);
  }
  for (std::int64_t c = 7; c < 40; ++c) // more cells than the first table held
  {
    chains.add (cellKey (c, c, c));
    reference[cellKey (c, c, c)].push_back (static_cast<std::int64_t> (chains.size ()) - 1);
  }
  EXPECT_EQ (chains.size (), 333u);
  EXPECT_EQ (chains.cells (), reference.size ());
  for (const auto& [key, items] : reference)
  {
    std::vector<std::int64_t> walked;
    for (std::int64_t i = chains.first (key); i >= 0; i = chains.next (i))
      walked.push_back (i);
    EXPECT_EQ (walked, std::vector<std::int64_t> (items.rbegin (), items.rend ())) << key;
  }
  EXPECT_EQ (chains.first (cellKey (-3, 1, 0)), -1);
  chains.reset (16);
  EXPECT_EQ (chains.size (), 0u);
  EXPECT_EQ (chains.cells (), 0u);
  EXPECT_EQ (chains.first (cellKey (-3, 0, 0)), -1);
}
