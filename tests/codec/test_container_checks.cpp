// SPDX-License-Identifier: BSD-3-Clause
// What a tiled container's reader refuses although every CRC is right (docs/FORMAT.md, "Tiled
// container", "Checks"): impossible header, directory and entry values, written by writeContainer
// itself (so their CRCs are right) or patched with the CRC made right again; decoded tiles checked
// against their entries; and plans and tiles that the checks hold for (no box of width 0, small tiles
// coded).
#include <pcl_ppss/codec/container_reader.h>
#include <pcl_ppss/codec/detail/byte_io.h>
#include <pcl_ppss/codec/tile_container.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <random>

using namespace pcl_ppss;
using namespace pcl_ppss::codec;

namespace {

constexpr double nan_value = std::numeric_limits<double>::quiet_NaN ();

/** A container of 2 x 2 tiles of side 1 over [10, 12]^2 whose streams are 100 placeholder bytes each:
 * the reader checks the index, not the streams. */
struct Forgery
{
  ContainerIndex header;
  std::vector<EncodedTile> tiles;

  Forgery ()
  {
    setExtent (header, Eigen::Vector3d (10, 10, 0), Eigen::Vector3d (12, 12, 1), 400);
    header.error_bound = 1e-4;
    header.halo = 0.1;
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i)
      {
        EncodedTile tile;
        tile.entry.box.min = Eigen::Vector2d (10 + i, 10 + j);
        tile.entry.box.max = Eigen::Vector2d (11 + i, 11 + j);
        tile.entry.z_min = 0.25;
        tile.entry.z_max = 0.75;
        tile.entry.input_points = 100;
        tile.entry.halo_points = 20;
        tile.entry.levels = {{40, 30, 0.2}, {70, 60, 0.1}, {100, 110, 0.05}};
        tile.stream.assign (100, std::uint8_t (i + 2 * j));
        tiles.push_back (tile);
      }
  }
  std::vector<std::uint8_t> bytes (std::uint16_t version = container_version) const
  {
    ContainerIndex h = header;
    h.version = version;
    return writeContainer (h, tiles);
  }
};

/** Whether a reader of \a bytes opens them and reads every entry; the error in \a error. */
bool
readsWhole (const std::vector<std::uint8_t>& bytes, std::string& error)
{
  ContainerReader reader;
  error.clear ();
  return reader.open (bufferBytes (bytes), bytes.size (), error) && reader.readEntries (error);
}

/** \a forge applied to a sound container, in versions 2 and 3, is refused with an error that holds \a word. */
void
expectRefused (const std::function<void (Forgery&)>& forge, const std::string& word)
{
  for (const std::uint16_t version : {std::uint16_t (2), container_version})
  {
    SCOPED_TRACE (word + ", version " + std::to_string (version));
    Forgery f;
    forge (f);
    std::string error;
    EXPECT_FALSE (readsWhole (f.bytes (version), error));
    EXPECT_NE (error.find (word), std::string::npos) << error;
  }
}

/** The header's CRC made right again after a patch. */
void
fixHeaderCrc (std::vector<std::uint8_t>& bytes)
{
  const std::uint32_t crc = detail::crc32 (bytes.data (), container_header_bytes - 4);
  std::memcpy (bytes.data () + container_header_bytes - 4, &crc, 4);
}

} // namespace

TEST (ContainerChecks, TheSoundForgeryReads)
{
  for (const std::uint16_t version : {std::uint16_t (2), container_version})
  {
    std::string error;
    EXPECT_TRUE (readsWhole (Forgery ().bytes (version), error)) << error;
  }
}

