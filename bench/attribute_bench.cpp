// SPDX-License-Identifier: BSD-3-Clause
// Colour and intensity in the .ppss stream (format 4), in one run (issue 14's measures):
//
//   colour     PPSS at several (luma, chroma) bounds on an RGB-D frame: colour bits per input and per
//              decoded point and the symmetric luma PSNR (eval::attributePsnr, BT.709, peak 255), next
//              to the ceiling (the input's colours moved onto the decoded points by nearest neighbour,
//              measured the same way); Draco (draco_encoder -point_cloud -qp Q -cl 10) and PCL's octree
//              codec with colour (4..8 bits per channel) on the same points, and PPSS's colour bits
//              against PCL's at equal luma PSNR
//   kinect     PPSS and Draco qp 11 on the Kinect frame (a projected texture pattern: a stress case)
//   intensity  PPSS on the terrain tile with a seeded, height-derived intensity plus noise
//   timing     decode time of the colour cloud: the stream without attributes, the format-4 stream
//              geometry only (DecoderOptions::geometry_only) and with its colours (median of -repeats)
//
//   attribute_bench [CLOUD.pcd] [-error e] [-levels L] [-bounds Y:C,...] [-blended Y:C,...|none] [-sections LIST]
//                   [-kinect PCD] [-terrain PCD] [-repeats N] [-write STREAM]
//
// -bounds: PPSS's colour bounds (Y:C, or "auto": chosen per cloud, EncoderOptions::color_loss at
// codec::default_color_loss) with the nearest input colour as the target; -blended: those with
// blended targets (EncoderOptions::blend_attribute_targets), "none" for none.
// CLOUD (default data/rgbd_learn10.pcd) needs rgb or rgba; without it, a colour ramp over the box is
// used. NaN points are dropped. -sections: a comma list of colour, kinect, intensity, timing (default
// all); "ppss" is the colour section without its baselines. -write saves the stream of the first bound
// of the colour section (a fuzz seed: fuzz/README.md).
#include "attribute_baselines.h"
#include "bench_common.h"

#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/eval/attribute_psnr.h>

#include <pcl/common/common.h>
#include <pcl/io/pcd_io.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <unistd.h>

#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace pcl_ppss;
using pcl_ppss_bench::format;

/** The finite points of a cloud and one attribute row per point. */
struct Input
{
  std::string name;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  codec::AttributeKind kind = codec::AttributeKind::Color;
  refine::AttributeTable rows;
  double diagonal = 0.0;
};

/** The run's settings (the command line). */
struct Settings
{
  std::string colour_cloud = std::string (PCL_PPSS_BENCH_DATA_DIR) + "/rgbd_learn10.pcd";
  std::string kinect_cloud = std::string (PCL_PPSS_BENCH_DATA_DIR) + "/kinect_table_scene.pcd";
  std::string terrain_cloud = std::string (PCL_PPSS_BENCH_DATA_DIR) + "/terrain_fsite8.pcd";
  double error_bound = 3e-4;
  int levels = -1;
  int repeats = 3;
  /** (-1, -1): "auto", the bounds chosen per cloud (EncoderOptions::color_loss, PPSSCodec's default). */
  std::vector<std::pair<int, int>> bounds = {{-1, -1}, {0, 0}, {2, 4}, {2, 6}, {3, 6}, {3, 8}, {4, 8}};
  /** Bounds with blended targets (EncoderOptions::blend_attribute_targets). */
  std::vector<std::pair<int, int>> blended_bounds = {{0, 0}, {2, 4}, {3, 8}, {4, 8}, {6, 12}};
  std::vector<double> intensity_bounds = {0.5, 1.0, 2.0, 4.0};
  std::string sections = "colour,kinect,intensity,timing";
  std::string write_to;
  bool has (const char* section) const
  {
    return ("," + sections + ",").find (format (",%s,", section)) != std::string::npos;
  }
};

double
diagonalOf (const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  pcl::PointXYZ lo, hi;
  pcl::getMinMax3D (cloud, lo, hi);
  return (hi.getVector3fMap () - lo.getVector3fMap ()).cast<double> ().norm ();
}

