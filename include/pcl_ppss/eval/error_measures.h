// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file error_measures.h
 * \brief The error measures of docs/DESIGN.md 6: the paper's Metro-style MLS distance (Sec. 6),
 * point-to-mesh accuracy and mesh coverage. Distances are in world units; the tools divide by the
 * reference's bounding-box diagonal.
 */
#pragma once

#include <pcl_ppss/eval/triangle_mesh.h>
#include <pcl_ppss/mls_surface.h>
#include <pcl_ppss/pcl_ppss_export.h>

#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace pcl_ppss {
namespace eval {

/** \brief Summary of a set of distances. */
struct DistanceStats
{
  double mean = 0.0;
  double rms = 0.0;
  double max = 0.0;
  std::size_t count = 0;  ///< distances summarized
  std::size_t failed = 0; ///< samples that gave no distance (e.g. a failed projection)
};

/** \brief Summarize \a distances (summed in order: deterministic). Non-finite entries (NaN marks a
 * sample that gave no distance) are not summarized but added to \a failed. */
PCL_PPSS_EXPORT DistanceStats summarize (const std::vector<double>& distances, std::size_t failed = 0);

/** \brief Accuracy: distance from every point to the mesh (mean, RMS, max). Parallel, deterministic.
 * Non-finite points count as failed. \a progress as for metroError. */
PCL_PPSS_EXPORT DistanceStats meshAccuracy (const std::vector<Eigen::Vector3d>& points,
                                            const TriangleMeshDistance& mesh, unsigned int threads = 0,
                                            const ProgressCallback& progress = {});

/** \brief Coverage: distance from \a sample_count area-uniform mesh samples (seeded) to the nearest
 * of \a points (mean, RMS, max): holes in the point set show up here. Non-finite points are ignored;
 * with no finite point (or a mesh of zero area) every sample counts as failed. */
PCL_PPSS_EXPORT DistanceStats meshCoverage (const std::vector<Eigen::Vector3d>& points, const TriangleMesh& mesh,
                                            std::size_t sample_count, std::uint64_t seed, unsigned int threads = 0,
                                            const ProgressCallback& progress = {});

/** \brief The paper's Metro-style error (Sec. 6): \a sample_count points near S_test (test points,
 * chosen with a seeded generator, each moved by a random offset of length <= offset_radius), each
 * projected onto S_test and onto S_ref; the statistics of the distance between the two projections.
 * Samples whose projection fails on either surface are counted in \c failed.
 * Both surfaces must have had initCompute() succeed (else every sample fails, with a PCL_ERROR).
 * The queries are drawn sequentially (test point index uniform, offset uniform in the ball), the
 * projections run on \a threads threads; the result is bit-identical for any thread count.
 * \param[in] progress called between chunks with (done, sample_count); when it returns false the
 * loop stops and the samples not yet projected count as failed. */
PCL_PPSS_EXPORT DistanceStats metroError (const MLSSurface<pcl::PointXYZ>& test, const MLSSurface<pcl::PointXYZ>& ref,
                                          std::size_t sample_count, double offset_radius, std::uint64_t seed,
                                          unsigned int threads = 0, const ProgressCallback& progress = {});

/** \brief The measure ppss_error reports as metro_*: the MLS surfaces of \a test and \a ref with widths
 * \a h_test and \a h_ref (operator defaults otherwise), metroError with samples within half the smaller
 * width of a test point (near S_test, and where both operators are trustworthy: planes keep |t| <= h).
 * When a surface cannot be set up (PCL_ERROR says why) every sample counts as failed. */
PCL_PPSS_EXPORT DistanceStats metroErrorOfClouds (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& test,
                                                  const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& ref, double h_test,
                                                  double h_ref, std::size_t sample_count, std::uint64_t seed,
                                                  unsigned int threads = 0, const ProgressCallback& progress = {});

/** \brief Positions of a cloud's finite points, in double. */
PCL_PPSS_EXPORT std::vector<Eigen::Vector3d> positionsOf (const pcl::PointCloud<pcl::PointXYZ>& cloud);

} // namespace eval
} // namespace pcl_ppss