TEST (ContainerChecks, ImpossibleHeaderValuesAreRefusedByName)
{
  expectRefused ([] (Forgery& f) { f.header.error_bound = nan_value; }, "error bound");
  expectRefused ([] (Forgery& f) { f.header.error_bound = -1e-4; }, "error bound");
  expectRefused ([] (Forgery& f) { f.header.error_bound = 1.0; }, "error bound");
  expectRefused ([] (Forgery& f) { f.header.diagonal = nan_value; }, "diagonal");
  expectRefused ([] (Forgery& f) { f.header.diagonal = -f.header.diagonal; }, "diagonal");
  expectRefused ([] (Forgery& f) { f.header.diagonal *= 2.0; }, "diagonal");
  expectRefused ([] (Forgery& f) { std::swap (f.header.box_min, f.header.box_max); }, "box");
  expectRefused ([] (Forgery& f) { f.header.box_max.x () = nan_value; }, "box");
  expectRefused ([] (Forgery& f) { f.header.input_points = 3; }, "input points");
  // Unknown flags: no writer sets them, so the header is patched and its CRC made right.
  auto bytes = Forgery ().bytes ();
  bytes[6] = 1;
  fixHeaderCrc (bytes);
  std::string error;
  EXPECT_FALSE (readsWhole (bytes, error));
  EXPECT_NE (error.find ("flags"), std::string::npos) << error;
}

TEST (ContainerChecks, BoxesOfWidthZeroOverlappingOrOutOfOrderAreRefused)
{
  expectRefused ([] (Forgery& f) { f.tiles[1].entry.box.max.x () = f.tiles[1].entry.box.min.x (); }, "wider than 0");
  expectRefused ([] (Forgery& f) { f.tiles[2].entry.box.max.y () = f.tiles[2].entry.box.min.y (); }, "wider than 0");
  expectRefused ([] (Forgery& f) { f.tiles[1].entry.box = f.tiles[0].entry.box; }, "not after");
  expectRefused ([] (Forgery& f) { std::swap (f.tiles[0].entry.box, f.tiles[1].entry.box); }, "not after");
  // Tile 1 grown over half of tile 0 (x from 10.5): the interiors meet.
  expectRefused ([] (Forgery& f) { f.tiles[1].entry.box.min.x () = 10.5; }, "overlap");
  // Tile 2 grown down into tile 0 (its lower corner still after tile 1's).
  expectRefused ([] (Forgery& f) { f.tiles[2].entry.box.min.y () = 10.5; }, "overlap");
  // Boxes that share an edge (the format's grid) and boxes apart both read.
  for (const double gap : {0.0, 0.25})
  {
    Forgery f;
    f.tiles[1].entry.box.min.x () += gap;
    f.tiles[3].entry.box.min.x () += gap;
    std::string error;
    EXPECT_TRUE (readsWhole (f.bytes (), error)) << error;
  }
}

TEST (ContainerChecks, ImpossibleEntryValuesAreRefusedByName)
{
  expectRefused ([] (Forgery& f) { std::swap (f.tiles[2].entry.z_min, f.tiles[2].entry.z_max); }, "z range");
  expectRefused ([] (Forgery& f) { f.tiles[2].entry.z_max = 5.0; }, "z range");
  expectRefused ([] (Forgery& f) { f.tiles[2].entry.z_min = nan_value; }, "z range");
  expectRefused ([] (Forgery& f) { f.tiles[1].entry.input_points = 0; }, "own");
  expectRefused ([] (Forgery& f) { f.tiles[1].entry.halo_points = 401; }, "halo points");
  expectRefused ([] (Forgery& f) { f.tiles[3].entry.levels.clear (); }, "levels");
  expectRefused ([] (Forgery& f) { f.tiles[3].entry.levels.resize (18, f.tiles[3].entry.levels.back ()); }, "levels");
  expectRefused ([] (Forgery& f) { f.tiles[0].entry.levels[1].spacing = nan_value; }, "spacing");
  expectRefused ([] (Forgery& f) { f.tiles[0].entry.levels[2].spacing = 0.3; }, "spacing");
  expectRefused ([] (Forgery& f) { f.tiles[0].entry.levels[1].prefix_bytes = 40; }, "level 1");
  // The tiles own more points than the header has.
  expectRefused ([] (Forgery& f) { f.tiles[3].entry.input_points = 150; }, "own 450");
}