/** The finite points of \a path and their colours (a ramp over the box when the file has none). */
bool
loadColoured (const std::string& path, Input& input)
{
  pcl::PointCloud<pcl::PointXYZRGBA> raw;
  pcl::PCLPointCloud2 blob;
  if (pcl::io::loadPCDFile (path, raw) < 0 || pcl::io::loadPCDFile (path, blob) < 0)
    return false;
  bool has_rgb = false;
  for (const auto& field : blob.fields)
    has_rgb = has_rgb || field.name == "rgb" || field.name == "rgba";
  input.name = path.substr (path.find_last_of ('/') + 1);
  input.rows.channels = 3;
  for (const auto& p : raw)
  {
    if (!std::isfinite (p.x) || !std::isfinite (p.y) || !std::isfinite (p.z))
      continue;
    input.cloud->push_back (pcl::PointXYZ (p.x, p.y, p.z));
    if (has_rgb)
      input.rows.values.insert (input.rows.values.end (), {float (p.r), float (p.g), float (p.b)});
  }
  pcl::PointXYZ lo, hi;
  pcl::getMinMax3D (*input.cloud, lo, hi);
  if (!has_rgb)
    for (const auto& p : *input.cloud)
      input.rows.values.insert (input.rows.values.end (),
                                {std::round (40.0f + 170.0f * (p.x - lo.x) / (hi.x - lo.x + 1e-9f)),
                                 std::round (30.0f + 190.0f * (p.y - lo.y) / (hi.y - lo.y + 1e-9f)),
                                 std::round (200.0f - 150.0f * (p.z - lo.z) / (hi.z - lo.z + 1e-9f))});
  input.diagonal = diagonalOf (*input.cloud);
  return true;
}

/** The finite points of \a path with an intensity of their height: 20 + 200 (z - z_min) / (z_max -
 * z_min) plus Gaussian noise of standard deviation 3 (seeded), on a 0..255 scale. */
bool
loadWithIntensity (const std::string& path, Input& input)
{
  pcl::PointCloud<pcl::PointXYZ> raw;
  if (pcl::io::loadPCDFile (path, raw) < 0)
    return false;
  input.name = path.substr (path.find_last_of ('/') + 1);
  input.kind = codec::AttributeKind::Intensity;
  input.rows.channels = 1;
  for (const auto& p : raw)
    if (std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z))
      input.cloud->push_back (p);
  pcl::PointXYZ lo, hi;
  pcl::getMinMax3D (*input.cloud, lo, hi);
  std::mt19937 rng (8);
  std::normal_distribution<double> noise (0.0, 3.0);
  for (const auto& p : *input.cloud)
    input.rows.values.push_back (static_cast<float> (20.0 + 200.0 * (p.z - lo.z) / (hi.z - lo.z) + noise (rng)));
  input.diagonal = diagonalOf (*input.cloud);
  return true;
}

/** The measured points of \a rows: luma and r, g, b for a colour, the value for an intensity. */
eval::AttributedPoints
attributed (const std::vector<Eigen::Vector3d>& positions, codec::AttributeKind kind,
            const refine::AttributeTable& rows)
{
  if (kind == codec::AttributeKind::Intensity)
  {
    eval::AttributedPoints out;
    out.positions = positions;
    out.channels = 1;
    out.values.assign (rows.values.begin (), rows.values.end ());
    return out;
  }
  std::vector<Eigen::Vector3f> rgb;
  for (std::size_t k = 0; k < rows.size (); ++k)
    rgb.emplace_back (rows.row (k)[0], rows.row (k)[1], rows.row (k)[2]);
  return eval::lumaAndRgb (positions, rgb);
}

template <typename PointT>
std::vector<Eigen::Vector3d>
positionsOf (const pcl::PointCloud<PointT>& cloud)
{
  std::vector<Eigen::Vector3d> positions;
  for (const auto& p : cloud)
    positions.push_back (p.getVector3fMap ().template cast<double> ());
  return positions;
}

/** The input's rows at \a positions, each from its nearest input point. */
refine::AttributeTable
nearestRows (const Input& input, const std::vector<Eigen::Vector3d>& positions)
{
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (input.cloud);
  refine::AttributeTable out;
  out.channels = input.rows.channels;
  pcl::Indices index (1);
  std::vector<float> d2 (1);
  for (const auto& x : positions)
  {
    const pcl::PointXYZ p (static_cast<float> (x.x ()), static_cast<float> (x.y ()), static_cast<float> (x.z ()));
    tree.nearestKSearch (p, 1, index, d2);
    const float* row = input.rows.row (static_cast<std::size_t> (index[0]));
    out.values.insert (out.values.end (), row, row + out.channels);
  }
  return out;
}

