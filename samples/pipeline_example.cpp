// SPDX-License-Identifier: BSD-3-Clause
// pipeline_example: the pcl_ppss classes in an ordinary PCL pipeline, used exactly like PCL's own
// filters and surface classes:
//   load -> pcl::StatisticalOutlierRemoval -> pcl::VoxelGrid -> PPSSBaseSampler -> PPSSRefiner
//        -> pcl::NormalEstimation (PCL's normals, beside the refiner's own) -> save.
// Usage: pipeline_example IN.pcd OUT.pcd [voxel_size]
#include <pcl_ppss/ppss_base_sampler.h>
#include <pcl_ppss/ppss_refiner.h>

#include "tool_common.h"

#include <pcl/features/normal_3d.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

int
main (int argc, char** argv)
{
  if (argc < 3 || argc > 4)
  {
    std::fprintf (stderr, "Usage: %s IN.pcd OUT.pcd [voxel_size]\n", argv[0]);
    return EXIT_FAILURE;
  }
  // The tools' checks (pcl_ppss::tools): a regular file whose header holds what it declares, an
  // output that is not the input, a voxel size that is a number >= 0.
  double voxel = 0.0;
  if (argc == 4)
  {
    char* end = nullptr;
    voxel = std::strtod (argv[3], &end);
    if (end == argv[3] || *end != '\0' || !std::isfinite (voxel) || voxel < 0.0)
    {
      std::fprintf (stderr, "voxel_size %s: expected a number >= 0 (0 skips the voxel grid).\n", argv[3]);
      return EXIT_FAILURE;
    }
  }
  using Cloud = pcl::PointCloud<pcl::PointXYZ>;
  Cloud::Ptr scan (new Cloud);
  std::size_t non_finite = 0;
  if (!pcl_ppss::tools::checkOutputPaths ({argv[2]}, {argv[1]}) ||
      !pcl_ppss::tools::loadCloud (argv[1], *scan, non_finite))
    return EXIT_FAILURE;

  // 1. PCL: remove stray points (mean distance to 16 neighbours beyond 2 sigma).
  Cloud::Ptr inliers (new Cloud);
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> outliers;
  outliers.setInputCloud (scan);
  outliers.setMeanK (16);
  outliers.setStddevMulThresh (2.0);
  outliers.filter (*inliers);

  // 2. PCL: even out the density (optional; a voxel size of 0 skips it).
  Cloud::Ptr reference = inliers;
  if (voxel > 0.0)
  {
    reference.reset (new Cloud);
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud (inliers);
    grid.setLeafSize (static_cast<float> (voxel), static_cast<float> (voxel), static_cast<float> (voxel));
    grid.filter (*reference);
  }

  // 3. pcl_ppss: the base point set P_0, a pcl::FilterIndices like the two filters above.
  Cloud::Ptr base (new Cloud);
  pcl_ppss::PPSSBaseSampler<pcl::PointXYZ> sampler;
  sampler.setInputCloud (reference);
  sampler.filter (*base);

  // 4. pcl_ppss: three levels towards the reference, a pcl::CloudSurfaceProcessing.
  pcl::PointCloud<pcl::PointNormal>::Ptr surface (new pcl::PointCloud<pcl::PointNormal>);
  pcl_ppss::PPSSRefiner<pcl::PointXYZ, pcl::PointNormal> refiner;
  refiner.setInputCloud (base);
  refiner.setReferenceCloud (reference);
  refiner.setNumberOfLevels (3);
  refiner.process (*surface);
  if (surface->empty ())
  {
    std::fprintf (stderr, "refinement failed: %s\n", refiner.getErrorMessage ().c_str ());
    return EXIT_FAILURE;
  }

  // 5. PCL: its own normal estimation on the refined points (the refiner's normals are the MLS
  //    surface's; PCL's are plane fits to 16 neighbours): both are in the output, for comparison.
  Cloud::Ptr refined_xyz (new Cloud);
  pcl::copyPointCloud (*surface, *refined_xyz);
  pcl::PointCloud<pcl::Normal> pcl_normals;
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
  estimation.setInputCloud (refined_xyz);
  estimation.setSearchMethod (pcl::search::KdTree<pcl::PointXYZ>::Ptr (new pcl::search::KdTree<pcl::PointXYZ>));
  estimation.setKSearch (16);
  estimation.compute (pcl_normals);
  double agreement = 0.0;
  for (std::size_t i = 0; i < surface->size (); ++i)
  {
    const auto& a = (*surface)[i];
    const auto& b = pcl_normals[i];
    agreement += std::abs (a.normal_x * b.normal_x + a.normal_y * b.normal_y + a.normal_z * b.normal_z);
  }
  agreement /= static_cast<double> (surface->size ());

  if (!pcl_ppss::tools::saveCloudAtomically (argv[2], *surface))
    return EXIT_FAILURE;
  std::printf ("scan=%zu inliers=%zu reference=%zu base=%zu refined=%zu levels=%d normal_agreement=%.4f\n",
               scan->size (), inliers->size (), reference->size (), base->size (), surface->size (),
               refiner.getHierarchy ().levelCount () - 1, agreement);
  return EXIT_SUCCESS;
}
