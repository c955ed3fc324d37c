// SPDX-License-Identifier: BSD-3-Clause
// Colour in the .ppss stream (format 4): bits per point of the attribute chunks and the luma PSNR of
// the decoded colours against the input (eval::attributePsnr, symmetric), at a few colour bounds,
// next to the "ceiling": the input's colours moved to the decoded points by nearest neighbour.
//
//   attribute_bench [CLOUD.pcd] [-error e] [-levels L] [-write STREAM]
//
// CLOUD (default data/rgbd_learn10.pcd) needs rgb or rgba; without it, a colour ramp over the box is
// used. NaN points are dropped. -write saves the stream of the first bound (a fuzz seed).
#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/eval/attribute_psnr.h>

#include <pcl/common/common.h>
#include <pcl/io/pcd_io.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#ifndef PCL_PPSS_BENCH_DATA_DIR
#define PCL_PPSS_BENCH_DATA_DIR "data"
#endif

namespace {

using namespace pcl_ppss;

struct Input
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  refine::AttributeTable colour;
};

/** The finite points of \a path and their colours (a ramp over the box when the file has none). */
bool
load (const std::string& path, Input& input)
{
  pcl::PointCloud<pcl::PointXYZRGBA> raw;
  if (pcl::io::loadPCDFile (path, raw) < 0)
    return false;
  pcl::PCLPointCloud2 blob;
  pcl::io::loadPCDFile (path, blob);
  bool has_rgb = false;
  for (const auto& field : blob.fields)
    has_rgb = has_rgb || field.name == "rgb" || field.name == "rgba";
  input.colour.channels = 3;
  for (const auto& p : raw)
  {
    if (!std::isfinite (p.x) || !std::isfinite (p.y) || !std::isfinite (p.z))
      continue;
    input.cloud->push_back (pcl::PointXYZ (p.x, p.y, p.z));
    if (has_rgb)
      input.colour.values.insert (input.colour.values.end (), {float (p.r), float (p.g), float (p.b)});
  }
  if (!has_rgb)
  {
    pcl::PointXYZ lo, hi;
    pcl::getMinMax3D (*input.cloud, lo, hi);
    for (const auto& p : *input.cloud)
      input.colour.values.insert (input.colour.values.end (),
                                  {std::round (40.0f + 170.0f * (p.x - lo.x) / (hi.x - lo.x + 1e-9f)),
                                   std::round (30.0f + 190.0f * (p.y - lo.y) / (hi.y - lo.y + 1e-9f)),
                                   std::round (200.0f - 150.0f * (p.z - lo.z) / (hi.z - lo.z + 1e-9f))});
  }
  return true;
}

eval::AttributedPoints
attributed (const pcl::PointCloud<pcl::PointXYZ>& cloud, const refine::AttributeTable& colour)
{
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector3f> rgb;
  for (std::size_t k = 0; k < cloud.size (); ++k)
  {
    positions.push_back (cloud[k].getVector3fMap ().cast<double> ());
    rgb.emplace_back (colour.row (k)[0], colour.row (k)[1], colour.row (k)[2]);
  }
  return eval::lumaAndRgb (positions, rgb);
}

/** The input's colours at the decoded points, each from its nearest input point. */
refine::AttributeTable
nearestColours (const Input& input, const pcl::PointCloud<pcl::PointXYZ>& points)
{
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (input.cloud);
  refine::AttributeTable out;
  out.channels = 3;
  pcl::Indices index (1);
  std::vector<float> d2 (1);
  for (const auto& p : points)
  {
    tree.nearestKSearch (p, 1, index, d2);
    const float* row = input.colour.row (static_cast<std::size_t> (index[0]));
    out.values.insert (out.values.end (), row, row + 3);
  }
  return out;
}

/** One bound: encode, decode, measure; false on a failure. */
bool
measure (const Input& input, double error_bound, int levels, int luma, int chroma, const std::string& write_to)
{
  codec::EncoderOptions options;
  options.error_bound = error_bound;
  options.levels = levels;
  options.attribute_kind = codec::AttributeKind::Color;
  options.attributes = input.colour;
  options.color_error = luma;
  options.chroma_error = chroma;
  std::vector<std::uint8_t> stream;
  refine::Hierarchy reconstruction, decoded;
  codec::DecodedAttributes encoder_colours, colours;
  codec::CodecStatistics encoded, statistics;
  std::string error;
  if (!codec::encodePointSet (input.cloud, options, stream, reconstruction, encoder_colours, encoded, error) ||
      !codec::decodePointSet (stream.data (), stream.size (), codec::DecoderOptions (), decoded, colours, statistics,
                              error))
  {
    std::fprintf (stderr, "attribute_bench: %s\n", error.c_str ());
    return false;
  }
  if (!write_to.empty ())
    std::ofstream (write_to, std::ios::binary)
      .write (reinterpret_cast<const char*> (stream.data ()), static_cast<std::streamsize> (stream.size ()));
  const eval::AttributedPoints reference = attributed (*input.cloud, input.colour);
  const double psnr = eval::attributePsnr (attributed (decoded.points, colours.values), reference, 255.0).symmetric[0];
  const double ceiling =
    eval::attributePsnr (attributed (decoded.points, nearestColours (input, decoded.points)), reference, 255.0)
      .symmetric[0];
  const double points = static_cast<double> (decoded.points.size ());
  std::printf ("%6d %6d %10zu %10zu %10.3f %10.3f %10.2f %10.2f %s\n", luma, chroma, decoded.points.size (),
               statistics.attribute_bytes, 8.0 * static_cast<double> (statistics.attribute_bytes) / points,
               8.0 * static_cast<double> (statistics.total_bytes - statistics.attribute_bytes) / points, psnr, ceiling,
               colours.values.values == encoder_colours.values.values ? "same" : "DIFFERENT");
  return true;
}

} // namespace

int
main (int argc, char** argv)
{
  std::string path = std::string (PCL_PPSS_BENCH_DATA_DIR) + "/rgbd_learn10.pcd", write_to;
  double error_bound = 3e-4;
  int levels = -1;
  for (int k = 1; k < argc; ++k)
  {
    if (!std::strcmp (argv[k], "-error") && k + 1 < argc)
      error_bound = std::atof (argv[++k]);
    else if (!std::strcmp (argv[k], "-levels") && k + 1 < argc)
      levels = std::atoi (argv[++k]);
    else if (!std::strcmp (argv[k], "-write") && k + 1 < argc)
      write_to = argv[++k];
    else
      path = argv[k];
  }
  Input input;
  if (!load (path, input))
  {
    std::fprintf (stderr, "attribute_bench: cannot read %s\n", path.c_str ());
    return 1;
  }
  std::printf ("%s: %zu finite points, geometry error bound %g\n", path.c_str (), input.cloud->size (), error_bound);
  std::printf ("%6s %6s %10s %10s %10s %10s %10s %10s %s\n", "e_Y", "e_C", "points", "attr_B", "attr_bpp", "geom_bpp",
               "Y_PSNR", "ceiling", "decoder=encoder");
  const int bounds[][2] = {{0, 0}, {2, 4}, {4, 8}};
  for (const auto& b : bounds)
    if (!measure (input, error_bound, levels, b[0], b[1], &b == &bounds[0] ? write_to : std::string ()))
      return 1;
  return 0;
}
