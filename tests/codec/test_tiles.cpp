// SPDX-License-Identifier: BSD-3-Clause
// Tiles and the tiled container (codec/tiling.h, codec/tile_container.h): plans that partition the
// points, one owner for every place, seams without gap or overlap, prefixes that hold exactly their
// levels, and an index that round-trips and refuses damage.
#include <pcl_ppss/codec/detail/byte_io.h>
#include <pcl_ppss/codec/detail/stream_format.h>
#include <pcl_ppss/codec/container_reader.h>
#include <pcl_ppss/codec/tile_binning.h>
#include <pcl_ppss/codec/tile_container.h>

#include <pcl/common/common.h>
#include <pcl/kdtree/kdtree_flann.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>

#include <unistd.h>

using namespace pcl_ppss;
using namespace pcl_ppss::codec;

namespace {

/** A jittered grid of spacing \a step over [0, size]^2 on a gentle wave. */
pcl::PointCloud<pcl::PointXYZ>
wavyPlane (double size, double step, unsigned seed = 3)
{
  std::mt19937 rng (seed);
  std::uniform_real_distribution<double> jitter (-0.3 * step, 0.3 * step);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (double y = 0.0; y <= size; y += step)
    for (double x = 0.0; x <= size; x += step)
    {
      const double px = x + jitter (rng), py = y + jitter (rng);
      cloud.push_back (pcl::PointXYZ (float (px), float (py), float (0.05 * size * std::sin (3.0 * px / size))));
    }
  return cloud;
}

/** The owner of (x, y) over all tiles: the nearest box, ties to the lower index. */
std::uint32_t
globalOwner (const TilePlan& plan, double x, double y)
{
  std::uint32_t best = 0;
  for (std::uint32_t t = 1; t < plan.boxes.size (); ++t)
    if (plan.boxes[t].distance (x, y) < plan.boxes[best].distance (x, y))
      best = t;
  return best;
}

/** Every index in exactly one of \a own's lists. */
void
expectPartition (const std::vector<std::vector<std::uint32_t>>& own, std::size_t points)
{
  std::vector<int> count (points, 0);
  for (const auto& list : own)
    for (const auto i : list)
      ++count[i];
  EXPECT_TRUE (std::all_of (count.begin (), count.end (), [] (int c) { return c == 1; }));
}

} // namespace

TEST (Tiling, GridAndBudgetPlansPartitionThePoints)
{
  const auto cloud = wavyPlane (10.0, 0.1);
  TilePlan grid, budget;
  std::string error;
  TilingOptions by_size;
  by_size.tile_size = 3.0;
  ASSERT_TRUE (planTiles (cloud, by_size, grid, error)) << error;
  EXPECT_EQ (grid.boxes.size (), 16u); // ceil (10.x / 3) = 4 in x and in y
  TilingOptions by_count;
  by_count.tile_points = 2000;
  ASSERT_TRUE (planTiles (cloud, by_count, budget, error)) << error;
  for (const TilePlan* plan : {&grid, &budget})
  {
    std::vector<std::vector<std::uint32_t>> own, halo;
    tileMembers (cloud, *plan, own, halo);
    expectPartition (own, cloud.size ());
    for (std::size_t t = 0; t < own.size (); ++t)
      for (const auto i : halo[t])
      {
        ASSERT_LE (plan->boxes[t].distance (cloud[i].x, cloud[i].y), plan->halo);
        ASSERT_NE (globalOwner (*plan, cloud[i].x, cloud[i].y), t);
      }
  }
  std::vector<std::vector<std::uint32_t>> own, halo;
  tileMembers (cloud, budget, own, halo);
  for (const auto& list : own)
    EXPECT_LE (list.size (), 2000u);
  EXPECT_GE (budget.boxes.size (), cloud.size () / 2000);
}

TEST (Tiling, EveryTileNamesTheSameOwnerForEveryPlaceWithinItsHalo)
{
  const auto cloud = wavyPlane (10.0, 0.2);
  TilingOptions options;
  options.tile_points = 700;
  TilePlan plan;
  std::string error;
  ASSERT_TRUE (planTiles (cloud, options, plan, error)) << error;
  std::mt19937 rng (1);
  std::uniform_real_distribution<double> u (-1.0, 11.0);
  for (int k = 0; k < 20000; ++k)
  {
    const double x = u (rng), y = u (rng);
    const std::uint32_t owner = globalOwner (plan, x, y);
    for (std::uint32_t t = 0; t < plan.boxes.size (); ++t)
      if (plan.boxes[t].distance (x, y) <= plan.halo)
      {
        ASSERT_EQ (ownerOf (plan, t, x, y), owner) << x << " " << y << " from tile " << t;
      }
  }
}

