// SPDX-License-Identifier: BSD-3-Clause
// A depth image's points (docs/FORMAT.md, "Depth image"; docs/DESIGN.md 5.8).
#include <pcl_ppss/codec/depth_image_coder.h>
#include <pcl_ppss/codec/detail/byte_io.h>
#include <pcl_ppss/codec/detail/depth_image_pixels.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

namespace pcl_ppss {
namespace codec {

namespace {

/** \brief Images of more pixels are refused (a 16K x 16K sensor). */
constexpr std::uint64_t most_pixels = std::uint64_t{1} << 28;

/** \brief At most 64 pixels per decoded point, plus 2^20: the decoder's memory follows the points it
 * decodes, not a header's claim (a frame of 2^28 empty pixels codes in a few kilobytes). */
bool
pixelsFitPoints (std::uint64_t pixels, std::uint64_t points)
{
  return pixels <= 64 * points + (std::uint64_t{1} << 20);
}
/** \brief The widest lattice stride the encoder tries (a point off the lattice is left out where a
 * lattice point covers it within the bound). */
constexpr std::uint32_t most_stride = 4;

std::uint32_t
floatBits (float v)
{
  std::uint32_t b = 0;
  std::memcpy (&b, &v, sizeof b);
  return b;
}

float
bitsFloat (std::uint32_t b)
{
  float v = 0.0f;
  std::memcpy (&v, &b, sizeof v);
  return v;
}

/** \brief The depths that occur, merged: runs of consecutive sorted depths within 2 \a half_width of
 * the run's first, each represented by its midpoint (as float). \a depths sorted, distinct, > 0. */
std::vector<float>
mergedLevels (const std::vector<float>& depths, double half_width)
{
  std::vector<float> levels;
  for (std::size_t i = 0; i < depths.size ();)
  {
    std::size_t j = i;
    while (j + 1 < depths.size () && double (depths[j + 1]) - double (depths[i]) <= 2.0 * half_width)
      ++j;
    levels.push_back (i == j ? depths[i] : static_cast<float> (0.5 * (double (depths[i]) + double (depths[j]))));
    i = j + 1;
  }
  levels.erase (std::unique (levels.begin (), levels.end ()), levels.end ());
  return levels;
}

/** \brief The index of the level nearest to \a z (levels sorted ascending). */
std::int32_t
nearestLevel (const std::vector<float>& levels, float z)
{
  const auto it = std::lower_bound (levels.begin (), levels.end (), z);
  std::size_t i = static_cast<std::size_t> (it - levels.begin ());
  if (i == levels.size () || (i > 0 && double (z) - double (levels[i - 1]) <= double (levels[i]) - double (z)))
    --i;
  return static_cast<std::int32_t> (i);
}

/** \brief The header of the coded image: size, model, levels (the first one's float bits, then each
 * next one's increase in float bits, varints). */
void
writeImageHeader (const PixelGrid& grid, const PinholeModel& model, const std::vector<float>& levels,
                  std::size_t points, std::uint32_t stride, detail::ByteWriter& w)
{
  w.u32 (grid.width);
  w.u32 (grid.height);
  w.u8 (static_cast<std::uint8_t> (stride));
  w.f64 (model.fx);
  w.f64 (model.fy);
  w.f64 (model.cx);
  w.f64 (model.cy);
  w.varint (points);
  w.varint (levels.size ());
  w.u32 (floatBits (levels.front ()));
  for (std::size_t i = 1; i < levels.size (); ++i)
    w.varint (floatBits (levels[i]) - floatBits (levels[i - 1]));
}

/** \brief The index image of \a points: each pixel's nearest level, -1 where no point is. */
std::vector<std::int32_t>
indexImage (const std::vector<Eigen::Vector3f>& points, const PixelGrid& grid, const std::vector<float>& levels)
{
  std::vector<std::int32_t> index (std::size_t (grid.width) * grid.height, -1);
  for (std::size_t i = 0; i < points.size (); ++i)
    index[grid.pixels[i]] = nearestLevel (levels, points[i].z ());
  return index;
}

/** \brief Every point within \a bound of its decoded position (max norm). */
bool
withinBound (const std::vector<Eigen::Vector3f>& points, const PixelGrid& grid, const PinholeModel& model,
             const std::vector<float>& levels, const std::vector<std::int32_t>& index, double bound)
{
  for (std::size_t i = 0; i < points.size (); ++i)
  {
    const std::uint32_t pixel = grid.pixels[i];
    const Eigen::Vector3f q =
      pinholePoint (model, pixel % grid.width, pixel / grid.width, levels[std::size_t (index[pixel])]);
    if (!((q - points[i]).cast<double> ().cwiseAbs ().maxCoeff () <= bound))
      return false;
  }
  return true;
}

/** \brief \a index with the points off the lattice of stride \a k left out where a point on it, at a
 * corner of their lattice cell, decodes within \a bound of them (max norm); \a kept counts the rest. */
std::vector<std::int32_t>
thinnedIndex (const std::vector<std::int32_t>& index, const std::vector<Eigen::Vector3f>& points, const PixelGrid& grid,
              const PinholeModel& model, const std::vector<float>& levels, std::uint32_t k, double bound,
              std::size_t& kept)
{
  std::vector<std::int32_t> thinned = index;
  kept = points.size ();
  if (k == 1)
    return thinned;
  const auto decoded = [&] (std::uint32_t u, std::uint32_t v, Eigen::Vector3f& q) {
    if (u >= grid.width || v >= grid.height)
      return false;
    const std::int32_t i = index[std::size_t (v) * grid.width + u];
    if (i >= 0)
      q = pinholePoint (model, u, v, levels[std::size_t (i)]);
    return i >= 0;
  };
  for (std::size_t i = 0; i < points.size (); ++i)
  {
    const std::uint32_t pixel = grid.pixels[i], u = pixel % grid.width, v = pixel / grid.width;
    if (u % k == 0 && v % k == 0)
      continue;
    const std::uint32_t u0 = u - u % k, v0 = v - v % k;
    for (const auto& corner : {std::array<std::uint32_t, 2>{u0, v0}, {u0 + k, v0}, {u0, v0 + k}, {u0 + k, v0 + k}})
    {
      Eigen::Vector3f q;
      if (decoded (corner[0], corner[1], q) && (q - points[i]).cast<double> ().cwiseAbs ().maxCoeff () <= bound)
      {
        thinned[pixel] = -1;
        --kept;
        break;
      }
    }
  }
  return thinned;
}

} // namespace

bool
fitPinhole (const std::vector<Eigen::Vector3f>& points, const PixelGrid& grid, PinholeModel& model, double& residual)
{
  const std::uint64_t pixels = std::uint64_t{grid.width} * grid.height;
  if (points.size () < 16 || grid.pixels.size () != points.size () || pixels == 0 || pixels > most_pixels)
    return false;
  std::vector<bool> used (pixels, false);
  // Sums of the two regressions x / z = u / fx - cx / fx and y / z = v / fy - cy / fy, in the points' order.
  double n = 0, su = 0, suu = 0, sx = 0, sux = 0, sv = 0, svv = 0, sy = 0, svy = 0;
  for (std::size_t i = 0; i < points.size (); ++i)
  {
    const std::uint32_t pixel = grid.pixels[i];
    if (pixel >= pixels || used[pixel] || !(points[i].z () > 0.0f))
      return false;
    used[pixel] = true;
    const double u = pixel % grid.width, v = pixel / grid.width;
    const double x = double (points[i].x ()) / points[i].z (), y = double (points[i].y ()) / points[i].z ();
    n += 1.0;
    su += u, suu += u * u, sx += x, sux += u * x;
    sv += v, svv += v * v, sy += y, svy += v * y;
  }
  const double du = n * suu - su * su, dv = n * svv - sv * sv;
  if (!(du > 0.0) || !(dv > 0.0))
    return false;
  const double ax = (n * sux - su * sx) / du, bx = (sx - ax * su) / n;
  const double ay = (n * svy - sv * sy) / dv, by = (sy - ay * sv) / n;
  if (!(std::abs (ax) > 0.0) || !(std::abs (ay) > 0.0))
    return false;
  model.fx = 1.0 / ax, model.cx = -bx / ax, model.fy = 1.0 / ay, model.cy = -by / ay;
  if (!(std::isfinite (model.fx) && std::isfinite (model.fy) && std::isfinite (model.cx) && std::isfinite (model.cy)))
    return false;
  residual = 0.0;
  for (std::size_t i = 0; i < points.size (); ++i)
  {
    const std::uint32_t pixel = grid.pixels[i];
    const Eigen::Vector3f q = pinholePoint (model, pixel % grid.width, pixel / grid.width, points[i].z ());
    residual = std::max (residual, (q - points[i]).cast<double> ().cwiseAbs ().maxCoeff ());
  }
  return std::isfinite (residual);
}

Eigen::Vector3f
pinholePoint (const PinholeModel& model, std::uint32_t u, std::uint32_t v, float z)
{
  const double depth = z;
  return Eigen::Vector3f (static_cast<float> ((double (u) - model.cx) * depth / model.fx),
                          static_cast<float> ((double (v) - model.cy) * depth / model.fy), z);
}

bool
encodeDepthImage (const std::vector<Eigen::Vector3f>& points, const PixelGrid& grid, double bound,
                  std::vector<std::uint8_t>& out, std::size_t& decoded, std::string& why)
{
  out.clear ();
  decoded = 0;
  PinholeModel model;
  double residual = 0.0;
  if (!fitPinhole (points, grid, model, residual))
  {
    why = "the points fit no pinhole model at their pixels";
    return false;
  }
  // x and y move by at most |u - cx| / fx (|v - cy| / fy) times a depth's move: the widest ray's slope.
  const double slope = std::max (std::max (std::abs (model.cx), std::abs (grid.width - 1.0 - model.cx)) / model.fx,
                                 std::max (std::abs (model.cy), std::abs (grid.height - 1.0 - model.cy)) / model.fy);
  const double half_width = std::min (bound, (bound - residual) / std::max (slope, 1e-12));
  if (!(residual <= bound) || !(half_width >= 0.0))
  {
    why = "the pinhole model's residual exceeds the bound";
    return false;
  }
  std::vector<float> depths;
  depths.reserve (points.size ());
  for (const auto& p : points)
    depths.push_back (p.z ());
  std::sort (depths.begin (), depths.end ());
  depths.erase (std::unique (depths.begin (), depths.end ()), depths.end ());
  const std::vector<float> levels = mergedLevels (depths, 0.999 * half_width);
  const std::vector<std::int32_t> index = indexImage (points, grid, levels);
  if (!withinBound (points, grid, model, levels, index, bound))
  {
    why = "a decoded point would leave the bound";
    return false;
  }
  // The lattice stride that codes fewest bytes: every point on it, and off it those no lattice point covers.
  std::vector<std::uint8_t> best;
  std::size_t best_points = 0;
  std::uint32_t best_stride = 1;
  for (std::uint32_t k = 1; k <= most_stride; ++k)
  {
    std::size_t kept = 0;
    const std::vector<std::int32_t> thinned = thinnedIndex (index, points, grid, model, levels, k, bound, kept);
    if (!pixelsFitPoints (std::uint64_t{grid.width} * grid.height, kept))
      continue;
    std::vector<std::uint8_t> coded = detail::codePixels (thinned, grid.width, grid.height, k);
    if (best.empty () || coded.size () < best.size ())
    {
      best.swap (coded);
      best_points = kept;
      best_stride = k;
    }
  }
  if (best.empty ())
  {
    why = "the image has more than 64 pixels per point";
    return false;
  }
  detail::ByteWriter w (out);
  writeImageHeader (grid, model, levels, best_points, best_stride, w);
  w.bytes (best.data (), best.size ());
  decoded = best_points;
  return true;
}

namespace {

/** \brief The image header (writeImageHeader) read back and checked; empty when it holds, else why not. */
std::string
readImageHeader (detail::ByteReader& r, std::size_t max_points, PixelGrid& grid, std::uint32_t& stride,
                 PinholeModel& model, std::uint64_t& points, std::vector<float>& levels)
{
  std::uint64_t count = 0;
  std::uint32_t first = 0;
  std::uint8_t k = 0;
  if (!r.u32 (grid.width) || !r.u32 (grid.height) || !r.u8 (k) || !r.f64 (model.fx) || !r.f64 (model.fy) ||
      !r.f64 (model.cx) || !r.f64 (model.cy) || !r.varint (points) || !r.varint (count) || !r.u32 (first))
    return "the depth image is shorter than its header";
  stride = k;
  if (k < 1 || k > most_stride)
    return "a depth image's lattice stride of " + std::to_string (k);
  const std::uint64_t pixels = std::uint64_t{grid.width} * grid.height;
  if (pixels == 0 || pixels > most_pixels)
    return "a depth image of " + std::to_string (grid.width) + " x " + std::to_string (grid.height) + " pixels";
  if (!(std::isfinite (model.fx) && std::isfinite (model.fy) && std::isfinite (model.cx) && std::isfinite (model.cy) &&
        model.fx != 0.0 && model.fy != 0.0))
    return "the depth image's pinhole model is not finite";
  if (points == 0 || points > pixels || points > max_points || !pixelsFitPoints (pixels, points))
    return "the depth image announces " + std::to_string (points) + " points in " + std::to_string (pixels) + " pixels";
  if (count == 0 || count > points)
    return "the depth image announces " + std::to_string (count) + " depths for " + std::to_string (points) + " points";
  levels.assign (1, bitsFloat (first));
  for (std::uint64_t i = 1; i < count; ++i)
  {
    std::uint64_t step = 0;
    if (!r.varint (step) || step == 0 || step > 0xFFFFFFFFull - floatBits (levels.back ()))
      return "the depth image's depth table is corrupt";
    levels.push_back (bitsFloat (static_cast<std::uint32_t> (floatBits (levels.back ()) + step)));
  }
  for (const float z : {levels.front (), levels.back ()})
    if (!(std::isfinite (z) && z > 0.0f))
      return "the depth image's depths are not finite and > 0";
  return {};
}

} // namespace

bool
decodeDepthImage (const std::uint8_t* data, std::size_t size, std::size_t max_points, DepthImagePoints& out,
                  std::string& error)
{
  out = DepthImagePoints ();
  detail::ByteReader r (data, size);
  PixelGrid grid;
  std::uint32_t k = 1;
  PinholeModel model;
  std::uint64_t points = 0;
  std::vector<float> levels;
  if (error = readImageHeader (r, max_points, grid, k, model, points, levels); !error.empty ())
    return false;
  std::vector<std::int32_t> values;
  if (!detail::decodePixels (data + r.position (), r.remaining (), grid.width, grid.height, k, levels.size (), points,
                             out.pixels, values, error))
    return false;
  out.positions.reserve (out.pixels.size ());
  for (std::size_t i = 0; i < out.pixels.size (); ++i)
    out.positions.push_back (
      pinholePoint (model, out.pixels[i] % grid.width, out.pixels[i] / grid.width, levels[std::size_t (values[i])]));
  if (out.pixels.size () != points)
  {
    error = "the depth image holds " + std::to_string (out.pixels.size ()) + " points where it announces " +
            std::to_string (points);
    return false;
  }
  out.width = grid.width, out.height = grid.height, out.stride = k, out.model = model;
  return true;
}

} // namespace codec
} // namespace pcl_ppss
