// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/detail/byte_io.h>
#include <pcl_ppss/codec/detail/container_index.h>
#include <pcl_ppss/codec/tile_container.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

namespace pcl_ppss {
namespace codec {

namespace {

constexpr char container_signature[4] = {'P', 'P', 'S', 'T'};

/** The 3D box diagonal of \a cloud. */
double
diagonalOf (const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  Eigen::Vector3d lo = Eigen::Vector3d::Constant (std::numeric_limits<double>::max ());
  Eigen::Vector3d hi = -lo;
  for (const auto& p : cloud)
  {
    lo = lo.cwiseMin (p.getVector3fMap ().cast<double> ());
    hi = hi.cwiseMax (p.getVector3fMap ().cast<double> ());
  }
  return (hi - lo).norm ();
}

/** The level table of an encoded tile: prefix bytes, own points and spacing of every level. */
std::vector<TileLevel>
levelTable (const TilePlan& plan, std::uint32_t t, const refine::Hierarchy& reconstruction, const CodecStatistics& s)
{
  std::vector<TileLevel> levels (s.levels.size () + 1);
  levels[0].prefix_bytes = s.header_bytes + s.base_bytes + s.spacing_bytes + s.base_attribute_bytes;
  for (std::size_t k = 1; k < levels.size (); ++k)
    levels[k].prefix_bytes = levels[k - 1].prefix_bytes + s.levels[k - 1].bytes + s.levels[k - 1].attribute_bytes;
  const auto owned = ownedPoints (plan, t, reconstruction, reconstruction.points.size ());
  for (std::size_t k = 0; k < levels.size (); ++k)
  {
    const std::size_t end = reconstruction.prefixSize (static_cast<int> (k));
    levels[k].points =
      static_cast<std::uint64_t> (std::lower_bound (owned.begin (), owned.end (), end) - owned.begin ());
    const double spacing = s.levels.empty () ? 0.0 : k == 0 ? 1.6 * s.levels[0].rho : 0.8 * s.levels[k - 1].rho;
    levels[k].spacing = static_cast<float> (spacing); // as the index holds it (binary32)
  }
  return levels;
}

/** \a error without the remedies that name options a tile's encoder does not have (ppss_encode's
 * -rho and -base_width); its -error, which ppss_tile_encode has too, by that name alone. */
std::string
withoutAdvice (std::string error)
{
  if (const auto at = error.rfind ("; give "); at != std::string::npos)
    error.erase (at);
  if (const auto at = error.find ("ppss_encode -error"); at != std::string::npos)
    error.erase (at, std::string ("ppss_encode ").size ());
  return error;
}

/** encodePointSet of a tile's points; where the codec refuses them (a small tile, whose base set at
 * the default scale is too sparse to give the levels a width), again at base scales halved up to
 * tile_finer_base_steps times. The error is the first attempt's. */
bool
encodeAtFinerBase (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& points, const EncoderOptions& options,
                   std::vector<std::uint8_t>& stream, refine::Hierarchy& reconstruction, CodecStatistics& statistics,
                   std::string& error)
{
  if (encodePointSet (points, options, stream, reconstruction, statistics, error))
    return true;
  const std::string first = withoutAdvice (error);
  EncoderOptions finer = options;
  finer.base_scale = options.base_scale > 0.0 ? options.base_scale : 1.0;
  for (int step = 0; step < tile_finer_base_steps && error.find ("cancel") == std::string::npos; ++step)
  {
    finer.base_scale *= 0.5;
    if (encodePointSet (points, finer, stream, reconstruction, statistics, error))
      return true;
  }
  error = first;
  return false;
}

} // namespace

void
CloudExtent::add (const pcl::PointCloud<pcl::PointXYZ>& chunk)
{
  for (const auto& p : chunk)
    if (std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z))
    {
      min = min.cwiseMin (p.getVector3fMap ());
      max = max.cwiseMax (p.getVector3fMap ());
    }
  points += chunk.size ();
}

void
setExtent (ContainerIndex& header, const Eigen::Vector3d& box_min, const Eigen::Vector3d& box_max,
           std::uint64_t input_points)
{
  header.box_min = box_min;
  header.box_max = box_max;
  header.diagonal = (box_max - box_min).norm ();
  header.input_points = input_points;
}

void
setExtent (ContainerIndex& header, const CloudExtent& extent)
{
  if ((extent.min.array () > extent.max.array ()).any ())
    setExtent (header, Eigen::Vector3d::Zero (), Eigen::Vector3d::Zero (), extent.points);
  else
    setExtent (header, extent.min.cast<double> (), extent.max.cast<double> (), extent.points);
}

TilePlan
ContainerIndex::plan () const
{
  TilePlan p;
  p.halo = halo;
  for (const auto& tile : tiles)
    p.boxes.push_back (tile.box);
  linkNeighbours (p);
  return p;
}

bool
matchesEntry (const TileEntry& e, std::uint32_t t, std::size_t level, const CodecStatistics& s, std::string& error)
{
  const std::string tile = "tile " + std::to_string (t) + ": ";
  if (level >= e.levels.size ())
  {
    error = tile + "its entry has no level " + std::to_string (level);
    return false;
  }
  // The entry's last level is the stream's last: fewer levels named would decode fewer points in silence.
  const bool last = level + 1 == e.levels.size ();
  if (s.truncated || s.levels.size () != level || (last && s.levels_in_stream != static_cast<int> (level)))
  {
    error = tile + "its stream decodes to " + std::to_string (s.levels.size ()) + " of its " +
            std::to_string (s.levels_in_stream) + " levels where its entry names " + std::to_string (level) + " of " +
            std::to_string (e.levels.size () - 1) + " (a chunk's length or the entry's level table is corrupt)";
    return false;
  }
  std::uint64_t prefix = s.header_bytes + s.base_bytes + s.spacing_bytes + s.base_attribute_bytes;
  for (std::size_t k = 0; k <= level; ++k)
  {
    if (k > 0)
      prefix += s.levels[k - 1].bytes + s.levels[k - 1].attribute_bytes;
    if (prefix != e.levels[k].prefix_bytes)
    {
      error = tile + "level " + std::to_string (k) + " ends at byte " + std::to_string (prefix) +
              " of its stream, its entry says " + std::to_string (e.levels[k].prefix_bytes) + " (corrupt)";
      return false;
    }
  }
  return true;
}

std::vector<std::uint32_t>
ownedPoints (const TilePlan& plan, std::uint32_t t, const refine::Hierarchy& hierarchy, std::size_t count)
{
  std::vector<std::uint32_t> owned;
  const std::size_t n = std::min (count, hierarchy.points.size ());
  for (std::size_t i = 0; i < n; ++i)
  {
    const auto& p = hierarchy.points[i];
    if (plan.boxes[t].distance (p.x, p.y) <= plan.halo && ownerOf (plan, t, p.x, p.y) == t)
      owned.push_back (static_cast<std::uint32_t> (i));
  }
  return owned;
}

bool
encodeTile (const pcl::PointCloud<pcl::PointXYZ>& cloud, const TilePlan& plan, std::uint32_t t,
            const std::vector<std::uint32_t>& own, const std::vector<std::uint32_t>& halo, double diagonal,
            const EncoderOptions& options, EncodedTile& tile, std::string& error)
{
  auto points = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  points->reserve (own.size () + halo.size ());
  tile.entry = TileEntry ();
  tile.entry.box = plan.boxes[t];
  tile.entry.z_min = std::numeric_limits<double>::max ();
  tile.entry.z_max = std::numeric_limits<double>::lowest ();
  for (const std::uint32_t i : own)
  {
    points->push_back (cloud[i]);
    tile.entry.z_min = std::min (tile.entry.z_min, double (cloud[i].z));
    tile.entry.z_max = std::max (tile.entry.z_max, double (cloud[i].z));
  }
  for (const std::uint32_t i : halo)
    points->push_back (cloud[i]);
  tile.entry.input_points = own.size ();
  tile.entry.halo_points = halo.size ();
  if (!(diagonal > 0.0) || !std::isfinite (diagonal))
  {
    error = "the cloud has no extent (all its points are equal): there is no surface to code";
    return false;
  }
  // One absolute bound for every tile: e relative to the whole cloud's diagonal.
  EncoderOptions o = options;
  o.refine_region = RefineRegion{plan.boxes[t].min, plan.boxes[t].max, region_margin_over_rho};
  const double scale = diagonal / std::max (diagonalOf (*points), 1e-300);
  o.error_bound = std::min (0.5, options.error_bound * scale);
  o.base_error_bound = std::min (0.5, options.base_error_bound * scale);
  refine::Hierarchy reconstruction;
  CodecStatistics statistics;
  if (!encodeAtFinerBase (points, o, tile.stream, reconstruction, statistics, error))
  {
    error = "tile " + std::to_string (t) + " (" + std::to_string (own.size ()) + " own and " +
            std::to_string (halo.size ()) + " halo points): " + error;
    return false;
  }
  tile.entry.size = tile.stream.size ();
  tile.entry.levels = levelTable (plan, t, reconstruction, statistics);
  return true;
}

bool
encodeTile (const pcl::PointCloud<pcl::PointXYZ>& points, std::size_t own_count, const TilePlan& plan, std::uint32_t t,
            double diagonal, const EncoderOptions& options, EncodedTile& tile, std::string& error)
{
  std::vector<std::uint32_t> own (std::min (own_count, points.size ())), halo (points.size () - own.size ());
  std::iota (own.begin (), own.end (), 0u);
  std::iota (halo.begin (), halo.end (), static_cast<std::uint32_t> (own.size ()));
  return encodeTile (points, plan, t, own, halo, diagonal, options, tile, error);
}

std::vector<std::uint8_t>
writeContainer (const ContainerIndex& header, const std::vector<EncodedTile>& tiles)
{
  std::uint64_t directory_size = 0;
  const std::vector<std::uint8_t> index = detail::writeIndex (tiles, header.version, directory_size);
  std::vector<std::uint8_t> out;
  out.reserve (container_header_bytes + index.size ());
  detail::ByteWriter h (out);
  for (const char c : container_signature)
    h.u8 (static_cast<std::uint8_t> (c));
  h.u16 (header.version);
  h.u16 (0);
  h.u32 (static_cast<std::uint32_t> (tiles.size ()));
  h.u64 (directory_size);
  h.u64 (header.input_points);
  for (const double v : {header.error_bound, header.diagonal, header.halo})
    h.f64 (v);
  for (int a = 0; a < 3; ++a)
    h.f64 (header.box_min[a]);
  for (int a = 0; a < 3; ++a)
    h.f64 (header.box_max[a]);
  h.u32 (detail::crc32 (out.data (), out.size ()));
  out.insert (out.end (), index.begin (), index.end ());
  for (const auto& tile : tiles)
    out.insert (out.end (), tile.stream.begin (), tile.stream.end ());
  return out;
}

bool
readContainerHeader (const std::uint8_t* data, std::size_t size, ContainerIndex& index, std::string& error)
{
  index = ContainerIndex ();
  if (size < container_header_bytes)
  {
    error = "truncated container: the file ends inside its header";
    return false;
  }
  if (std::memcmp (data, container_signature, 4) != 0)
  {
    error = "not a ppss container (no 'PPST' signature)";
    return false;
  }
  detail::ByteReader r (data + 4, container_header_bytes - 4);
  std::uint16_t flags = 0;
  std::uint32_t tiles = 0, crc = 0;
  r.u16 (index.version);
  r.u16 (flags);
  r.u32 (tiles);
  r.u64 (index.index_bytes);
  r.u64 (index.input_points);
  r.f64 (index.error_bound);
  r.f64 (index.diagonal);
  r.f64 (index.halo);
  for (int a = 0; a < 3; ++a)
    r.f64 (index.box_min[a]);
  for (int a = 0; a < 3; ++a)
    r.f64 (index.box_max[a]);
  r.u32 (crc);
  if (crc != detail::crc32 (data, container_header_bytes - 4))
  {
    error = "the container's header is corrupt (CRC-32 mismatch)";
    return false;
  }
  if (index.version < 1 || index.version > container_version)
  {
    error = "container version " + std::to_string (index.version) +
            " is not supported (this build reads versions 1 to " + std::to_string (container_version) + ")";
    return false;
  }
  if (!std::isfinite (index.halo) || !(index.halo >= 0.0))
  {
    error = "the container's halo is not a width (" + std::to_string (index.halo) + ")";
    return false;
  }
  index.tile_count = tiles;
  return detail::checkHeaderFields (index, flags, error);
}
} // namespace codec
} // namespace pcl_ppss