TEST (Tiling, NeighboursAreExactlyTheBoxesWithinTwoHalos)
{
  // Boxes of a budget plan (uneven widths) and random boxes of every width, some far apart.
  const auto cloud = wavyPlane (10.0, 0.2);
  TilingOptions options;
  options.tile_points = 300;
  TilePlan budget, random;
  std::string error;
  ASSERT_TRUE (planTiles (cloud, options, budget, error)) << error;
  std::mt19937 rng (11);
  std::uniform_real_distribution<double> place (-50.0, 50.0), width (0.0, 8.0);
  for (int k = 0; k < 300; ++k)
  {
    const Eigen::Vector2d lo (place (rng), place (rng));
    random.boxes.push_back (TileBox{lo, lo + Eigen::Vector2d (width (rng), width (rng))});
  }
  random.halo = 1.5;
  linkNeighbours (random);
  for (const TilePlan* plan : {&budget, &random})
    for (std::uint32_t a = 0; a < plan->boxes.size (); ++a)
    {
      std::vector<std::uint32_t> expected;
      for (std::uint32_t b = 0; b < plan->boxes.size (); ++b)
      {
        const TileBox &p = plan->boxes[a], &q = plan->boxes[b];
        const double dx = std::max ({0.0, p.min.x () - q.max.x (), q.min.x () - p.max.x ()});
        const double dy = std::max ({0.0, p.min.y () - q.max.y (), q.min.y () - p.max.y ()});
        if (a != b && std::hypot (dx, dy) <= 2.0 * plan->halo)
          expected.push_back (b);
      }
      ASSERT_EQ (plan->neighbours[a], expected) << "tile " << a;
    }
}

TEST (Tiling, BadOptionsAreRefused)
{
  const auto cloud = wavyPlane (1.0, 0.1);
  TilePlan plan;
  std::string error;
  TilingOptions both;
  both.tile_size = 1.0;
  both.tile_points = 10;
  EXPECT_FALSE (planTiles (cloud, both, plan, error));
  EXPECT_FALSE (planTiles (cloud, TilingOptions (), plan, error));
  TilingOptions tiny;
  tiny.tile_size = 1e-9;
  EXPECT_FALSE (planTiles (cloud, tiny, plan, error));
  EXPECT_NE (error.find ("10^7"), std::string::npos) << error;
  EXPECT_FALSE (planTiles (pcl::PointCloud<pcl::PointXYZ> (), both, plan, error));
}

namespace {

struct TiledPlane
{
  pcl::PointCloud<pcl::PointXYZ> cloud;
  TilePlan plan;
  ContainerIndex header;
  std::vector<EncodedTile> tiles;
};

/** A 2 x 2 grid of tiles over a wavy plane, encoded. */
const TiledPlane&
tiledPlane ()
{
  static const TiledPlane tiled = [] {
    TiledPlane t;
    t.cloud = wavyPlane (4.0, 0.04);
    TilingOptions options;
    options.tile_size = 2.0001;
    std::string error;
    EXPECT_TRUE (planTiles (t.cloud, options, t.plan, error)) << error;
    std::vector<std::vector<std::uint32_t>> own, halo;
    tileMembers (t.cloud, t.plan, own, halo);
    CloudExtent extent;
    extent.add (t.cloud);
    setExtent (t.header, extent); // the box, its diagonal (about sqrt (32)) and the points
    t.header.error_bound = 1e-4;
    t.header.halo = t.plan.halo;
    EncoderOptions encoder;
    t.tiles.resize (t.plan.boxes.size ());
    for (std::uint32_t k = 0; k < t.tiles.size (); ++k)
      EXPECT_TRUE (encodeTile (t.cloud, t.plan, k, own[k], halo[k], t.header.diagonal, encoder, t.tiles[k], error))
        << error;
    return t;
  }();
  return tiled;
}

} // namespace

TEST (TileContainer, PrefixesHoldTheirLevelsAndOwnedCounts)
{
  const auto& tiled = tiledPlane ();
  ASSERT_EQ (tiled.tiles.size (), 4u);
  for (std::uint32_t t = 0; t < tiled.tiles.size (); ++t)
  {
    const auto& tile = tiled.tiles[t];
    ASSERT_GE (tile.entry.levels.size (), 2u);
    EXPECT_EQ (tile.entry.levels.back ().prefix_bytes, tile.stream.size ());
    for (std::size_t k = 0; k < tile.entry.levels.size (); ++k)
    {
      DecoderOptions options;
      refine::Hierarchy hierarchy;
      CodecStatistics statistics;
      std::string error;
      const std::size_t prefix = tile.entry.levels[k].prefix_bytes;
      ASSERT_TRUE (decodePointSet (tile.stream.data (), prefix, options, hierarchy, statistics, error)) << error;
      EXPECT_EQ (statistics.levels.size (), k) << "tile " << t;
      EXPECT_EQ (ownedPoints (tiled.plan, t, hierarchy, hierarchy.points.size ()).size (), tile.entry.levels[k].points);
      if (k > 0)
      {
        EXPECT_LT (tile.entry.levels[k].spacing, tile.entry.levels[k - 1].spacing);
      }
    }
  }
}

