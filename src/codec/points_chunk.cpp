// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/codec/depth_image_coder.h>
#include <pcl_ppss/codec/detail/byte_io.h>
#include <pcl_ppss/codec/detail/points_chunk.h>
#include <pcl_ppss/codec/detail/stream_format.h>
#include <pcl_ppss/common/detail/parallel_for.h>
#include <pcl_ppss/common/thread_count.h>
#include <pcl_ppss/mls/cell_grid.h>
#include <pcl_ppss/mls/point_normals.h>
#include <pcl_ppss/mls/point_spacing.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl_ppss {
namespace codec {
namespace detail {

namespace {

/** \brief The chunk's fields before the coded bytes (docs/FORMAT.md, "Points chunk"). */
struct PointsPayload
{
  std::uint8_t flags = 0;
  double step = 0.0;
  std::uint8_t depth = 0;
  std::uint64_t cells = 0, points = 0, off_surface = 0;
  const std::uint8_t* coded = nullptr;
  std::size_t coded_size = 0;
};

/** \brief Parses and validates a payload against its header: empty when it holds, else why not. */
std::string
parsePointsPayload (const std::uint8_t* payload, std::size_t size, const StreamHeader& header, PointsPayload& p,
                    QuantizationGrid& grid)
{
  ByteReader r (payload, size);
  if (!r.u8 (p.flags) || !r.f64 (p.step) || !r.u8 (p.depth) || !r.varint (p.cells) || !r.varint (p.points) ||
      !r.varint (p.off_surface))
    return "the points chunk is shorter than its fields";
  if ((p.flags & ~(points_counts_flag | points_image_flag)) != 0 || p.flags == (points_counts_flag | points_image_flag))
    return "points chunk flags " + std::to_string (p.flags) + " (bit 0 or bit 1)";
  const bool image = (p.flags & points_image_flag) != 0;
  std::string error;
  if (!(std::isfinite (p.step) && p.step > 0.0))
    return "points chunk: a grid step of " + std::to_string (p.step);
  if (!image && !pointsGridOf (header, p.step, grid, error))
    return "points chunk: " + error;
  if (grid.depth != p.depth)
    return "points chunk: grid depth " + std::to_string (p.depth) + " where its step and the box give " +
           std::to_string (grid.depth);
  if (image && p.cells != p.points)
    return "points chunk: a depth image of " + std::to_string (p.points) + " points in " + std::to_string (p.cells) +
           " cells";
  const std::uint64_t input = header.input_points;
  if (p.cells == 0 || p.cells > p.points || p.points > input || p.off_surface > input)
    return "points chunk: " + std::to_string (p.cells) + " cells and " + std::to_string (p.points) +
           " points for a cloud of " + std::to_string (input);
  if ((p.flags & points_counts_flag) == 0 && p.points != p.cells)
    return "points chunk: more points than cells without coded counts";
  p.coded = payload + r.position ();
  p.coded_size = r.remaining ();
  return {};
}

/** \brief The index of the surface point nearest to \a x within \a reach (grid order breaks ties),
 * or -1. */
std::ptrdiff_t
nearestOf (const mls::CellGrid& grid, const std::vector<Eigen::Vector3f>& positions, const Eigen::Vector3d& x,
           double reach, std::vector<std::uint32_t>& scratch)
{
  grid.gatherIndices (x, reach, scratch);
  std::ptrdiff_t best = -1;
  double best_d2 = std::numeric_limits<double>::infinity ();
  for (const std::uint32_t i : scratch)
  {
    const double d2 = (positions[i].cast<double> () - x).squaredNorm ();
    if (d2 < best_d2)
    {
      best_d2 = d2;
      best = static_cast<std::ptrdiff_t> (i);
    }
  }
  return best;
}

/** \brief The radius the points chunk first looks within for a surface point: h of the last level
 * (2 of its spacings at the default width), or a few base-grid steps when there is none. */
double
firstReachOf (const StreamHeader& header)
{
  return header.schedule.empty () ? 8.0 * header.grid_step : header.schedule.back ().h;
}

/** \brief The surface point nearest to \a x, the radius doubling from \a first up to \a last; -1 when
 * none is within \a last. */
std::ptrdiff_t
nearestGrowing (const mls::CellGrid& grid, const std::vector<Eigen::Vector3f>& positions, const Eigen::Vector3d& x,
                double first, double last, std::vector<std::uint32_t>& scratch)
{
  for (double r = first;; r = std::min (2.0 * r, last))
  {
    if (const std::ptrdiff_t j = nearestOf (grid, positions, x, r, scratch); j >= 0 || r >= last)
      return j;
  }
}

/** \brief Each point's nearest surface point and its normal (zero when none is within the box's
 * diagonal, and the index 0). */
void
transferNormals (const SurfaceHint& surface, const StreamHeader& header, unsigned int threads, DecodedPoints& out)
{
  const std::vector<Eigen::Vector3f>& points = out.positions;
  std::vector<Eigen::Vector3f>& normals = out.normals;
  normals.assign (points.size (), Eigen::Vector3f::Zero ());
  out.nearest.assign (points.size (), 0);
  const double first = firstReachOf (header);
  if (surface.positions.empty () || !(first > 0.0))
    return;
  const mls::CellGrid grid (surface.positions, first);
  const double last = std::max (header.diagonal (), first);
  pcl_ppss::detail::parallelFor<std::vector<std::uint32_t>> (
    0, points.size (), threadCount (threads), 1024, [&] (std::size_t i, std::vector<std::uint32_t>& scratch) {
      const Eigen::Vector3d x = points[i].cast<double> ();
      if (const std::ptrdiff_t j = nearestGrowing (grid, surface.positions, x, first, last, scratch); j >= 0)
      {
        normals[i] = surface.normals[static_cast<std::size_t> (j)];
        out.nearest[i] = static_cast<std::uint32_t> (j);
      }
    });
}

/** \brief Each point's normal from its own neighbours (mls::planeNormals within 2 of the points'
 * spacings, at least 6 of them), oriented along its nearest surface point's; that one's where fewer
 * are near (the surface is a preview, its normals coarse: docs/DESIGN.md 5.7). */
void
fitNormals (unsigned int threads, DecodedPoints& out)
{
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.reserve (out.positions.size ());
  for (const auto& p : out.positions)
    cloud.push_back (pcl::PointXYZ (p.x (), p.y (), p.z ()));
  const double radius = 2.0 * mls::estimatePointSpacing (cloud, threads);
  if (!(radius > 0.0))
    return;
  const mls::CellGrid grid (out.positions, radius);
  const std::vector<Eigen::Vector3f> fitted = mls::planeNormals (out.positions, grid, radius, 6, out.normals, threads);
  for (std::size_t i = 0; i < fitted.size (); ++i)
    if (!fitted[i].isZero ())
      out.normals[i] = fitted[i];
}

/** \brief The positions of a parsed points chunk \a p: its depth image (\a image, its positions moved
 * out), or its octree on \a grid with \a hint's contexts. */
bool
decodePointPositions (const PointsPayload& p, const QuantizationGrid& grid, const StreamHeader& header,
                      const SurfaceHint& hint, unsigned int threads, std::vector<Eigen::Vector3f>& positions,
                      DepthImagePoints& image, std::string& error)
{
  if ((p.flags & points_image_flag) != 0)
  {
    if (!decodeDepthImage (p.coded, p.coded_size, p.points, image, error))
      return false;
    if (image.positions.size () != p.points)
    {
      error = "the depth image holds " + std::to_string (image.positions.size ()) + " points, the chunk " +
              std::to_string (p.points);
      return false;
    }
    positions = std::move (image.positions);
    return true;
  }
  PointLayerOptions coder;
  coder.code_counts = (p.flags & points_counts_flag) != 0;
  coder.threads = threads;
  coder.adaptation = header.adaptation ();
  PointLayer layer;
  if (!decodePointLayer (p.coded, p.coded_size, grid, p.cells, p.points, hint, coder, layer, error))
    return false;
  positions = pointLayerPositions (layer);
  return true;
}

/** \brief fitNormals for a depth image's points: each point's neighbours are the decoded points within
 * twice the lattice stride in pixels and within 3 x that many pixels' footprint at its depth (a
 * depth discontinuity is not a neighbour), no search structure or spacing estimate needed. */
void
imageNormals (const DepthImagePoints& image, unsigned int threads, DecodedPoints& out)
{
  const int window = 2 * static_cast<int> (image.stride);
  const double focal = std::min (std::abs (image.model.fx), std::abs (image.model.fy));
  std::vector<double> radii (out.positions.size ());
  for (std::size_t i = 0; i < radii.size (); ++i)
    radii[i] = 3.0 * window * std::abs (double (out.positions[i].z ())) / focal;
  const std::vector<Eigen::Vector3f> fitted = mls::imagePlaneNormals (
    out.positions, image.pixels, image.width, image.height, window, radii, 6, out.normals, threads);
  for (std::size_t i = 0; i < fitted.size (); ++i)
    if (!fitted[i].isZero ())
      out.normals[i] = fitted[i];
}

} // namespace

SurfaceHint
surfaceHintOf (const refine::Hierarchy& surface)
{
  SurfaceHint hint;
  hint.positions.reserve (surface.points.size ());
  for (const auto& p : surface.points)
    hint.positions.push_back (p.getVector3fMap ());
  hint.normals = surface.normals;
  hint.normals.resize (hint.positions.size (), Eigen::Vector3f::Zero ());
  return hint;
}

bool
pointsGridOf (const StreamHeader& header, double step, QuantizationGrid& grid, std::string& error)
{
  return makeQuantizationGrid (header.box_min, header.box_max, step, grid, error);
}

namespace {

/** \brief The octree chunk's payload of \a points on \a grid against \a reconstruction (its counts
 * with keep_duplicates); \a count the points it decodes to, \a cells its occupied cells. */
std::vector<std::uint8_t>
octreePayload (const std::vector<Eigen::Vector3d>& points, const QuantizationGrid& grid,
               const refine::Hierarchy& reconstruction, const StreamHeader& header, const EncoderOptions& options,
               std::size_t off_surface, std::size_t& cells, std::size_t& count)
{
  const PointLayer layer = quantizePointLayer (points, grid);
  PointLayerOptions coder;
  coder.code_counts = options.keep_duplicates;
  coder.threads = options.threads;
  coder.adaptation = header.adaptation ();
  const std::vector<std::uint8_t> coded = encodePointLayer (layer, surfaceHintOf (reconstruction), coder);
  cells = layer.codes.size ();
  count = options.keep_duplicates ? layer.pointCount () : layer.codes.size ();
  std::vector<std::uint8_t> payload;
  ByteWriter w (payload);
  w.u8 (options.keep_duplicates ? points_counts_flag : 0);
  w.f64 (grid.step);
  w.u8 (static_cast<std::uint8_t> (grid.depth));
  w.varint (cells);
  w.varint (count);
  w.varint (off_surface);
  w.bytes (coded.data (), coded.size ());
  return payload;
}

/** \brief The depth image's payload of \a points (R's finite points, in R's order, at the pixels of
 * options.pixels), each within step / 2 of a decoded point, and the \a decoded points; empty where it
 * does not apply or cannot hold that bound. */
std::vector<std::uint8_t>
imagePayload (const std::vector<Eigen::Vector3d>& points, const EncoderOptions& options, double step,
              std::size_t off_surface, std::size_t& decoded)
{
  if (!options.pixels || options.keep_duplicates || options.point_step > 0.0 ||
      options.pixels->pixels.size () != points.size ())
    return {};
  std::vector<Eigen::Vector3f> positions;
  positions.reserve (points.size ());
  for (const auto& p : points)
    positions.push_back (p.cast<float> ());
  std::vector<std::uint8_t> coded;
  std::string why;
  if (!encodeDepthImage (positions, *options.pixels, 0.5 * step, coded, decoded, why))
    return {};
  std::vector<std::uint8_t> payload;
  ByteWriter w (payload);
  w.u8 (points_image_flag);
  w.f64 (step);
  w.u8 (0);
  w.varint (decoded);
  w.varint (decoded);
  w.varint (off_surface);
  w.bytes (coded.data (), coded.size ());
  return payload;
}

} // namespace

bool
appendPointsChunk (const pcl::PointCloud<pcl::PointXYZ>& reference, const refine::Hierarchy& reconstruction,
                   const StreamHeader& header, const EncoderOptions& options, double step, std::size_t off_surface,
                   std::vector<std::uint8_t>& stream, CodecStatistics& statistics, std::string& error)
{
  QuantizationGrid grid;
  if (!pointsGridOf (header, step, grid, error))
  {
    error = "the points grid: " + error;
    return false;
  }
  std::vector<Eigen::Vector3d> points;
  points.reserve (reference.size ());
  for (const auto& p : reference)
    if (std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z))
      points.push_back (p.getVector3fMap ().cast<double> ());
  std::size_t cells = 0, count = 0;
  std::vector<std::uint8_t> payload =
    octreePayload (points, grid, reconstruction, header, options, off_surface, cells, count);
  std::size_t decoded = 0;
  std::vector<std::uint8_t> image = imagePayload (points, options, grid.step, off_surface, decoded);
  statistics.points_image = !image.empty () && image.size () < payload.size ();
  if (statistics.points_image)
  {
    payload.swap (image);
    cells = count = decoded;
  }
  const std::size_t before = stream.size ();
  writeChunk (points_chunk_tag, payload, stream);
  statistics.points_bytes = stream.size () - before;
  statistics.points_cells = cells;
  statistics.points_count = count;
  statistics.point_step = grid.step;
  return true;
}

refine::AttributeTable
rowsAt (const refine::AttributeTable& table, const std::vector<std::uint32_t>& indices)
{
  refine::AttributeTable rows;
  rows.channels = table.channels;
  rows.values.reserve (indices.size () * table.channels);
  for (const std::uint32_t i : indices)
    rows.values.insert (rows.values.end (), table.row (i), table.row (i) + table.channels);
  return rows;
}

ReadStatus
describePointsChunk (const std::uint8_t* data, std::size_t size, std::size_t position, const StreamHeader& header,
                     CodecStatistics& statistics, std::string& error)
{
  const std::size_t start = position;
  const std::uint8_t* payload = nullptr;
  std::size_t payload_size = 0;
  const ReadStatus status = readChunk (data, size, position, points_chunk_tag, payload, payload_size, error);
  if (status != ReadStatus::Ok)
    return status;
  PointsPayload p;
  QuantizationGrid grid;
  if (error = parsePointsPayload (payload, payload_size, header, p, grid); !error.empty ())
    return ReadStatus::Invalid;
  statistics.points_bytes = position - start;
  statistics.points_cells = p.cells;
  statistics.points_count = p.points;
  statistics.off_surface_points = p.off_surface;
  statistics.point_step = p.step;
  statistics.points_image = (p.flags & points_image_flag) != 0;
  return ReadStatus::Ok;
}

bool
readPointsChunk (const std::uint8_t* data, std::size_t size, std::size_t position, const StreamHeader& header,
                 const refine::Hierarchy& surface, std::size_t max_points, unsigned int threads, DecodedPoints& points,
                 CodecStatistics& statistics, std::string& error)
{
  points = DecodedPoints ();
  const ReadStatus status = describePointsChunk (data, size, position, header, statistics, error);
  if (status == ReadStatus::Truncated)
  {
    error.clear ();
    statistics.truncated = true;
    return true;
  }
  if (status == ReadStatus::Invalid)
  {
    error = "points chunk: " + error;
    return false;
  }
  if (statistics.points_count > max_points)
  {
    error = "the points chunk announces " + std::to_string (statistics.points_count) + " points (limit " +
            std::to_string (max_points) + ")";
    return false;
  }
  const std::uint8_t* payload = nullptr;
  std::size_t payload_size = 0;
  readChunk (data, size, position, points_chunk_tag, payload, payload_size, error);
  PointsPayload p;
  QuantizationGrid grid;
  parsePointsPayload (payload, payload_size, header, p, grid);
  const SurfaceHint hint = surfaceHintOf (surface);
  DepthImagePoints image;
  if (!decodePointPositions (p, grid, header, hint, threads, points.positions, image, error))
  {
    error = "points chunk: " + error;
    return false;
  }
  transferNormals (hint, header, threads, points);
  if ((p.flags & points_image_flag) != 0)
    imageNormals (image, threads, points);
  else
    fitNormals (threads, points);
  points.present = true;
  statistics.total_bytes += statistics.points_bytes;
  return true;
}

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
