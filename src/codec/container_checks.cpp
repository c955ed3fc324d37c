// SPDX-License-Identifier: BSD-3-Clause
// The range checks of a tiled container's header, directory and entries (docs/FORMAT.md, "Tiled
// container", "Checks"): a reader refuses a value no writer writes, whatever its CRC says.
#include <pcl_ppss/codec/detail/container_index.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace codec {
namespace detail {

namespace {

/** Boxes may overlap by this much of their coordinates' magnitude (rounding), not more. */
constexpr double box_slack = 1e-12;

/** \a v as text, NaN and infinities included. */
std::string
text (double v)
{
  char out[32];
  std::snprintf (out, sizeof out, "%.17g", v);
  return out;
}

/** "tile t's box [x0 y0]..[x1 y1]". */
std::string
boxText (const ContainerIndex& index, std::uint32_t t)
{
  const TileBox& b = index.tiles[t].box;
  return "tile " + std::to_string (t) + "'s box [" + text (b.min.x ()) + " " + text (b.min.y ()) + "]..[" +
         text (b.max.x ()) + " " + text (b.max.y ()) + "]";
}

bool
refuse (std::string& error, const std::string& message)
{
  error = message;
  return false;
}

/** Whether tile \a t's box is finite, of positive width and height, and after tile t - 1's in the
 * tiles' order (their lower corners by y, then x). */
bool
checkBox (const ContainerIndex& index, std::uint32_t t, std::string& error)
{
  const TileBox& b = index.tiles[t].box;
  if (!b.min.allFinite () || !b.max.allFinite () || !(b.min.x () < b.max.x ()) || !(b.min.y () < b.max.y ()))
    return refuse (error, "the container's directory: " + boxText (index, t) + " is not finite or not wider than 0");
  if (t == 0)
    return true;
  const TileBox& a = index.tiles[t - 1].box;
  if (a.min.y () < b.min.y () || (a.min.y () == b.min.y () && a.min.x () < b.min.x ()))
    return true;
  return refuse (error, "the container's directory: " + boxText (index, t) + " is not after " + boxText (index, t - 1) +
                          " (tiles are in order of their lower corner, y then x)");
}

} // namespace

bool
checkHeaderFields (const ContainerIndex& index, std::uint16_t flags, std::string& error)
{
  const std::string where = "the container's header: ";
  if (flags != 0)
    return refuse (error, where + "unknown flags " + std::to_string (flags) + " (0 is the only value)");
  if (!(index.error_bound > 0.0 && index.error_bound < 1.0))
    return refuse (error, where + "its error bound " + text (index.error_bound) + " is not in (0, 1)");
  if (!index.box_min.allFinite () || !index.box_max.allFinite () ||
      (index.box_min.array () > index.box_max.array ()).any ())
    return refuse (error, where + "its box [" + text (index.box_min.x ()) + " " + text (index.box_min.y ()) + " " +
                            text (index.box_min.z ()) + "]..[" + text (index.box_max.x ()) + " " +
                            text (index.box_max.y ()) + " " + text (index.box_max.z ()) +
                            "] is not finite or inverted");
  const double d = (index.box_max - index.box_min).norm ();
  if (!(index.diagonal > 0.0) || !(std::abs (index.diagonal - d) <= 1e-9 * d))
    return refuse (error, where + "its diagonal " + text (index.diagonal) + " is not its box's (" + text (d) + ")");
  if (!std::isfinite (index.halo) || !(index.halo >= 0.0))
    return refuse (error, where + "its halo " + text (index.halo) + " is not a width");
  if (index.tile_count == 0 || index.input_points < index.tile_count)
    return refuse (error, where + std::to_string (index.tile_count) + " tiles of " +
                            std::to_string (index.input_points) +
                            " input points (every tile owns at least one; there is at least one tile)");
  return true;
}

bool
checkTileBoxes (const ContainerIndex& index, std::string& error)
{
  for (std::uint32_t t = 0; t < index.tiles.size (); ++t)
    if (!checkBox (index, t, error))
      return false;
  // Interiors disjoint (boxes may share an edge, FORMAT.md "Ownership"): a sweep in x, the boxes that
  // span the sweep's x kept by their min y; each one added is compared with its neighbours in y.
  struct Event
  {
    double x;
    bool add;
    std::uint32_t t;
  };
  // Each box shrunk by a rounding's slack first: grids written before their cells shared their
  // edges bit for bit overlap by an ulp or so.
  std::vector<TileBox> inner (index.tiles.size ());
  std::vector<Event> events;
  for (std::uint32_t t = 0; t < index.tiles.size (); ++t)
  {
    const TileBox& b = index.tiles[t].box;
    const Eigen::Vector2d slack = box_slack * b.min.cwiseAbs ().cwiseMax (b.max.cwiseAbs ());
    inner[t].min = b.min + slack;
    inner[t].max = b.max - slack;
    if (!(inner[t].min.array () < inner[t].max.array ()).all ())
      return refuse (error, "the container's directory: " + boxText (index, t) + " is narrower than its rounding");
    events.push_back ({inner[t].min.x (), true, t});
    events.push_back ({inner[t].max.x (), false, t});
  }
  std::sort (events.begin (), events.end (), [] (const Event& a, const Event& b) {
    return a.x < b.x || (a.x == b.x && (a.add < b.add || (a.add == b.add && a.t < b.t))); // ends first
  });
  std::map<double, std::uint32_t> spans; // min y -> tile, the boxes that span the sweep's x
  for (const Event& e : events)
  {
    const TileBox& b = inner[e.t];
    if (!e.add)
    {
      spans.erase (b.min.y ());
      continue;
    }
    const auto next = spans.lower_bound (b.min.y ());
    std::uint32_t other = e.t;
    if (next != spans.end () && next->first < b.max.y ())
      other = next->second;
    else if (next != spans.begin () && inner[std::prev (next)->second].max.y () > b.min.y ())
      other = std::prev (next)->second;
    if (other != e.t)
      return refuse (error, "the container's directory: " + boxText (index, std::min (other, e.t)) + " and " +
                              boxText (index, std::max (other, e.t)) + " overlap (tiles are disjoint)");
    spans.emplace (b.min.y (), e.t);
  }
  return true;
}

bool
checkTileEntry (const ContainerIndex& index, std::uint32_t t, std::uint64_t streams_begin, std::string& error)
{
  const TileEntry& e = index.tiles[t];
  const std::string where = "the entry of tile " + std::to_string (t) + ": ";
  // The z range as written (binary32, rounded outwards) within the header's box, a binary32 step wider.
  const double lo = std::nextafter (static_cast<float> (index.box_min.z ()), -std::numeric_limits<float>::infinity ());
  const double hi = std::nextafter (static_cast<float> (index.box_max.z ()), std::numeric_limits<float>::infinity ());
  if (!(e.z_min <= e.z_max) || !(e.z_min >= lo) || !(e.z_max <= hi))
    return refuse (error, where + "its z range " + text (e.z_min) + ".." + text (e.z_max) +
                            " is inverted or outside the container's box");
  if (e.input_points == 0 || e.input_points > index.input_points || e.halo_points > index.input_points)
    return refuse (error, where + std::to_string (e.input_points) + " own and " + std::to_string (e.halo_points) +
                            " halo points (a tile owns 1 to the container's " + std::to_string (index.input_points) +
                            ")");
  if (e.levels.empty () || e.levels.size () > 17)
    return refuse (error, where + std::to_string (e.levels.size ()) + " levels (1 to 17: the base set and 0..16)");
  for (std::size_t k = 0; k < e.levels.size (); ++k)
  {
    const TileLevel& l = e.levels[k];
    const TileLevel* before = k > 0 ? &e.levels[k - 1] : nullptr;
    const bool grows =
      before ? l.prefix_bytes > before->prefix_bytes && l.points >= before->points && l.spacing <= before->spacing
             : l.prefix_bytes > 0;
    if (!grows || !std::isfinite (l.spacing) || !(l.spacing >= 0.0))
      return refuse (error, where + "level " + std::to_string (k) + " (" + std::to_string (l.prefix_bytes) +
                              " bytes, " + std::to_string (l.points) + " points, spacing " + text (l.spacing) +
                              ") does not follow the level before (bytes grow, points do not shrink, spacing does not "
                              "grow)");
  }
  if (e.offset < streams_begin)
    return refuse (error, where + "its stream's offset " + std::to_string (e.offset) +
                            " points before the end of the entries (" + std::to_string (streams_begin) + ")");
  return true;
}

bool
checkStreamsAddUp (const ContainerIndex& index, std::uint64_t streams_begin, std::uint64_t container_size,
                   std::string& error)
{
  std::uint64_t end = streams_begin, owned = 0;
  for (std::uint32_t t = 0; t < index.tiles.size (); ++t)
  {
    const TileEntry& e = index.tiles[t];
    if (e.offset != end)
      return refuse (error, "the entry of tile " + std::to_string (t) + ": its stream starts at byte " +
                              std::to_string (e.offset) + ", the one before ends at " + std::to_string (end) +
                              " (the streams follow each other in tile order)");
    end = e.offset + e.size;
    owned += e.input_points;
  }
  if (end != container_size)
    return refuse (error, "the container's streams end at byte " + std::to_string (end) + " of its " +
                            std::to_string (container_size));
  if (owned > index.input_points)
    return refuse (error, "the container's tiles own " + std::to_string (owned) + " input points, its header has " +
                            std::to_string (index.input_points));
  return true;
}

bool
streamsInOrder (const ContainerIndex& index, std::uint32_t a, std::uint32_t b, std::string& error)
{
  const TileEntry &first = index.tiles[a], &second = index.tiles[b];
  if (first.offset + first.size <= second.offset)
    return true;
  return refuse (error, "the entries of tiles " + std::to_string (a) + " and " + std::to_string (b) +
                          ": their streams overlap or are out of tile order");
}

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
