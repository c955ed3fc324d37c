// SPDX-License-Identifier: BSD-3-Clause
#include "tiles.h"

#include "checks.h"
#include "stages.h"

#include <pcl_ppss/codec/tile_binning.h>
#include <pcl_ppss/codec/tile_container.h>
#include <pcl_ppss/common/limits.h>
#include <pcl_ppss/io/cloud_chunks.h>
#include <pcl_ppss/io/cloud_reader.h>
#include <pcl_ppss/io/container_header.h>

#include <pybind11/stl.h>

#include <numeric>
#include <stdexcept>

namespace pcl_ppss {
namespace python {

namespace {

codec::TilePlan
planOf (const py::array_t<double>& boxes, double halo)
{
  if (boxes.ndim () != 2 || boxes.shape (1) != 4)
    throw py::value_error ("boxes: expected a (T, 4) array of min x, min y, max x, max y");
  codec::TilePlan plan;
  plan.halo = halo;
  const auto view = boxes.unchecked<2> ();
  for (py::ssize_t t = 0; t < boxes.shape (0); ++t)
  {
    codec::TileBox box;
    box.min = Eigen::Vector2d (view (t, 0), view (t, 1));
    box.max = Eigen::Vector2d (view (t, 2), view (t, 3));
    plan.boxes.push_back (box);
  }
  codec::linkNeighbours (plan);
  return plan;
}

py::array_t<double>
boxesArray (const codec::TilePlan& plan)
{
  py::array_t<double> boxes ({static_cast<py::ssize_t> (plan.boxes.size ()), py::ssize_t{4}});
  auto view = boxes.mutable_unchecked<2> ();
  for (std::size_t t = 0; t < plan.boxes.size (); ++t)
  {
    const auto k = static_cast<py::ssize_t> (t);
    view (k, 0) = plan.boxes[t].min.x (), view (k, 1) = plan.boxes[t].min.y ();
    view (k, 2) = plan.boxes[t].max.x (), view (k, 3) = plan.boxes[t].max.y ();
  }
  return boxes;
}

py::array_t<float>
pointsArray (const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  py::array_t<float> out ({static_cast<py::ssize_t> (cloud.size ()), py::ssize_t{3}});
  auto view = out.mutable_unchecked<2> ();
  for (std::size_t k = 0; k < cloud.size (); ++k)
    for (int a = 0; a < 3; ++a)
      view (static_cast<py::ssize_t> (k), a) = cloud[k].data[a];
  return out;
}

/** The BinnedTiles that loadTile needs (the plan and the directory) from bin_tiles's dict. */
codec::BinnedTiles
binnedOf (const py::dict& binned)
{
  codec::BinnedTiles b;
  b.plan = planOf (binned["boxes"].cast<py::array_t<double>> (), binned["halo"].cast<double> ());
  b.directory = binned["directory"].cast<std::string> ();
  b.own_count = binned["own_count"].cast<std::vector<std::uint64_t>> ();
  if (b.own_count.size () != b.plan.boxes.size ())
    throw py::value_error ("binned: own_count and boxes differ in length");
  return b;
}

py::array_t<std::int64_t>
indexArray (const std::vector<std::uint32_t>& indices)
{
  py::array_t<std::int64_t> out (static_cast<py::ssize_t> (indices.size ()));
  for (std::size_t k = 0; k < indices.size (); ++k)
    out.mutable_at (static_cast<py::ssize_t> (k)) = indices[k];
  return out;
}

py::dict
entryDict (const codec::TileEntry& e)
{
  py::list levels;
  for (const auto& l : e.levels)
    levels.append (py::make_tuple (l.prefix_bytes, l.points, l.spacing));
  py::dict d;
  d["box"] = py::make_tuple (e.box.min.x (), e.box.min.y (), e.box.max.x (), e.box.max.y ());
  d["z_range"] = py::make_tuple (e.z_min, e.z_max);
  d["input_points"] = e.input_points;
  d["halo_points"] = e.halo_points;
  d["levels"] = levels;
  return d;
}

codec::EncodedTile
tileOf (const py::handle& item)
{
  const auto pair = item.cast<py::tuple> ();
  const auto d = pair[0].cast<py::dict> ();
  codec::EncodedTile tile;
  const auto box = d["box"].cast<std::array<double, 4>> ();
  const auto z = d["z_range"].cast<std::array<double, 2>> ();
  tile.entry.box.min = Eigen::Vector2d (box[0], box[1]);
  tile.entry.box.max = Eigen::Vector2d (box[2], box[3]);
  tile.entry.z_min = z[0];
  tile.entry.z_max = z[1];
  tile.entry.input_points = d["input_points"].cast<std::uint64_t> ();
  tile.entry.halo_points = d["halo_points"].cast<std::uint64_t> ();
  for (const auto& level : d["levels"].cast<py::list> ())
  {
    const auto l = level.cast<std::tuple<std::uint64_t, std::uint64_t, double>> ();
    tile.entry.levels.push_back ({std::get<0> (l), std::get<1> (l), std::get<2> (l)});
  }
  const std::string_view stream = pair[1].cast<py::bytes> ();
  tile.stream.assign (stream.begin (), stream.end ());
  tile.entry.size = tile.stream.size ();
  return tile;
}

/** Adds the box and diagonal of a container header (io::containerHeader) to \a d: box_min, box_max,
 * diagonal. */
void
addExtent (const codec::ContainerIndex& header, py::dict& d)
{
  d["box_min"] = py::make_tuple (header.box_min.x (), header.box_min.y (), header.box_min.z ());
  d["box_max"] = py::make_tuple (header.box_max.x (), header.box_max.y (), header.box_max.z ());
  d["diagonal"] = header.diagonal;
}

} // namespace

py::array_t<float>
readCloud (const std::string& path)
{
  pcl::PointCloud<pcl::PointXYZ> cloud;
  std::size_t non_finite = 0;
  std::string error;
  if (!io::loadCloud (path, cloud, non_finite, error))
    throw std::runtime_error (error);
  return pointsArray (cloud);
}

py::dict
tilePlan (const PointArray& points, double tile_size, std::size_t tile_points, double halo)
{
  const auto cloud = toCloud (points, "points");
  codec::TilingOptions options;
  options.tile_size = tile_size;
  options.tile_points = tile_points;
  options.halo = halo;
  codec::TilePlan plan;
  std::string error;
  if (!codec::planTiles (*cloud, options, plan, error))
    throw py::value_error (error);
  py::dict out;
  out["boxes"] = boxesArray (plan);
  out["halo"] = plan.halo;
  return out;
}

py::dict
binTiles (const std::vector<std::string>& paths, double tile_size, double halo, const std::string& directory)
{
  if (paths.empty () || !(tile_size > 0.0))
    throw py::value_error ("bin_tiles: needs input paths and a tile size > 0");
  io::FileChunks chunks (paths);
  codec::BinnedTiles binned;
  std::string error;
  bool ok;
  {
    py::gil_scoped_release release;
    const QuietConsole quiet;
    ok = codec::binTiles (chunks, tile_size, halo, directory, binned, error);
  }
  if (!ok)
    throw std::runtime_error (error);
  const codec::ContainerIndex header = io::containerHeader (binned, 0.0); // the error bound is encode's
  py::dict out;
  out["boxes"] = boxesArray (binned.plan);
  out["halo"] = header.halo;
  out["own_count"] = binned.own_count;
  out["directory"] = binned.directory;
  addExtent (header, out);
  out["input_points"] = header.input_points;
  out["streamed"] = chunks.streamed ();
  return out;
}

py::tuple
loadTile (const py::dict& binned, std::uint32_t tile)
{
  const codec::BinnedTiles b = binnedOf (binned);
  if (tile >= b.plan.boxes.size ())
    throw py::value_error ("tile out of range");
  pcl::PointCloud<pcl::PointXYZ> points;
  std::size_t own_count = 0;
  std::string error;
  bool ok;
  {
    py::gil_scoped_release release;
    ok = codec::loadTile (b, tile, points, own_count, error);
  }
  if (!ok)
    throw std::runtime_error (error);
  return py::make_tuple (pointsArray (points), own_count);
}

void
removeTileFiles (const py::dict& binned)
{
  codec::removeTileFiles (binnedOf (binned));
}

py::list
tileMembers (const PointArray& points, const py::array_t<double>& boxes, double halo)
{
  const auto cloud = toCloud (points, "points");
  const codec::TilePlan plan = planOf (boxes, halo);
  std::vector<std::vector<std::uint32_t>> own, halos;
  codec::tileMembers (*cloud, plan, own, halos);
  py::list out;
  for (std::size_t t = 0; t < own.size (); ++t)
    out.append (py::make_tuple (indexArray (own[t]), indexArray (halos[t])));
  return out;
}

py::tuple
encodeTile (const PointArray& points, std::size_t own_count, const py::array_t<double>& boxes, double halo,
            std::uint32_t tile, double diagonal, double error, int levels, long long threads)
{
  checkThreads (threads);
  raiseIfError (levelsError ("levels", levels, -1, max_encode_levels));
  const auto cloud = toCloud (points, "points");
  const codec::TilePlan plan = planOf (boxes, halo);
  if (tile >= plan.boxes.size () || own_count > cloud->size ())
    throw py::value_error ("tile or own_count out of range");
  codec::EncoderOptions options;
  options.error_bound = error;
  options.levels = levels;
  options.threads = threads;
  codec::EncodedTile encoded;
  std::string message;
  bool ok;
  {
    py::gil_scoped_release release;
    ok = codec::encodeTile (*cloud, own_count, plan, tile, diagonal, options, encoded, message);
  }
  if (!ok)
    throw std::runtime_error (message);
  return py::make_tuple (entryDict (encoded.entry),
                         py::bytes (reinterpret_cast<const char*> (encoded.stream.data ()), encoded.stream.size ()));
}

py::dict
containerHeader (const PointArray& points, double error, double halo)
{
  const auto cloud = toCloud (points, "points");
  if (cloud->empty ())
    throw py::value_error ("points: the cloud is empty");
  const codec::ContainerIndex index = io::containerHeader (*cloud, error, halo);
  py::dict header;
  addExtent (index, header);
  header["error_bound"] = index.error_bound;
  header["halo"] = index.halo;
  header["input_points"] = index.input_points;
  return header;
}

py::bytes
writeContainer (const py::dict& header, const py::list& tiles)
{
  codec::ContainerIndex index;
  const auto lo = header["box_min"].cast<std::array<double, 3>> ();
  const auto hi = header["box_max"].cast<std::array<double, 3>> ();
  codec::setExtent (index, Eigen::Vector3d (lo[0], lo[1], lo[2]), Eigen::Vector3d (hi[0], hi[1], hi[2]),
                    header["input_points"].cast<std::uint64_t> ());
  index.error_bound = header["error_bound"].cast<double> ();
  index.halo = header["halo"].cast<double> ();
  std::vector<codec::EncodedTile> encoded;
  for (const auto& item : tiles)
    encoded.push_back (tileOf (item));
  const auto bytes = codec::writeContainer (index, encoded);
  return py::bytes (reinterpret_cast<const char*> (bytes.data ()), bytes.size ());
}

void
defineTiles (py::module_& m)
{
  m.def ("read_cloud", &readCloud, py::arg ("path"),
         "The finite x, y, z of a .pcd or .ply file: (N, 3) float32, read as the tools read it (RuntimeError "
         "on a file they refuse).");
  m.def ("tile_plan", &tilePlan, py::arg ("points"), py::kw_only (), py::arg ("tile_size") = 0.0,
         py::arg ("tile_points") = std::size_t{0}, py::arg ("halo") = 0.0,
         "Tiles in x and y (one of tile_size and tile_points): a dict of boxes (T, 4) and halo.");
  m.def ("tile_members", &tileMembers, py::arg ("points"), py::arg ("boxes"), py::arg ("halo"),
         "For every tile of a plan, (own, halo): index arrays into points.");
  m.def ("encode_tile", &encodeTile, py::arg ("points"), py::arg ("own_count"), py::arg ("boxes"), py::arg ("halo"),
         py::arg ("tile"), py::arg ("diagonal"), py::kw_only (), py::arg ("error") = 1e-4, py::arg ("levels") = -1,
         py::arg ("threads") = 0LL,
         "One tile's stream: points holds its own points, then its halo's; (entry dict, stream bytes).");
  m.def ("bin_tiles", &binTiles, py::arg ("paths"), py::arg ("tile_size"), py::arg ("halo") = 0.0,
         py::arg ("directory"),
         "Out of core: the binary PCD/PLY files at paths (one cloud), read in chunks and binned into one scratch "
         "file per square tile of side tile_size in directory (which must exist); halo 0 derives it. Returns "
         "boxes, halo, own_count, directory, box_min, box_max, diagonal, input_points and streamed.");
  m.def ("load_tile", &loadTile, py::arg ("binned"), py::arg ("tile"),
         "Tile tile's own points, then its halo's, from bin_tiles's scratch files: (points (N, 3) float32, "
         "own_count), as tile_members selects them.");
  m.def ("remove_tile_files", &removeTileFiles, py::arg ("binned"), "Removes bin_tiles's scratch files.");
  m.def ("container_header", &containerHeader, py::arg ("points"), py::arg ("error"), py::arg ("halo"),
         "The header of a container of points (box, diagonal, error bound, halo, point count), as a dict.");
  m.def ("write_container", &writeContainer, py::arg ("header"), py::arg ("tiles"),
         "A .ppsst container: header (box_min, box_max, error_bound, halo, input_points) and encode_tile's "
         "results in plan order.");
}

} // namespace python
} // namespace pcl_ppss
