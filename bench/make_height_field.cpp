// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file make_height_field.cpp
 * \brief The data helper of bench/speed_bench.py, three modes:
 *
 *   make_height_field OUT.pcd [-points N] [-noise S] [-seed N]
 *       the synthetic height field of synthetic_surface.h (z = 0.02 sin(x/0.05) cos(y/0.05) over
 *       [0,1]^2, seeded jittered grid, Gaussian z noise of S grid spacings) as a binary PCD
 *   make_height_field -finite IN.pcd OUT.pcd
 *       the finite points of IN (x, y, z only; NaN/Inf points dropped) as a binary PCD
 *   make_height_field -spacing IN.pcd
 *       the mean distance of IN's finite points to their nearest neighbour (FLANN kd-tree)
 *
 * Each mode prints one line of key=value pairs on stdout. Only PCL is used (no pcl_ppss), so the
 * helper builds whatever state the library is in.
 */
#include "synthetic_surface.h"

#include <pcl/common/point_tests.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace pcl::console;

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

void
printHelp (const char* name)
{
  print_info ("Usage: %s OUT.pcd [-points N] [-noise S] [-seed N]\n"
              "       %s -finite IN.pcd OUT.pcd\n"
              "       %s -spacing IN.pcd\n"
              "  OUT.pcd: the synthetic height field z = 0.02 sin(x/0.05) cos(y/0.05) over [0,1]^2 on a\n"
              "    seeded jittered grid, Gaussian z noise of S grid spacings (binary PCD, PointXYZ);\n"
              "    defaults: -points 1000000 -noise 0.1 -seed 1. Prints points= spacing=\n"
              "  -finite: IN's finite points (x y z only) as a binary PCD. Prints input_points= points=\n"
              "  -spacing: mean nearest-neighbour distance of IN's finite points. Prints points= nn_spacing=\n",
              name, name, name);
}

/** \brief IN's finite points; false (message printed) when unreadable or without finite points. */
bool
loadFinite (const std::string& path, Cloud& cloud, std::size_t& read)
{
  Cloud raw;
  if (pcl::io::loadPCDFile (path, raw) < 0)
  {
    print_error ("%s: not a readable PCD file.\n", path.c_str ());
    return false;
  }
  read = raw.size ();
  cloud.clear ();
  for (const auto& p : raw)
    if (pcl::isFinite (p))
      cloud.push_back (p);
  cloud.width = static_cast<std::uint32_t> (cloud.size ());
  cloud.height = 1;
  cloud.is_dense = true;
  if (cloud.empty ())
  {
    print_error ("%s: no finite points.\n", path.c_str ());
    return false;
  }
  return true;
}

bool
save (const std::string& path, const Cloud& cloud)
{
  if (pcl::io::savePCDFileBinary (path, cloud) < 0)
  {
    print_error ("%s: could not write the file.\n", path.c_str ());
    return false;
  }
  return true;
}

int
generate (int argc, char** argv, const std::string& out)
{
  int points = 1000000;
  int seed = 1;
  double noise = 0.1;
  parse_argument (argc, argv, "-points", points);
  parse_argument (argc, argv, "-seed", seed);
  parse_argument (argc, argv, "-noise", noise);
  if (points < 9 || seed < 0 || !(noise >= 0.0))
  {
    print_error ("-points must be >= 9, -seed >= 0 and -noise >= 0.\n");
    return EXIT_FAILURE;
  }
  Cloud cloud;
  pcl_ppss_bench::generateSynthetic (static_cast<std::size_t> (points), noise, static_cast<unsigned int> (seed), cloud);
  if (!save (out, cloud))
    return EXIT_FAILURE;
  std::printf ("points=%zu spacing=%.9g noise=%g seed=%d\n", cloud.size (),
               1.0 / static_cast<double> (pcl_ppss_bench::gridColumns (cloud.size ())), noise, seed);
  return EXIT_SUCCESS;
}

int
finite (const std::string& in, const std::string& out)
{
  Cloud cloud;
  std::size_t read = 0;
  if (!loadFinite (in, cloud, read) || !save (out, cloud))
    return EXIT_FAILURE;
  std::printf ("input_points=%zu points=%zu\n", read, cloud.size ());
  return EXIT_SUCCESS;
}

int
spacing (const std::string& in)
{
  auto cloud = pcl::make_shared<Cloud> ();
  std::size_t read = 0;
  if (!loadFinite (in, *cloud, read))
    return EXIT_FAILURE;
  if (cloud->size () < 2)
  {
    print_error ("%s: fewer than 2 finite points.\n", in.c_str ());
    return EXIT_FAILURE;
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (cloud);
  pcl::Indices neighbours (2);
  std::vector<float> sqr_distances (2);
  double sum = 0.0;
  for (std::size_t i = 0; i < cloud->size (); ++i)
  {
    // k = 2: the point itself and its nearest neighbour (a duplicate point counts as distance 0).
    tree.nearestKSearch (static_cast<pcl::index_t> (i), 2, neighbours, sqr_distances);
    sum += std::sqrt (static_cast<double> (*std::max_element (sqr_distances.begin (), sqr_distances.end ())));
  }
  std::printf ("points=%zu nn_spacing=%.9g\n", cloud->size (), sum / static_cast<double> (cloud->size ()));
  return EXIT_SUCCESS;
}

} // namespace

int
main (int argc, char** argv)
{
  if (argc < 2 || find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help"))
  {
    printHelp (argv[0]);
    return argc < 2 ? EXIT_FAILURE : EXIT_SUCCESS;
  }
  const std::vector<int> files = parse_file_extension_argument (argc, argv, ".pcd");
  if (find_switch (argc, argv, "-finite"))
  {
    if (files.size () != 2)
    {
      print_error ("-finite needs IN.pcd and OUT.pcd.\n");
      return EXIT_FAILURE;
    }
    return finite (argv[files[0]], argv[files[1]]);
  }
  if (find_switch (argc, argv, "-spacing"))
  {
    if (files.size () != 1)
    {
      print_error ("-spacing needs IN.pcd.\n");
      return EXIT_FAILURE;
    }
    return spacing (argv[files[0]]);
  }
  if (files.size () != 1)
  {
    print_error ("Expected one OUT.pcd (see -h).\n");
    return EXIT_FAILURE;
  }
  return generate (argc, argv, argv[files[0]]);
}
