// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file spacing_compare.cpp
 * \brief spacing_compare REF TEST [-cell c] [-min_points n]: how well TEST follows REF's point density,
 * cell by cell (the measure of bench/density_bench.py).
 *
 * Both clouds (.pcd or .ply, non-finite points dropped) are measured with
 * pcl_ppss::eval::measureSpacingField on the same grid: cells of side c, aligned at REF's bounding-box
 * minimum (both clouds are shifted by it, in double, before the float kd-trees see them: UTM-sized
 * coordinates keep their spacing). The default c is 6 x the 90th percentile of REF's per-point local
 * spacing d_8 / sqrt(8 / pi) (d_8: the distance to the 8th nearest neighbour, as in spacing_field.h),
 * so that a cell of REF's sparse regions still holds some 36 points of a flat surface through it.
 *
 * For every cell of REF's field (>= n interior points, default 8) the ratio TEST spacing / REF spacing
 * is taken where TEST's field has the same cell; a REF cell without one is missing (a hole in TEST, or
 * TEST so sparse there that fewer than n of its points measure the spacing). One line of key=value
 * pairs goes to stdout:
 *   ref_points test_points cell ref_spacing_p90 cells compared_cells missing_cells extra_cells
 *   ratio_median ratio_p99 ratio_max ratio_p01 count_ratio worst_place=x,y,z
 * cells: REF's cells; extra_cells: TEST cells with no REF cell; ratio_p99 / ratio_p01: the 99th / 1st
 * percentiles of the ratio over the compared cells (linear between order statistics); count_ratio:
 * TEST points / REF points; worst_place: centroid (REF's points, REF's coordinates) of the cell with
 * the largest ratio. Everything else goes to stderr; an empty cloud, no REF cell or no common cell
 * is an error (exit 1).
 */
#include "bench_common.h"
#include "bench_options.h"

#include <pcl_ppss/eval/spacing_field.h>
#include <pcl_ppss/io/cloud_reader.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <string>
#include <vector>

using namespace pcl::console;

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

constexpr double default_cell_over_p90 = 6.0;
constexpr double default_percentile = 0.9;

void
printHelp (const char* name)
{
  print_info ("Usage: %s REF TEST [-cell c] [-min_points n]\n"
              "  Compares TEST's point spacing with REF's, cell by cell (pcl_ppss::eval::measureSpacingField\n"
              "  on the same grid). REF and TEST are .pcd or .ply; non-finite points are dropped.\n"
              "Options:\n"
              "  -cell c        cell size, in REF's units (default %g x the 90th percentile of REF's\n"
              "                 per-point spacing d_8 / sqrt(8 / pi))\n"
              "  -min_points n  a cell counts when at least n of its points measure the spacing (default %d)\n"
              "  -h, --help     this text\n"
              "stdout: ref_points test_points cell ref_spacing_p90 cells compared_cells missing_cells\n"
              "  extra_cells ratio_median ratio_p99 ratio_max ratio_p01 count_ratio worst_place=x,y,z\n"
              "  ratio = TEST spacing / REF spacing in a cell of REF; missing: REF cells without a TEST cell\n",
              name, default_cell_over_p90, pcl_ppss::eval::spacing_neighbours);
}

/** \brief The \a q quantile of \a sorted (ascending, not empty), linear between order statistics. */
double
quantile (const std::vector<double>& sorted, double q)
{
  const double at = q * static_cast<double> (sorted.size () - 1);
  const std::size_t below = static_cast<std::size_t> (std::floor (at));
  const std::size_t above = std::min (below + 1, sorted.size () - 1);
  const double t = at - static_cast<double> (below);
  return sorted[below] + t * (sorted[above] - sorted[below]);
}