TEST (ContainerChecks, StreamOffsetsThatPointBackwardsOrOverlapAreRefused)
{
  // Version 2 holds every stream's absolute offset (u64 after the z range and the two counts): tile
  // 1's patched to tile 0's, then to one byte before its own, each entry's CRC made right again.
  const Forgery f;
  const auto sound = f.bytes (2);
  ContainerReader probe;
  std::string error;
  ASSERT_TRUE (probe.open (bufferBytes (sound), sound.size (), error)) << error;
  const std::uint64_t entry = probe.index ().entry_offsets[1], entry_end = probe.index ().entry_offsets[2];
  std::uint64_t offset = 0;
  std::memcpy (&offset, sound.data () + entry + 32, 8);
  for (const std::uint64_t forged : {offset - 100, offset - 1, std::uint64_t (container_header_bytes)})
  {
    SCOPED_TRACE (forged);
    auto bytes = sound;
    std::memcpy (bytes.data () + entry + 32, &forged, 8);
    const std::uint32_t crc = detail::crc32 (bytes.data () + entry, entry_end - entry - 4);
    std::memcpy (bytes.data () + entry_end - 4, &crc, 4);
    EXPECT_FALSE (readsWhole (bytes, error));
    EXPECT_NE (error.find ("stream"), std::string::npos) << error;
    // Read one entry at a time (as a region reader does), tile 1 after tile 0 is refused too.
    ContainerReader reader;
    ASSERT_TRUE (reader.open (bufferBytes (bytes), bytes.size (), error)) << error;
    EXPECT_TRUE (reader.readEntry (0, error)) << error;
    EXPECT_FALSE (reader.readEntry (1, error));
    EXPECT_FALSE (reader.readEntry (1, error)) << "refused again, not taken as read";
  }
  // Bytes after the last stream: the streams do not add up to the container.
  auto longer = sound;
  longer.push_back (0);
  EXPECT_FALSE (readsWhole (longer, error));
  EXPECT_NE (error.find ("streams end at byte"), std::string::npos) << error;
}

namespace {

/** A flat square of \a n uniform random points, [x0, x0 + side]^2 at z = 0. */
pcl::PointCloud<pcl::PointXYZ>
flatSquare (std::size_t n, double x0, double side, unsigned seed)
{
  std::mt19937 rng (seed);
  std::uniform_real_distribution<double> u (0.0, side);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (std::size_t i = 0; i < n; ++i)
    cloud.push_back (pcl::PointXYZ (float (x0 + u (rng)), float (x0 + u (rng)), 0.0f));
  return cloud;
}

} // namespace

TEST (ContainerChecks, ADecodedTileMatchesItsEntryAndACutOrForgedOneDoesNot)
{
  const auto cloud = flatSquare (3000, 0.0, 1.0, 7);
  TilePlan plan;
  TilingOptions tiling;
  tiling.tile_size = 2.0;
  std::string error;
  ASSERT_TRUE (planTiles (cloud, tiling, plan, error)) << error;
  ASSERT_EQ (plan.boxes.size (), 1u);
  std::vector<std::vector<std::uint32_t>> own, halo;
  tileMembers (cloud, plan, own, halo);
  EncodedTile tile;
  ASSERT_TRUE (encodeTile (cloud, plan, 0, own[0], halo[0], std::sqrt (2.0), EncoderOptions (), tile, error)) << error;
  const TileEntry& e = tile.entry;
  ASSERT_GE (e.levels.size (), 2u);
  for (std::size_t k = 0; k < e.levels.size (); ++k)
  {
    SCOPED_TRACE (k);
    DecoderOptions options;
    options.max_level = static_cast<int> (k);
    refine::Hierarchy hierarchy;
    CodecStatistics s;
    ASSERT_TRUE (decodePointSet (tile.stream.data (), e.levels[k].prefix_bytes, options, hierarchy, s, error));
    EXPECT_TRUE (matchesEntry (e, 0, k, s, error)) << error;
    // The prefix one byte short (a forged level size, or a chunk longer than it says) reads as a cut.
    ASSERT_TRUE (decodePointSet (tile.stream.data (), e.levels[k].prefix_bytes - 1, options, hierarchy, s, error) ||
                 k == 0);
    if (k > 0)
    {
      EXPECT_FALSE (matchesEntry (e, 0, k, s, error));
      EXPECT_NE (error.find ("levels where its entry names"), std::string::npos) << error;
    }
  }
  // The whole stream described, against an entry whose level 1 is a byte longer.
  StreamHeader header;
  CodecStatistics s;
  ASSERT_TRUE (describeStream (tile.stream.data (), tile.stream.size (), header, s, error)) << error;
  EXPECT_TRUE (matchesEntry (e, 0, e.levels.size () - 1, s, error)) << error;
  TileEntry forged = e;
  forged.levels[1].prefix_bytes += 1;
  EXPECT_FALSE (matchesEntry (forged, 0, e.levels.size () - 1, s, error));
  EXPECT_NE (error.find ("level 1"), std::string::npos) << error;
  // An entry that names fewer levels than the stream holds (its last ones' bytes moved to the trailing
  // bytes) would decode fewer points: refused at its last level.
  forged = e;
  forged.levels.pop_back ();
  DecoderOptions options;
  options.max_level = static_cast<int> (forged.levels.size () - 1);
  refine::Hierarchy hierarchy;
  ASSERT_TRUE (decodePointSet (tile.stream.data (), forged.levels.back ().prefix_bytes, options, hierarchy, s, error));
  EXPECT_FALSE (matchesEntry (forged, 0, forged.levels.size () - 1, s, error));
  EXPECT_NE (error.find ("levels where its entry names"), std::string::npos) << error;
}