/** The first channel's symmetric PSNR of \a rows at \a positions against the input (peak 255). */
double
psnrOf (const Input& input, const std::vector<Eigen::Vector3d>& positions, const refine::AttributeTable& rows)
{
  static thread_local const Input* cached = nullptr;
  static thread_local eval::AttributedPoints reference;
  if (cached != &input)
  {
    reference = attributed (positionsOf (*input.cloud), input.kind, input.rows);
    cached = &input;
  }
  return eval::attributePsnr (attributed (positions, input.kind, rows), reference, 255.0).symmetric[0];
}

/** One row of a results table. */
struct Result
{
  std::string codec, setting;
  std::size_t points_out = 0, attribute_bytes = 0, geometry_bytes = 0;
  double psnr = 0.0, ceiling = 0.0;
  std::string same = "-"; ///< PPSS: whether the decoder's rows equal the encoder's
};

void
printHeader (const char* attribute)
{
  std::printf ("\n| codec | setting | points out | %s bytes | %s bits / input point | %s bits / decoded point | "
               "geometry bits / input point | PSNR (dB) | ceiling (dB) | ceiling - PSNR | decoder = encoder |\n",
               attribute, attribute, attribute);
  std::printf ("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
}

void
printResult (const Input& input, const Result& r)
{
  const double in = static_cast<double> (input.cloud->size ()), out = static_cast<double> (r.points_out);
  const std::string below = std::isinf (r.ceiling) ? std::string ("-") : format ("%.2f", r.ceiling - r.psnr);
  std::printf ("| %s | %s | %zu | %zu | %.3f | %.3f | %.3f | %.2f | %.2f | %s | %s |\n", r.codec.c_str (),
               r.setting.c_str (), r.points_out, r.attribute_bytes, 8.0 * double (r.attribute_bytes) / in,
               8.0 * double (r.attribute_bytes) / out, 8.0 * double (r.geometry_bytes) / in, r.psnr, r.ceiling,
               below.c_str (), r.same.c_str ());
  std::fflush (stdout);
}

/** One PPSS stream and its decoding. */
struct PpssRun
{
  std::vector<std::uint8_t> stream;
  refine::Hierarchy decoded;
  codec::DecodedAttributes attributes, encoder_attributes;
  codec::CodecStatistics statistics;
};

codec::EncoderOptions
encoderOptions (const Settings& settings, const Input& input, double luma, double chroma, double intensity,
                bool blended = false)
{
  codec::EncoderOptions options;
  options.blend_attribute_targets = blended;
  options.error_bound = settings.error_bound;
  options.levels = settings.levels;
  options.attribute_kind = input.kind;
  options.attributes = input.rows;
  options.color_error = std::max (0.0, luma);
  options.chroma_error = std::max (0.0, chroma);
  options.color_loss = luma < 0.0 ? codec::default_color_loss : 0.0;
  options.intensity_error = intensity;
  return options;
}

std::optional<PpssRun>
runPpss (const Input& input, const codec::EncoderOptions& options)
{
  PpssRun run;
  refine::Hierarchy reconstruction;
  codec::CodecStatistics encoded;
  std::string error;
  if (!codec::encodePointSet (input.cloud, options, run.stream, reconstruction, run.encoder_attributes, encoded,
                              error) ||
      !codec::decodePointSet (run.stream.data (), run.stream.size (), codec::DecoderOptions (), run.decoded,
                              run.attributes, run.statistics, error))
  {
    std::fprintf (stderr, "attribute_bench: %s: %s\n", input.name.c_str (), error.c_str ());
    return std::nullopt;
  }
  return run;
}

/** PPSS at \a options: its table row (the ceiling computed once per cloud: the geometry is the same). */
std::optional<Result>
measurePpss (const Input& input, const codec::EncoderOptions& options, const std::string& setting, double& ceiling,
             const std::string& write_to = std::string ())
{
  const std::optional<PpssRun> run = runPpss (input, options);
  if (!run)
    return std::nullopt;
  if (!write_to.empty ())
    std::ofstream (write_to, std::ios::binary)
      .write (reinterpret_cast<const char*> (run->stream.data ()), static_cast<std::streamsize> (run->stream.size ()));
  const std::vector<Eigen::Vector3d> positions = positionsOf (run->decoded.points);
  codec::StreamHeader header;
  codec::CodecStatistics described;
  std::string ignored;
  const bool chosen = options.color_loss > 0.0 &&
                      codec::describeStream (run->stream.data (), run->stream.size (), header, described, ignored);
  if (ceiling == 0.0)
    ceiling = psnrOf (input, positions, nearestRows (input, positions));
  Result r;
  r.codec = "PPSS";
  r.setting =
    chosen ? format ("%s: (%u, %u)", setting.c_str (), unsigned (header.luma_error), unsigned (header.chroma_error))
           : setting;
  r.points_out = run->decoded.points.size ();
  r.attribute_bytes = run->statistics.attribute_bytes;
  r.geometry_bytes = run->statistics.total_bytes - run->statistics.attribute_bytes;
  r.psnr = psnrOf (input, positions, run->attributes.values);
  r.ceiling = ceiling;
  r.same = run->attributes.values.values == run->encoder_attributes.values.values ? "yes" : "NO";
  if (std::getenv ("ATTRIBUTE_BENCH_LEVELS"))
  {
    const auto& offsets = run->decoded.level_offsets;
    std::fprintf (stderr, "%s %s: base %zu B / %zu points", input.name.c_str (), setting.c_str (),
                  run->statistics.base_attribute_bytes, offsets[1]);
    for (std::size_t l = 0; l < run->statistics.levels.size (); ++l)
      std::fprintf (stderr, ", level %zu %zu B / %zu", l + 1, run->statistics.levels[l].attribute_bytes,
                    offsets[l + 2] - offsets[l + 1]);
    std::fprintf (stderr, "\n");
  }
  return r;
}

/** A baseline's row: its decoded colours against the input, and its own ceiling. */
Result
baselineResult (const Input& input, const pcl_ppss_bench::BaselineRun& run, const std::string& codec,
                const std::string& setting)
{
  Result r;
  r.codec = codec;
  r.setting = setting;
  r.points_out = run.decoded.size ();
  r.attribute_bytes = run.colour_bytes;
  r.geometry_bytes = run.total_bytes - run.colour_bytes;
  refine::AttributeTable rows;
  rows.channels = 3;
  for (const auto& p : run.decoded)
    rows.values.insert (rows.values.end (), {float (p.r), float (p.g), float (p.b)});
  const std::vector<Eigen::Vector3d> positions = positionsOf (run.decoded);
  r.psnr = psnrOf (input, positions, rows);
  r.ceiling = psnrOf (input, positions, nearestRows (input, positions));
  return r;
}

pcl::PointCloud<pcl::PointXYZRGBA>::Ptr
colouredCloud (const Input& input)
{
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGBA>> ();
  for (std::size_t k = 0; k < input.cloud->size (); ++k)
  {
    pcl::PointXYZRGBA p;
    p.getVector3fMap () = (*input.cloud)[k].getVector3fMap ();
    const float* c = input.rows.row (k);
    p.r = static_cast<std::uint8_t> (c[0]);
    p.g = static_cast<std::uint8_t> (c[1]);
    p.b = static_cast<std::uint8_t> (c[2]);
    p.a = 255;
    cloud->push_back (p);
  }
  return cloud;
}

/** A scratch directory under /tmp for Draco's files (removed at the end). */
std::string
scratchDirectory ()
{
  char name[] = "/tmp/attribute_bench.XXXXXX";
  return mkdtemp (name) ? std::string (name) : std::string ("/tmp");
}

std::vector<Result>
measureDraco (const Input& input, const std::vector<int>& qps)
{
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  pcl::copyPointCloud (*colouredCloud (input), cloud);
  const std::string scratch = scratchDirectory ();
  std::vector<Result> results;
  for (const int qp : qps)
  {
    const pcl_ppss_bench::BaselineRun run = pcl_ppss_bench::runDraco (cloud, qp, scratch);
    if (!run.error.empty ())
    {
      std::fprintf (stderr, "attribute_bench: Draco qp %d: %s\n", qp, run.error.c_str ());
      continue;
    }
    results.push_back (baselineResult (input, run, "Draco", format ("qp %d", qp)));
    printResult (input, results.back ());
  }
  std::system (("rm -rf '" + scratch + "'").c_str ());
  return results;
}

std::vector<Result>
measurePclOctree (const Input& input, double point_resolution)
{
  const auto cloud = colouredCloud (input);
  std::vector<Result> results;
  for (int bits = 4; bits <= 8; ++bits)
  {
    const pcl_ppss_bench::BaselineRun run = pcl_ppss_bench::runPclOctree (cloud, point_resolution, bits);
    if (!run.error.empty ())
    {
      std::fprintf (stderr, "attribute_bench: %s\n", run.error.c_str ());
      continue;
    }
    results.push_back (baselineResult (input, run, "PCL octree", format ("%d colour bits", bits)));
    printResult (input, results.back ());
  }
  return results;
}

/** PCL's colour bits per input point at luma PSNR \a psnr, linear between its settings; NaN outside. */
double
pclBitsAt (const std::vector<Result>& pcl, double psnr, double input_points)
{
  for (std::size_t k = 1; k < pcl.size (); ++k)
  {
    const Result &a = pcl[k - 1], &b = pcl[k];
    if ((psnr - a.psnr) * (psnr - b.psnr) > 0.0 || a.psnr == b.psnr)
      continue;
    const double t = (psnr - a.psnr) / (b.psnr - a.psnr);
    return 8.0 * ((1.0 - t) * double (a.attribute_bytes) + t * double (b.attribute_bytes)) / input_points;
  }
  return std::nan ("");
}

void
printEqualPsnr (const Input& input, const std::vector<Result>& ppss, const std::vector<Result>& pcl)
{
  const double in = static_cast<double> (input.cloud->size ());
  std::printf ("\nPPSS against PCL's octree colour at equal luma PSNR (PCL's colour bits linear in PSNR between "
               "its settings):\n\n");
  std::printf ("| PPSS bound | luma PSNR (dB) | PPSS colour bits / input point | PCL colour bits / input point at "
               "that PSNR | PPSS / PCL |\n|---|---:|---:|---:|---:|\n");
  for (const Result& r : ppss)
  {
    const double mine = 8.0 * double (r.attribute_bytes) / in, theirs = pclBitsAt (pcl, r.psnr, in);
    if (std::isnan (theirs))
      std::printf ("| %s | %.2f | %.3f | outside PCL's %.2f..%.2f dB | - |\n", r.setting.c_str (), r.psnr, mine,
                   pcl.empty () ? 0.0 : pcl.front ().psnr, pcl.empty () ? 0.0 : pcl.back ().psnr);
    else
      std::printf ("| %s | %.2f | %.3f | %.3f | %.2f |\n", r.setting.c_str (), r.psnr, mine, theirs, mine / theirs);
  }
}

/** PPSS at each colour bound of \a settings, nearest targets then blended ones; the rows printed as
 * they come. */
bool
measurePpssBounds (const Settings& settings, const Input& input, std::vector<Result>& results)
{
  double ceiling = 0.0;
  for (const bool blended : {false, true})
    for (const auto& [luma, chroma] : blended ? settings.blended_bounds : settings.bounds)
    {
      const std::string write_to = results.empty () ? settings.write_to : std::string ();
      const std::string label = luma < 0 ? std::string ("auto") : format ("(%d, %d)", luma, chroma);
      const auto r = measurePpss (input, encoderOptions (settings, input, luma, chroma, 0.0, blended),
                                  label + (blended ? " blended" : ""), ceiling, write_to);
      if (!r)
        return false;
      results.push_back (*r);
      printResult (input, *r);
    }
  return true;
}

void
printCloudLine (const Settings& settings, const Input& input, const char* what)
{
  std::printf ("\n### %s: %s, %zu finite points, diagonal D %.6g, PPSS geometry bound %g D\n", what,
               input.name.c_str (), input.cloud->size (), input.diagonal, settings.error_bound);
}

bool
colourSection (const Settings& settings, const Input& input)
{
  printCloudLine (settings, input, "Colour");
  const double p = settings.error_bound * input.diagonal;
  pcl::PointXYZ lo, hi;
  pcl::getMinMax3D (*input.cloud, lo, hi);
  const double extent = (hi.getVector3fMap () - lo.getVector3fMap ()).maxCoeff ();
  std::printf ("PCL octree: point resolution p = %.6g (%g D: every coordinate within the PPSS bound), leaves "
               "16 p. Draco -cl 10: qp Q rounds to a step of extent / (2^Q - 1), within %.2g / %.2g / %.2g D at "
               "qp 10 / 11 / 12. PSNR: luma (BT.709), symmetric, peak 255; the ceiling is each codec's own (the "
               "input's colours moved onto its decoded points by nearest neighbour).\n",
               p, settings.error_bound, 0.5 * extent / 1023.0 / input.diagonal, 0.5 * extent / 2047.0 / input.diagonal,
               0.5 * extent / 4095.0 / input.diagonal);
  printHeader ("colour");
  std::vector<Result> ppss;
  if (!measurePpssBounds (settings, input, ppss))
    return false;
  if (!settings.has ("colour"))
    return true;
  measureDraco (input, {10, 11, 12});
  const std::vector<Result> pcl = measurePclOctree (input, p);
  std::vector<Result> lossy;
  for (const Result& r : ppss)
    if (r.setting.compare (0, 6, "(0, 0)") != 0)
      lossy.push_back (r);
  printEqualPsnr (input, lossy, pcl);
  return true;
}

bool
kinectSection (const Settings& settings)
{
  Input input;
  if (!loadColoured (settings.kinect_cloud, input))
  {
    std::fprintf (stderr, "attribute_bench: cannot read %s\n", settings.kinect_cloud.c_str ());
    return false;
  }
  printCloudLine (settings, input, "Colour, stress case");
  printHeader ("colour");
  std::vector<Result> ppss;
  if (!measurePpssBounds (settings, input, ppss))
    return false;
  measureDraco (input, {11});
  return true;
}

bool
intensitySection (const Settings& settings)
{
  Input input;
  if (!loadWithIntensity (settings.terrain_cloud, input))
  {
    std::fprintf (stderr, "attribute_bench: cannot read %s\n", settings.terrain_cloud.c_str ());
    return false;
  }
  printCloudLine (settings, input, "Intensity");
  std::printf ("Intensity 20 + 200 (z - z_min) / (z_max - z_min) + N(0, 3^2) (seed 8); PSNR peak 255.\n");
  printHeader ("intensity");
  double ceiling = 0.0;
  for (const bool blended : {false, true})
    for (const double bound : settings.intensity_bounds)
    {
      const auto r = measurePpss (input, encoderOptions (settings, input, 0, 0, bound, blended),
                                  format ("e = %g%s", bound, blended ? " blended" : ""), ceiling);
      if (!r)
        return false;
      printResult (input, *r);
    }
  return true;
}

/** One decode of \a stream: wall and CPU seconds (the process's, all threads). */
std::pair<double, double>
decodeOnce (const std::vector<std::uint8_t>& stream, bool geometry_only)
{
  codec::DecoderOptions options;
  options.geometry_only = geometry_only;
  refine::Hierarchy decoded;
  codec::DecodedAttributes attributes;
  codec::CodecStatistics statistics;
  std::string error;
  const std::clock_t cpu = std::clock ();
  const auto start = std::chrono::steady_clock::now ();
  codec::decodePointSet (stream.data (), stream.size (), options, decoded, attributes, statistics, error);
  return {pcl_ppss_bench::secondsSince (start), double (std::clock () - cpu) / CLOCKS_PER_SEC};
}

bool
timingSection (const Settings& settings, const Input& input)
{
  const int luma = 3, chroma = 8; // PPSSCodec's default
  codec::EncoderOptions plain = encoderOptions (settings, input, 0, 0, 0.0);
  plain.attribute_kind = codec::AttributeKind::None;
  const auto geometry = runPpss (input, plain);
  const auto coloured = runPpss (input, encoderOptions (settings, input, luma, chroma, 0.0));
  if (!geometry || !coloured)
    return false;
  std::printf ("\n### Decode time: %s, colour bound (%d, %d), median of %d decodes each (interleaved), threads: "
               "OpenMP's default; CPU: the process's seconds, all threads\n\n",
               input.name.c_str (), luma, chroma, settings.repeats);
  const std::vector<std::uint8_t>* streams[3] = {&geometry->stream, &coloured->stream, &coloured->stream};
  std::vector<double> wall[3], cpu[3];
  for (int k = 0; k < settings.repeats; ++k)
    for (int s = 0; s < 3; ++s)
    {
      const auto [w, c] = decodeOnce (*streams[s], s == 1);
      wall[s].push_back (w);
      cpu[s].push_back (c);
    }
  const char* names[3] = {"without colour (format 3) | geometry", "with colour (format 4) | geometry only",
                          "with colour (format 4) | geometry and colour"};
  std::printf ("| stream | decoded | bytes | wall s | CPU s | wall / without colour | CPU / without colour "
               "|\n|---|---|---:|---:|---:|---:|---:|\n");
  const double w0 = pcl_ppss_bench::median (wall[0]), c0 = pcl_ppss_bench::median (cpu[0]);
  for (int s = 0; s < 3; ++s)
  {
    const double w = pcl_ppss_bench::median (wall[s]), c = pcl_ppss_bench::median (cpu[s]);
    std::printf ("| %s | %zu | %.3f | %.3f | %.3f | %.3f |\n", names[s], streams[s]->size (), w, c, w / w0, c / c0);
  }
  return true;
}

bool
parseBounds (const std::string& text, std::vector<std::pair<int, int>>& bounds)
{
  bounds.clear ();
  std::stringstream list (text);
  std::string item;
  while (std::getline (list, item, ','))
  {
    int luma = -1, chroma = -1;
    if (item != "auto" && (std::sscanf (item.c_str (), "%d:%d", &luma, &chroma) != 2 || luma < 0 || chroma < 0))
      return false;
    bounds.emplace_back (luma, chroma);
  }
  return !bounds.empty ();
}

bool
parseSettings (int argc, char** argv, Settings& settings)
{
  for (int k = 1; k < argc; ++k)
  {
    const bool value = k + 1 < argc;
    if (!std::strcmp (argv[k], "-error") && value)
      settings.error_bound = std::atof (argv[++k]);
    else if (!std::strcmp (argv[k], "-levels") && value)
      settings.levels = std::atoi (argv[++k]);
    else if (!std::strcmp (argv[k], "-repeats") && value)
      settings.repeats = std::max (1, std::atoi (argv[++k]));
    else if (!std::strcmp (argv[k], "-write") && value)
      settings.write_to = argv[++k];
    else if (!std::strcmp (argv[k], "-sections") && value)
      settings.sections = argv[++k];
    else if (!std::strcmp (argv[k], "-kinect") && value)
      settings.kinect_cloud = argv[++k];
    else if (!std::strcmp (argv[k], "-terrain") && value)
      settings.terrain_cloud = argv[++k];
    else if (!std::strcmp (argv[k], "-bounds") && value)
    {
      if (!parseBounds (argv[++k], settings.bounds))
        return false;
    }
    else if (!std::strcmp (argv[k], "-blended") && value)
    {
      settings.blended_bounds.clear ();
      if (std::strcmp (argv[++k], "none") != 0 && !parseBounds (argv[k], settings.blended_bounds))
        return false;
    }
    else if (argv[k][0] == '-')
      return false;
    else
      settings.colour_cloud = argv[k];
  }
  return true;
}

} // namespace