TEST (TileContainer, DecodedTilesMeetAtTheirSeamsWithoutGapOrOverlap)
{
  // The owned points of all tiles, at full depth: around the seams (x = 2, y = 2) as dense as away
  // from them, and no place of the plane far from every point.
  const auto& tiled = tiledPlane ();
  pcl::PointCloud<pcl::PointXYZ>::Ptr decoded (new pcl::PointCloud<pcl::PointXYZ>);
  for (std::uint32_t t = 0; t < tiled.tiles.size (); ++t)
  {
    refine::Hierarchy hierarchy;
    CodecStatistics statistics;
    std::string error;
    ASSERT_TRUE (decodePointSet (tiled.tiles[t].stream.data (), tiled.tiles[t].stream.size (), DecoderOptions (),
                                 hierarchy, statistics, error));
    for (const auto i : ownedPoints (tiled.plan, t, hierarchy, hierarchy.points.size ()))
      decoded->push_back (hierarchy.points[i]);
  }
  const auto count = [&] (double x0, double x1) {
    return std::count_if (decoded->begin (), decoded->end (),
                          [&] (const pcl::PointXYZ& p) { return p.x >= x0 && p.x < x1 && p.y > 0.5 && p.y < 3.5; });
  };
  const double seam = double (count (1.9, 2.1)), away = 0.5 * double (count (0.7, 0.8) + count (3.2, 3.3)) * 2.0;
  EXPECT_NEAR (seam / away, 1.0, 0.15) << seam << " points at the seam x = 2, " << away << " away from it";
  // Accuracy: the mean height error against the wave, within two halo widths of the seams (x = 2 or
  // y = 2) and away from them (and from the cloud's outer border).
  double near_sum = 0.0, far_sum = 0.0;
  std::size_t near_count = 0, far_count = 0;
  const double halo = tiled.plan.halo;
  for (const auto& p : *decoded)
  {
    if (p.x < 0.3 || p.x > 3.7 || p.y < 0.3 || p.y > 3.7)
      continue;
    const double error = std::abs (p.z - 0.05 * 4.0 * std::sin (3.0 * p.x / 4.0));
    const bool near = std::abs (p.x - 2.0) < 2.0 * halo || std::abs (p.y - 2.0) < 2.0 * halo;
    (near ? near_sum : far_sum) += error;
    ++(near ? near_count : far_count);
  }
  ASSERT_GT (far_count, 300u);
  EXPECT_LE (near_sum / double (near_count), 1.1 * far_sum / double (far_count) + 1e-5)
    << "mean error " << near_sum / double (near_count) << " near the seams, " << far_sum / double (far_count)
    << " away from them";
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (decoded);
  double worst = 0.0;
  for (double y = 0.2; y < 3.8; y += 0.013)
    for (double x = 1.8; x < 2.2; x += 0.013)
    {
      pcl::Indices k (1);
      std::vector<float> d2 (1);
      const float z = float (0.05 * 4.0 * std::sin (3.0 * x / 4.0));
      tree.nearestKSearch (pcl::PointXYZ (float (x), float (y), z), 1, k, d2);
      worst = std::max (worst, std::sqrt (double (d2[0])));
    }
  EXPECT_LT (worst, 1.5 * 0.04) << "a gap along the seam";
}

namespace {

/** The points of \a h at level >= 1 farther than \a margin from [lo, hi] in x or y, per level. */
std::vector<std::size_t>
pointsBeyond (const refine::Hierarchy& h, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
              const std::vector<double>& margins)
{
  std::vector<std::size_t> beyond (margins.size (), 0);
  for (std::size_t level = 1; level + 1 < h.level_offsets.size (); ++level)
    for (std::size_t k = h.level_offsets[level]; k < h.level_offsets[level + 1]; ++k)
    {
      const auto& p = h.points[k];
      const double m = margins[level - 1];
      if (lo.x () - p.x > m || p.x - hi.x () > m || lo.y () - p.y > m || p.y - hi.y () > m)
        ++beyond[level - 1];
    }
  return beyond;
}

std::size_t
pointsWithin (const refine::Hierarchy& h, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi)
{
  std::size_t n = 0;
  for (const auto& p : h.points)
    n += p.x >= lo.x () && p.x <= hi.x () && p.y >= lo.y () && p.y <= hi.y ();
  return n;
}

/** The wavy plane of the refine-region tests, coded plainly and with its left half as the refine
 * region (margin 2 rho). */
struct LeftHalfRegion
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> (wavyPlane (2.0, 0.02));
  Eigen::Vector2d lo = Eigen::Vector2d (0.0, 0.0), hi = Eigen::Vector2d (1.0, 2.0);
  EncoderOptions options; ///< the defaults, with the region once coded
  std::vector<std::uint8_t> regional;
  refine::Hierarchy everywhere, within; ///< the encoders' reconstructions, without and with the region
  CodecStatistics statistics;           ///< of the regional stream
};

/** Codes \a e's plane without and then with its region. */
bool
encodeLeftHalf (LeftHalfRegion& e, std::string& error)
{
  std::vector<std::uint8_t> plain;
  CodecStatistics plain_statistics;
  if (!encodePointSet (e.cloud, e.options, plain, e.everywhere, plain_statistics, error))
    return false;
  e.options.refine_region = RefineRegion{e.lo, e.hi, 2.0};
  return encodePointSet (e.cloud, e.options, e.regional, e.within, e.statistics, error);
}

} // namespace