/** \brief \a cloud shifted by -\a offset (computed in double). */
Cloud
shifted (const Cloud& cloud, const Eigen::Vector3d& offset)
{
  Cloud out;
  out.reserve (cloud.size ());
  for (const auto& p : cloud)
  {
    const Eigen::Vector3d x = Eigen::Vector3d (p.x, p.y, p.z) - offset;
    out.push_back (
      pcl::PointXYZ (static_cast<float> (x.x ()), static_cast<float> (x.y ()), static_cast<float> (x.z ())));
  }
  out.width = static_cast<std::uint32_t> (out.size ());
  out.height = 1;
  out.is_dense = true;
  return out;
}

/** \brief The \a q quantile of the per-point spacing d_k / sqrt(k / pi), k = spacing_neighbours, over
 * all points of \a cloud (0 when it has too few points). */
double
spacingQuantile (const Cloud& cloud, double q)
{
  constexpr int k = pcl_ppss::eval::spacing_neighbours;
  if (cloud.size () < static_cast<std::size_t> (k + 1))
    return 0.0;
  auto points = pcl::make_shared<Cloud> (cloud);
  pcl::search::KdTree<pcl::PointXYZ> tree (false);
  tree.setInputCloud (points);
  pcl::Indices indices (k + 1);
  std::vector<float> d2 (k + 1);
  std::vector<double> spacing;
  spacing.reserve (cloud.size ());
  for (const auto& p : *points)
    if (tree.nearestKSearch (p, k + 1, indices, d2) == k + 1)
      spacing.push_back (std::sqrt (M_PI / k) * std::sqrt (static_cast<double> (d2[k])));
  if (spacing.empty ())
    return 0.0;
  std::sort (spacing.begin (), spacing.end ());
  return quantile (spacing, q);
}

struct KeyLess
{
  bool operator() (const Eigen::Vector3i& a, const Eigen::Vector3i& b) const
  {
    return std::lexicographical_compare (a.data (), a.data () + 3, b.data (), b.data () + 3);
  }
};

} // namespace