int
main (int argc, char** argv)
{
  Settings settings;
  if (pcl_ppss_bench::helpRequested (argc, argv) || !parseSettings (argc, argv, settings))
  {
    std::fprintf (stderr,
                  "usage: %s [CLOUD.pcd] [-error e] [-levels L] [-bounds Y:C,...] [-blended Y:C,...|none] [-sections "
                  "colour,ppss,kinect,intensity,timing] [-kinect PCD] [-terrain PCD] [-repeats N] "
                  "[-write STREAM]\n",
                  argv[0]);
    return 2;
  }
  const std::string load_at_start = pcl_ppss_bench::readLoadAverage ();
  const auto start = std::chrono::steady_clock::now ();
  std::printf ("## attribute_bench (%s build)\n\n", PCL_PPSS_BENCH_BUILD_TYPE);
  Input input;
  const bool colour = settings.has ("colour") || settings.has ("ppss") || settings.has ("timing");
  if (colour && !loadColoured (settings.colour_cloud, input))
  {
    std::fprintf (stderr, "attribute_bench: cannot read %s\n", settings.colour_cloud.c_str ());
    return 1;
  }
  if (((settings.has ("colour") || settings.has ("ppss")) && !colourSection (settings, input)) ||
      (settings.has ("kinect") && !kinectSection (settings)) ||
      (settings.has ("intensity") && !intensitySection (settings)) ||
      (settings.has ("timing") && !timingSection (settings, input)))
    return 1;
  std::printf ("\n");
  pcl_ppss_bench::printRunContext (argc, argv, load_at_start, pcl_ppss_bench::readLoadAverage ());
  std::printf ("- wall time: %.0f s\n", pcl_ppss_bench::secondsSince (start));
  return 0;
}