TEST (TileContainer, ARefineRegionAddsLevelsOnlyNearItsBox)
{
  // The left half of a wavy plane as the region, margin 2 rho: no level point beyond 2 rho of the step
  // that added it (with a float's rounding), the same points as without the region well inside it,
  // fewer points in all, and the decoder repeats the encoder's reconstruction exactly.
  LeftHalfRegion e;
  std::string error;
  ASSERT_TRUE (encodeLeftHalf (e, error)) << error;
  StreamHeader header;
  std::size_t header_bytes = 0;
  ASSERT_EQ (detail::readHeader (e.regional.data (), e.regional.size (), header, header_bytes, error),
             detail::ReadStatus::Ok);
  ASSERT_TRUE (header.hasRefineRegion ());
  ASSERT_GE (header.schedule.size (), 2u);
  std::vector<double> margins;
  for (const auto& level : header.schedule)
    margins.push_back (2.0 * level.rho + 1e-6);
  for (const std::size_t n : pointsBeyond (e.within, e.lo, e.hi, margins))
    EXPECT_EQ (n, 0u);
  EXPECT_GT (pointsBeyond (e.everywhere, e.lo, e.hi, margins).back (), 1000u) << "the plain stream refines there";
  const Eigen::Vector2d inner_lo (0.0, 0.0), inner_hi (1.0 - 2.0 * header.schedule.front ().rho, 2.0);
  const double inside_plain = double (pointsWithin (e.everywhere, inner_lo, inner_hi));
  EXPECT_NEAR (double (pointsWithin (e.within, inner_lo, inner_hi)), inside_plain, 0.01 * inside_plain);
  EXPECT_LT (e.within.points.size (), 0.7 * e.everywhere.points.size ());
  refine::Hierarchy decoded;
  ASSERT_TRUE (decodePointSet (e.regional.data (), e.regional.size (), DecoderOptions (), decoded, e.statistics, error))
    << error;
  ASSERT_EQ (decoded.points.size (), e.within.points.size ());
  EXPECT_EQ (
    std::memcmp (decoded.points.data (), e.within.points.data (), decoded.points.size () * sizeof (pcl::PointXYZ)), 0);
  // Refused: an empty box, a margin beyond 64 rho, the uniform schedule.
  std::vector<std::uint8_t> stream;
  e.options.refine_region = RefineRegion{e.hi, e.lo, 2.0};
  EXPECT_FALSE (encodePointSet (e.cloud, e.options, stream, e.within, e.statistics, error));
  EXPECT_NE (error.find ("refine region"), std::string::npos) << error;
  e.options.refine_region = RefineRegion{e.lo, e.hi, 65.0};
  EXPECT_FALSE (encodePointSet (e.cloud, e.options, stream, e.within, e.statistics, error));
  e.options.refine_region = RefineRegion{e.lo, e.hi, 2.0};
  e.options.schedule = LevelSchedule::Uniform;
  EXPECT_FALSE (encodePointSet (e.cloud, e.options, stream, e.within, e.statistics, error));
}

TEST (TileContainer, ARefineRegionKeepsTheBaseSetWithinTheFirstStepsMargin)
{
  // The base set stops where the first step stops adding points (margin x rho_0, with the grid's
  // rounding), and still reaches past the box: the plain stream's base set goes on beyond.
  LeftHalfRegion e;
  std::string error;
  ASSERT_TRUE (encodeLeftHalf (e, error)) << error;
  const double rho0 = e.statistics.levels.front ().rho;
  const auto base_beyond = [&] (const refine::Hierarchy& h, double margin) {
    std::size_t n = 0;
    for (std::size_t k = 0; k < h.prefixSize (0); ++k)
      n += h.points[k].x - e.hi.x () > margin;
    return n;
  };
  const double rounding = e.statistics.grid_step;
  EXPECT_EQ (base_beyond (e.within, 2.0 * rho0 + rounding), 0u);
  EXPECT_GT (base_beyond (e.within, 0.0), 0u) << "no base point past the box's border";
  EXPECT_GT (base_beyond (e.everywhere, 2.0 * rho0 + rounding), 100u) << "the plain stream's base set goes on";
  EXPECT_LT (e.statistics.base_points, e.everywhere.prefixSize (0));
}

TEST (TileContainer, ExtentIsTheBoxOfTheFinitePointsWholeOrInChunks)
{
  const auto cloud = wavyPlane (4.0, 0.1, 5);
  Eigen::Vector4f lo, hi;
  pcl::getMinMax3D (cloud, lo, hi);
  CloudExtent whole, chunked;
  whole.add (cloud);
  for (std::size_t start = 0; start < cloud.size (); start += 333)
  {
    pcl::PointCloud<pcl::PointXYZ> chunk;
    for (std::size_t i = start; i < std::min (cloud.size (), start + 333); ++i)
      chunk.push_back (cloud[i]);
    chunked.add (chunk);
  }
  pcl::PointCloud<pcl::PointXYZ> odd;
  odd.push_back (pcl::PointXYZ (std::nanf (""), 1e30f, 0.0f));
  chunked.add (odd);
  ContainerIndex a, b;
  setExtent (a, whole);
  setExtent (b, chunked);
  EXPECT_EQ (a.box_min, lo.head<3> ().cast<double> ());
  EXPECT_EQ (a.box_max, hi.head<3> ().cast<double> ());
  EXPECT_EQ (a.diagonal, (a.box_max - a.box_min).norm ());
  EXPECT_EQ (a.input_points, cloud.size ());
  EXPECT_EQ (b.box_min, a.box_min) << "a non-finite point does not widen the box";
  EXPECT_EQ (b.box_max, a.box_max);
  EXPECT_EQ (b.diagonal, a.diagonal);
  EXPECT_EQ (b.input_points, cloud.size () + 1) << "but is counted";
  ContainerIndex none;
  setExtent (none, CloudExtent ());
  EXPECT_EQ (none.box_min, Eigen::Vector3d::Zero ());
  EXPECT_EQ (none.diagonal, 0.0);
}