int
main (int argc, char** argv)
{
  if (argc < 2 || pcl_ppss_bench::helpRequested (argc, argv))
  {
    printHelp (argv[0]);
    return argc < 2 ? EXIT_FAILURE : EXIT_SUCCESS;
  }
  pcl_ppss_bench::CommandLine command;
  if (!command.parse (argc, argv, {"-cell", "-min_points"}))
    return EXIT_FAILURE;
  const std::vector<std::string>& positional = command.positional;
  if (positional.size () != 2)
  {
    print_error ("Need exactly two point sets, REF and TEST (got %zu; see %s -h).\n", positional.size (), argv[0]);
    return EXIT_FAILURE;
  }
  double cell = 0.0, min_points_value = pcl_ppss::eval::spacing_neighbours;
  if (!command.number ("-cell", 1e-300, 1e300, cell) ||
      !command.number ("-min_points", 1, 1000000, min_points_value, true))
    return EXIT_FAILURE;
  const int min_points = static_cast<int> (min_points_value);
  const std::string& ref_path = positional[0];
  const std::string& test_path = positional[1];

  Cloud ref_in, test_in;
  std::size_t ref_non_finite = 0, test_non_finite = 0;
  std::string error;
  if (!pcl_ppss::io::loadCloud (ref_path, ref_in, ref_non_finite, error) ||
      !pcl_ppss::io::loadCloud (test_path, test_in, test_non_finite, error))
  {
    print_error ("%s.\n", error.c_str ());
    return EXIT_FAILURE;
  }
  print_info (stderr, "REF %s: %zu points (%zu non-finite dropped); TEST %s: %zu points (%zu non-finite dropped).\n",
              ref_path.c_str (), ref_in.size (), ref_non_finite, test_path.c_str (), test_in.size (), test_non_finite);
  constexpr std::size_t min_cloud = pcl_ppss::eval::spacing_neighbours + 1;
  if (ref_in.size () < min_cloud || test_in.size () < min_cloud)
  {
    print_error ("%s: fewer than %zu finite points; no spacing to measure.\n",
                 (ref_in.size () < min_cloud ? ref_path : test_path).c_str (), min_cloud);
    return EXIT_FAILURE;
  }

  // Both clouds in coordinates relative to REF's bounding-box minimum: the grid is aligned there.
  Eigen::Vector3d offset = Eigen::Vector3d::Constant (std::numeric_limits<double>::infinity ());
  for (const auto& p : ref_in)
    offset = offset.cwiseMin (Eigen::Vector3d (p.x, p.y, p.z));
  const Cloud ref = shifted (ref_in, offset);
  const Cloud test = shifted (test_in, offset);

  const double p90 = spacingQuantile (ref, default_percentile);
  if (!(cell > 0.0))
  {
    if (!(p90 > 0.0))
    {
      print_error ("%s: no usable point spacing (all points coincide?); give -cell.\n", ref_path.c_str ());
      return EXIT_FAILURE;
    }
    cell = default_cell_over_p90 * p90;
  }
  print_info (stderr, "Cell size %g (REF's 90th-percentile spacing %g).\n", cell, p90);

  const auto n = static_cast<std::size_t> (min_points);
  const pcl_ppss::eval::SpacingField ref_field = pcl_ppss::eval::measureSpacingField (ref, cell, n);
  const pcl_ppss::eval::SpacingField test_field = pcl_ppss::eval::measureSpacingField (test, cell, n);
  if (ref_field.cells.empty ())
  {
    print_error ("%s: no cell of size %g holds %d points that measure the spacing; give a larger -cell.\n",
                 ref_path.c_str (), cell, min_points);
    return EXIT_FAILURE;
  }
  std::map<Eigen::Vector3i, const pcl_ppss::eval::SpacingCell*, KeyLess> test_cells;
  for (const auto& c : test_field.cells)
    test_cells[c.key] = &c;

  std::vector<double> ratios;
  std::size_t missing = 0, matched_test = 0;
  double worst = -1.0;
  Eigen::Vector3d worst_place = Eigen::Vector3d::Zero ();
  for (const auto& c : ref_field.cells)
  {
    const auto found = test_cells.find (c.key);
    if (found == test_cells.end ())
    {
      ++missing;
      continue;
    }
    ++matched_test;
    if (!(c.spacing > 0.0)) // REF's points coincide there: no ratio
      continue;
    const double ratio = found->second->spacing / c.spacing;
    ratios.push_back (ratio);
    if (ratio > worst)
    {
      worst = ratio;
      worst_place = c.centroid + offset;
    }
  }
  if (ratios.empty ())
  {
    print_error ("%s and %s have no cell in common (%zu REF cells, %zu TEST cells of size %g).\n", ref_path.c_str (),
                 test_path.c_str (), ref_field.cells.size (), test_field.cells.size (), cell);
    return EXIT_FAILURE;
  }
  std::sort (ratios.begin (), ratios.end ());
  const std::size_t extra = test_field.cells.size () - matched_test;
  print_info (stderr, "%zu REF cells: %zu compared, %zu without a TEST cell; %zu TEST cells outside REF's.\n",
              ref_field.cells.size (), ratios.size (), missing, extra);
  std::printf ("ref_points=%zu test_points=%zu cell=%.9g ref_spacing_p90=%.9g cells=%zu compared_cells=%zu "
               "missing_cells=%zu extra_cells=%zu ratio_median=%.6f ratio_p99=%.6f ratio_max=%.6f ratio_p01=%.6f "
               "count_ratio=%.6f worst_place=%.9g,%.9g,%.9g\n",
               ref_in.size (), test_in.size (), cell, p90, ref_field.cells.size (), ratios.size (), missing, extra,
               quantile (ratios, 0.5), quantile (ratios, 0.99), ratios.back (), quantile (ratios, 0.01),
               static_cast<double> (test_in.size ()) / static_cast<double> (ref_in.size ()), worst_place.x (),
               worst_place.y (), worst_place.z ());
  return EXIT_SUCCESS;
}