TEST (ContainerChecks, ASmallFlatTileIsCodedAtAFinerBase)
{
  // 110 points of a flat square 0.146 wide, of a cloud of 5,000 over the unit square: the default
  // base set (about 7 points) is too sparse to give the levels a width.
  const auto cloud = flatSquare (110, 0.0, 0.146, 1);
  TilePlan plan;
  plan.boxes.resize (1);
  plan.boxes[0].min = Eigen::Vector2d (0.0, 0.0);
  plan.boxes[0].max = Eigen::Vector2d (0.05, 0.05);
  plan.halo = 0.096;
  linkNeighbours (plan);
  std::vector<std::vector<std::uint32_t>> own, halo;
  tileMembers (cloud, plan, own, halo);
  ASSERT_GT (own[0].size (), 0u);
  EncodedTile tile;
  std::string error;
  ASSERT_TRUE (encodeTile (cloud, plan, 0, own[0], halo[0], std::sqrt (2.0), EncoderOptions (), tile, error)) << error;
  EXPECT_GE (tile.entry.levels.size (), 2u) << "the tile is refined, not only its base set";
  EXPECT_GT (tile.entry.levels.back ().points, 0u);
  // A cloud without extent has no diagonal to take the error bound from: named, not "got 0".
  EXPECT_FALSE (encodeTile (cloud, plan, 0, own[0], halo[0], 0.0, EncoderOptions (), tile, error));
  EXPECT_NE (error.find ("no extent"), std::string::npos) << error;
}

TEST (ContainerChecks, PlansHaveNoBoxOfWidthZeroAndGridCellsShareTheirEdges)
{
  // A wall along x (every y equal), and points on the edge of a split: budget boxes of width > 0.
  pcl::PointCloud<pcl::PointXYZ> wall;
  for (int i = 0; i < 4000; ++i)
    wall.push_back (pcl::PointXYZ (float (i % 2000) * 0.001f, 5.0f, float (i / 2000) * 0.001f));
  for (int i = 0; i < 3000; ++i)
    wall.push_back (pcl::PointXYZ (1.999f, 5.0f, 0.0f));
  TilingOptions budget;
  budget.tile_points = 1000;
  TilePlan plan;
  std::string error;
  ASSERT_TRUE (planTiles (wall, budget, plan, error)) << error;
  ASSERT_GT (plan.boxes.size (), 4u);
  for (const auto& box : plan.boxes)
    EXPECT_TRUE ((box.max.array () > box.min.array ()).all ())
      << box.min.transpose () << " .. " << box.max.transpose ();
  // Grid cells of a side that is not a binary fraction: neighbours share their edges bit for bit.
  TileGrid grid;
  ASSERT_TRUE (tileGrid (Eigen::Vector2d (0.000221, 0.000234), Eigen::Vector2d (1, 1), 0.05, grid, error));
  for (std::uint64_t c = 0; c + 1 < grid.columns * grid.rows; ++c)
  {
    const TileBox a = grid.boxOf (c), right = grid.boxOf (c + 1), up = grid.boxOf (c + grid.columns);
    if ((c + 1) % grid.columns != 0)
    {
      ASSERT_EQ (a.max.x (), right.min.x ()) << "cell " << c;
    }
    ASSERT_EQ (a.max.y (), up.min.y ()) << "cell " << c;
  }
}