namespace {

/** The container of \a tiles in version 1 (docs/FORMAT.md, "Version 1"): the header, one index of
 * whole entries under one CRC, the streams. Written here from the format's table, as the previous
 * release wrote it. */
std::vector<std::uint8_t>
versionOneContainer (const ContainerIndex& header, const std::vector<EncodedTile>& tiles)
{
  std::size_t index_bytes = 4;
  for (const auto& tile : tiles)
    index_bytes += 81 + 24 * tile.entry.levels.size ();
  std::vector<std::uint8_t> index;
  detail::ByteWriter w (index);
  std::uint64_t offset = container_header_bytes + index_bytes;
  for (const auto& tile : tiles)
  {
    const TileEntry& e = tile.entry;
    for (const double v : {e.box.min.x (), e.box.min.y (), e.box.max.x (), e.box.max.y (), e.z_min, e.z_max})
      w.f64 (v);
    for (const std::uint64_t v : {e.input_points, e.halo_points, offset, std::uint64_t (tile.stream.size ())})
      w.u64 (v);
    w.u8 (static_cast<std::uint8_t> (e.levels.size ()));
    for (const auto& l : e.levels)
    {
      w.u64 (l.prefix_bytes);
      w.u64 (l.points);
      w.f64 (l.spacing);
    }
    offset += tile.stream.size ();
  }
  w.u32 (detail::crc32 (index.data (), index.size ()));
  std::vector<std::uint8_t> out = writeContainer (header, tiles);
  out.resize (container_header_bytes);
  const std::uint16_t version = 1;
  const std::uint64_t size = index.size ();
  std::memcpy (out.data () + 4, &version, 2);
  std::memcpy (out.data () + 12, &size, 8);
  const std::uint32_t crc = detail::crc32 (out.data (), container_header_bytes - 4);
  std::memcpy (out.data () + container_header_bytes - 4, &crc, 4);
  out.insert (out.end (), index.begin (), index.end ());
  for (const auto& tile : tiles)
    out.insert (out.end (), tile.stream.begin (), tile.stream.end ());
  return out;
}

/** bufferBytes of \a bytes that adds the bytes it gives to \a count. */
ContainerReader::ReadBytes
countedBytes (const std::vector<std::uint8_t>& bytes, std::uint64_t& count)
{
  const auto inner = bufferBytes (bytes);
  return [inner, &count] (std::uint64_t offset, std::uint64_t size, std::vector<std::uint8_t>& out) {
    count += size;
    return inner (offset, size, out);
  };
}

/** \a read's fields past its byte range equal \a written's. */
void
expectSameEntry (const TileEntry& read, const TileEntry& written)
{
  EXPECT_EQ (read.box.min, written.box.min);
  EXPECT_EQ (read.box.max, written.box.max);
  EXPECT_EQ (read.z_min, written.z_min);
  EXPECT_EQ (read.z_max, written.z_max);
  EXPECT_EQ (read.input_points, written.input_points);
  EXPECT_EQ (read.halo_points, written.halo_points);
  ASSERT_EQ (read.levels.size (), written.levels.size ());
  for (std::size_t k = 0; k < read.levels.size (); ++k)
  {
    EXPECT_EQ (read.levels[k].prefix_bytes, written.levels[k].prefix_bytes);
    EXPECT_EQ (read.levels[k].points, written.levels[k].points);
    EXPECT_EQ (read.levels[k].spacing, written.levels[k].spacing);
  }
}

/** Whether a ContainerReader of \a bytes opens and reads every entry. */
bool
readsWhole (const std::vector<std::uint8_t>& bytes, std::size_t size, std::string& error)
{
  ContainerReader reader;
  return reader.open (bufferBytes (bytes), size, error) && reader.readEntries (error);
}

/** \a bytes with the header's tile count set to \a tiles (its CRC made right again). */
std::vector<std::uint8_t>
withTileCount (std::vector<std::uint8_t> bytes, std::uint32_t tiles)
{
  std::memcpy (bytes.data () + 8, &tiles, 4);
  const std::uint32_t crc = detail::crc32 (bytes.data (), container_header_bytes - 4);
  std::memcpy (bytes.data () + container_header_bytes - 4, &crc, 4);
  return bytes;
}

} // namespace

/** The container of \a tiled in format \a version. */
std::vector<std::uint8_t>
containerOfVersion (const TiledPlane& tiled, std::uint16_t version)
{
  ContainerIndex header = tiled.header;
  header.version = version;
  return writeContainer (header, tiled.tiles);
}

TEST (TileContainer, DirectoryAndEntriesRoundTripInVersionsTwoAndThree)
{
  const auto& tiled = tiledPlane ();
  for (const std::uint16_t version : {std::uint16_t (2), container_version})
  {
    SCOPED_TRACE (version);
    const auto bytes = containerOfVersion (tiled, version);
    ContainerReader reader;
    std::string error;
    ASSERT_TRUE (reader.open (bufferBytes (bytes), bytes.size (), error)) << error;
    const ContainerIndex& index = reader.index ();
    EXPECT_EQ (index.version, version);
    ASSERT_EQ (index.tiles.size (), tiled.tiles.size ());
    EXPECT_EQ (index.halo, tiled.plan.halo);
    EXPECT_EQ (index.input_points, tiled.cloud.size ());
    EXPECT_EQ (reader.plan ().neighbours, tiled.plan.neighbours);
    for (std::size_t t = 0; t < index.tiles.size (); ++t)
    {
      EXPECT_FALSE (index.tiles[t].loaded) << "open reads the directory only";
      EXPECT_EQ (index.tiles[t].box.min, tiled.plan.boxes[t].min);
      EXPECT_EQ (index.tiles[t].box.max, tiled.plan.boxes[t].max);
    }
    ASSERT_TRUE (reader.readEntries (error)) << error;
    for (std::size_t t = 0; t < index.tiles.size (); ++t)
    {
      const auto& e = index.tiles[t];
      expectSameEntry (e, tiled.tiles[t].entry);
      ASSERT_LE (e.offset + e.size, bytes.size ());
      EXPECT_EQ (e.size, tiled.tiles[t].stream.size ());
      EXPECT_TRUE (
        std::equal (tiled.tiles[t].stream.begin (), tiled.tiles[t].stream.end (), bytes.begin () + e.offset));
    }
    EXPECT_EQ (index.entry_offsets.back (), index.tiles[0].offset) << "the streams follow the entries";
  }
}

TEST (TileContainer, VersionThreeHoldsTheSameIndexInFewerBytes)
{
  const auto& tiled = tiledPlane ();
  const auto v2 = containerOfVersion (tiled, 2), v3 = containerOfVersion (tiled, 3);
  std::size_t streams = 0, levels = 0;
  for (const auto& tile : tiled.tiles)
  {
    streams += tile.stream.size ();
    levels += tile.entry.levels.size ();
  }
  const std::size_t index2 = v2.size () - streams, index3 = v3.size () - streams;
  // Version 2 spends 52 + 24 K bytes on an entry and 9 on a tile of the directory; version 3's
  // varints and binary32 take at most 40 + 14 K and 10 (the plane's counts are below 2^14).
  EXPECT_LE (index3, container_header_bytes + 40 * tiled.tiles.size () + 14 * levels + 13 + 16 * 8);
  EXPECT_LT (2 * (index3 - container_header_bytes), index2 - container_header_bytes)
    << "version 3's directory and entries are under half of version 2's";
  EXPECT_TRUE (std::equal (v3.end () - static_cast<std::ptrdiff_t> (streams), v3.end (),
                           v2.end () - static_cast<std::ptrdiff_t> (streams)))
    << "the same streams follow";
  // A z range that is not a binary32 is widened outwards, never narrowed.
  TiledPlane odd = tiled;
  odd.tiles[0].entry.z_min = 0.1;
  odd.tiles[0].entry.z_max = 0.3;
  odd.header.version = 3;
  setExtent (odd.header, odd.header.box_min.cwiseMin (Eigen::Vector3d (0, 0, 0.1)),
             odd.header.box_max.cwiseMax (Eigen::Vector3d (0, 0, 0.3)), odd.header.input_points); // holds it
  const auto bytes = writeContainer (odd.header, odd.tiles);
  ContainerReader reader;
  std::string error;
  ASSERT_TRUE (reader.open (bufferBytes (bytes), bytes.size (), error) && reader.readEntry (0, error)) << error;
  const TileEntry& e = reader.index ().tiles[0];
  EXPECT_LE (e.z_min, 0.1);
  EXPECT_GE (e.z_max, 0.3);
  EXPECT_LE (0.1 - e.z_min, std::ldexp (1.0, -27)) << "within a binary32 step of [1/16, 1/8)";
  EXPECT_LE (e.z_max - 0.3, std::ldexp (1.0, -25)) << "within a binary32 step of [1/4, 1/2)";
  // A level table that shrinks cannot be written.
  odd.tiles[0].entry.levels[1].prefix_bytes = odd.tiles[0].entry.levels[0].prefix_bytes - 1;
  EXPECT_THROW (writeContainer (odd.header, odd.tiles), std::invalid_argument);
  odd.header.version = 1;
  EXPECT_THROW (writeContainer (odd.header, tiled.tiles), std::invalid_argument) << "version 1 is read only";
}

/** Every way the directory or an entry of \a bytes (a container of \a tiled) may be damaged or forged
 * is refused. */
void
expectDamageRefused (const TiledPlane& tiled, const std::vector<std::uint8_t>& bytes)
{
  std::string error;
  ContainerReader probe;
  ASSERT_TRUE (probe.open (bufferBytes (bytes), bytes.size (), error)) << error;
  const std::uint64_t directory_end = probe.index ().entry_offsets.front ();
  const std::uint64_t second_entry = probe.index ().entry_offsets[1];
  const std::pair<std::uint64_t, const char*> flips[] = {{20, "corrupt"},
                                                         {container_header_bytes + 10, "corrupt"},
                                                         {directory_end + 5, "corrupt"},
                                                         {second_entry + 30, "corrupt"}};
  for (const auto& [at, word] : flips)
  {
    auto damaged = bytes;
    damaged[at] ^= 1;
    EXPECT_FALSE (readsWhole (damaged, damaged.size (), error)) << "a flip at byte " << at;
    EXPECT_NE (error.find (word), std::string::npos) << error;
  }
  // Every byte before the streams is under a CRC: any flip there is refused, never read as valid.
  for (std::uint64_t at = 0; at < probe.index ().entry_offsets.back (); ++at)
  {
    auto damaged = bytes;
    damaged[at] ^= 0x10;
    ASSERT_FALSE (readsWhole (damaged, damaged.size (), error)) << "a flip at byte " << at;
  }
  EXPECT_FALSE (readsWhole (bytes, 50, error));
  EXPECT_NE (error.find ("truncated"), std::string::npos) << error;
  EXPECT_FALSE (readsWhole (bytes, directory_end + 3, error)) << "cut inside the entries";
  EXPECT_FALSE (readsWhole (bytes, 500, error)) << "offsets beyond a 500-byte file";
  // A forged tile count (with a valid header CRC) is refused before anything is allocated for it.
  ContainerReader forged;
  const auto many = withTileCount (bytes, 0x7fffffffu);
  EXPECT_FALSE (forged.open (bufferBytes (many), many.size (), error));
  EXPECT_TRUE (forged.index ().tiles.empty ());
  const auto fewer = withTileCount (bytes, std::uint32_t (tiled.tiles.size () - 1));
  EXPECT_FALSE (readsWhole (fewer, fewer.size (), error));
  std::vector<std::uint8_t> stream_bytes (200, 0);
  std::memcpy (stream_bytes.data (), "PPSS", 4);
  EXPECT_FALSE (readsWhole (stream_bytes, stream_bytes.size (), error));
  EXPECT_NE (error.find ("not a ppss container"), std::string::npos) << error;
}

TEST (TileContainer, DamagedOrForgedIndexesAreRefused)
{
  const auto& tiled = tiledPlane ();
  for (const std::uint16_t version : {std::uint16_t (2), container_version})
  {
    SCOPED_TRACE (version);
    expectDamageRefused (tiled, containerOfVersion (tiled, version));
  }
}

TEST (TileContainer, VersionOneContainersReadAsTheNewest)
{
  const auto& tiled = tiledPlane ();
  const auto old_bytes = versionOneContainer (tiled.header, tiled.tiles);
  const auto bytes = writeContainer (tiled.header, tiled.tiles);
  ContainerReader old_reader, reader;
  std::string error;
  ASSERT_TRUE (old_reader.open (bufferBytes (old_bytes), old_bytes.size (), error)) << error;
  ASSERT_TRUE (reader.open (bufferBytes (bytes), bytes.size (), error) && reader.readEntries (error)) << error;
  EXPECT_EQ (old_reader.index ().version, 1);
  ASSERT_EQ (old_reader.index ().tiles.size (), tiled.tiles.size ());
  EXPECT_EQ (old_reader.plan ().neighbours, reader.plan ().neighbours);
  for (std::uint32_t t = 0; t < tiled.tiles.size (); ++t)
  {
    const auto& e = old_reader.index ().tiles[t];
    EXPECT_TRUE (e.loaded) << "version 1 reads every entry at once";
    expectSameEntry (e, reader.index ().tiles[t]);
    std::vector<std::uint8_t> old_prefix, prefix;
    const std::size_t last = e.levels.size () - 1;
    ASSERT_TRUE (old_reader.readPrefix (t, last, old_prefix, error) && reader.readPrefix (t, last, prefix, error))
      << error;
    EXPECT_EQ (old_prefix, prefix);
  }
  auto damaged = old_bytes;
  damaged[container_header_bytes + 10] ^= 1;
  EXPECT_FALSE (readsWhole (damaged, damaged.size (), error));
  EXPECT_NE (error.find ("corrupt"), std::string::npos) << error;
}

TEST (TileContainer, ARegionReadsTheDirectoryAndOnlyTheEntriesAndPrefixesItNeeds)
{
  const auto& tiled = tiledPlane ();
  const auto bytes = writeContainer (tiled.header, tiled.tiles);
  std::uint64_t count = 0;
  ContainerReader reader;
  std::string error;
  ASSERT_TRUE (reader.open (countedBytes (bytes, count), bytes.size (), error)) << error;
  const ContainerIndex& index = reader.index ();
  EXPECT_EQ (count, container_header_bytes + index.index_bytes);
  // Inside tile 0, within the halo of its neighbours (the seams at 2.0001) but owned by tile 0 alone.
  const double near_seam = 2.0001 - 0.5 * tiled.plan.halo;
  const Eigen::Vector3d lo (0.5, 0.5, -10.0), hi (near_seam, near_seam, 10.0);
  std::uint64_t expected = count;
  for (std::uint32_t t = 0; t < index.tiles.size (); ++t)
  {
    bool reached = false;
    ASSERT_TRUE (reader.reaches (t, lo, hi, reached, error)) << error;
    EXPECT_EQ (reached, t == 0) << "tile " << t;
    if (!reached)
      continue;
    std::vector<std::uint8_t> prefix;
    ASSERT_TRUE (reader.readPrefix (t, index.tiles[t].levels.size () - 1, prefix, error)) << error;
    expected += index.entry_offsets[t + 1] - index.entry_offsets[t] + prefix.size ();
  }
  EXPECT_EQ (count, expected);
  for (std::uint32_t t = 1; t < index.tiles.size (); ++t)
    EXPECT_FALSE (index.tiles[t].loaded) << "tile " << t << "'s entry was not needed";
  bool reached = true;
  ASSERT_TRUE (reader.reaches (0, Eigen::Vector3d (0.5, 0.5, 50.0), Eigen::Vector3d (1.0, 1.0, 60.0), reached, error));
  EXPECT_FALSE (reached) << "far above the tile's z range";
}

TEST (Tiling, ATileOwnsPartOfARegionExactlyWhenOneOfItsPlacesThereIsItsOwn)
{
  // Boxes on a lattice of 1/8, so that places on a lattice of 1/16 stand for every open cell, edge
  // and corner that the boxes' edges cut a region into: a grid of 4 x 4 unit cells, and an uneven
  // plan of boxes of other sizes.
  TilePlan grid, uneven;
  grid.halo = uneven.halo = 0.25;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i)
      grid.boxes.push_back (TileBox{Eigen::Vector2d (i, j), Eigen::Vector2d (i + 1, j + 1)});
  for (const auto& [x0, y0, x1, y1] : std::vector<std::array<double, 4>>{
         {0, 0, 1.5, 1.25}, {1.5, 0, 4, 1.25}, {0, 1.25, 2.25, 4}, {2.25, 1.25, 3.125, 4}, {3.125, 1.25, 4, 4}})
    uneven.boxes.push_back (TileBox{Eigen::Vector2d (x0, y0), Eigen::Vector2d (x1, y1)});
  linkNeighbours (grid);
  linkNeighbours (uneven);
  std::mt19937 rng (7);
  std::uniform_int_distribution<int> corner (0, 32);
  for (const TilePlan* plan : {&grid, &uneven})
    for (int q = 0; q < 300; ++q)
    {
      int a[2], b[2];
      for (int axis = 0; axis < 2; ++axis)
      {
        a[axis] = corner (rng);
        b[axis] = std::min (32, a[axis] + corner (rng) / 4);
      }
      const Eigen::Vector2d lo (a[0] / 8.0, a[1] / 8.0), hi (b[0] / 8.0, b[1] / 8.0);
      for (std::uint32_t t = 0; t < plan->boxes.size (); ++t)
      {
        bool owns = false;
        for (int y = 2 * a[1]; y <= 2 * b[1] && !owns; ++y)
          for (int x = 2 * a[0]; x <= 2 * b[0] && !owns; ++x)
            owns = plan->boxes[t].distance (x / 16.0, y / 16.0) <= plan->halo &&
                   globalOwner (*plan, x / 16.0, y / 16.0) == t;
        ASSERT_EQ (ownsPartOf (*plan, t, lo, hi), owns)
          << "tile " << t << ", region " << lo.transpose () << " .. " << hi.transpose ();
      }
    }
  // A square of 2 x 2 cells aligned with the grid: its 4 cells, and the 5 lower-index tiles that own
  // the places on its lower and left edges (ties go to the lower index); not the 16 within the halo.
  std::size_t read = 0;
  for (std::uint32_t t = 0; t < grid.boxes.size (); ++t)
    read += ownsPartOf (grid, t, Eigen::Vector2d (1, 1), Eigen::Vector2d (3, 3));
  EXPECT_EQ (read, 9u);
  EXPECT_TRUE (ownsPartOf (grid, 0, Eigen::Vector2d (-2, -2), Eigen::Vector2d (-0.1, -0.1)))
    << "places outside every box go to the nearest";
  EXPECT_FALSE (ownsPartOf (grid, 0, Eigen::Vector2d (-2, -2), Eigen::Vector2d (-0.3, -0.3))) << "beyond the halo";
}

namespace {

/** A cloud served in chunks of \a size points. */
class MemoryChunks : public PointChunks
{
public:
  MemoryChunks (const pcl::PointCloud<pcl::PointXYZ>& cloud, std::size_t size) : cloud_ (cloud), size_ (size) {}
  bool rewind (std::string&) override
  {
    next_ = 0;
    ++passes;
    return true;
  }
  bool next (pcl::PointCloud<pcl::PointXYZ>& chunk, std::string&) override
  {
    chunk.clear ();
    for (; next_ < cloud_.size () && chunk.size () < size_; ++next_)
      chunk.push_back (cloud_[next_]);
    return !chunk.empty ();
  }
  int passes = 0;

private:
  const pcl::PointCloud<pcl::PointXYZ>& cloud_;
  std::size_t size_, next_ = 0;
};

} // namespace

TEST (TileBinning, ScratchFilesHoldWhatTileMembersSelectsInTheSameOrder)
{
  const auto cloud = wavyPlane (10.0, 0.1, 8);
  TilingOptions options;
  options.tile_size = 3.0;
  TilePlan plan;
  std::string error;
  ASSERT_TRUE (planTiles (cloud, options, plan, error)) << error;
  std::vector<std::vector<std::uint32_t>> own, halo;
  tileMembers (cloud, plan, own, halo);

  char directory[] = "/tmp/ppss_binning_XXXXXX";
  ASSERT_NE (mkdtemp (directory), nullptr);
  MemoryChunks chunks (cloud, 777);
  BinnedTiles binned;
  ASSERT_TRUE (binTiles (chunks, options.tile_size, 0.0, directory, binned, error)) << error;
  EXPECT_EQ (chunks.passes, 3);
  EXPECT_EQ (binned.points, cloud.size ());
  EXPECT_EQ (binned.plan.halo, plan.halo) << "the same derived halo";
  ASSERT_EQ (binned.plan.boxes.size (), plan.boxes.size ());
  EXPECT_EQ (binned.plan.neighbours, plan.neighbours);
  for (std::uint32_t t = 0; t < plan.boxes.size (); ++t)
  {
    EXPECT_EQ (binned.plan.boxes[t].min, plan.boxes[t].min);
    pcl::PointCloud<pcl::PointXYZ> points;
    std::size_t own_count = 0;
    ASSERT_TRUE (loadTile (binned, t, points, own_count, error)) << error;
    ASSERT_EQ (own_count, own[t].size ());
    ASSERT_EQ (points.size (), own[t].size () + halo[t].size ());
    for (std::size_t k = 0; k < points.size (); ++k)
    {
      const auto i = k < own_count ? own[t][k] : halo[t][k - own_count];
      ASSERT_EQ (points[k].getVector3fMap (), cloud[i].getVector3fMap ()) << "tile " << t << ", point " << k;
    }
  }
  removeTileFiles (binned);
  EXPECT_EQ (rmdir (directory), 0) << "scratch files left behind";
  const pcl::PointCloud<pcl::PointXYZ> nothing;
  MemoryChunks empty (nothing, 10);
  EXPECT_FALSE (binTiles (empty, 1.0, 0.0, "/tmp", binned, error));
}
