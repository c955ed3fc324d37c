// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file local_schedule.h
 * \brief The local schedule (format 3 and later): the sampling intervals R asks for at the decoded base
 * points (the spacing chunk), the map both sides interpolate from them and the levels they set; and
 * the measures of R that share its cell grid (R's noise).
 * Internal to the codec, not API: not installed.
 */
#pragma once

#include <pcl_ppss/codec/spacing_coder.h>
#include <pcl_ppss/codec/stream_header.h>
#include <pcl_ppss/mls/cell_grid.h>
#include <pcl_ppss/mls/mls_parameters.h>
#include <pcl_ppss/refine/refinement.h>
#include <pcl_ppss/refine/spacing_map.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <functional>

namespace pcl_ppss {
namespace codec {
namespace detail {

/** \brief The fits relativeNoise measures R's noise with: R's MLS surface at h = 2 s. */
mls::MLSParameters noiseFit (double spacing);

/** \brief The one cell grid over R that the encoder's own measures of R share (relativeNoise,
 * localScheduleCodes), of the noise fits' search radius: the order of relativeNoise's sums is the
 * grid's, and localSpacings' k-th distance does not depend on the order. */
mls::CellGrid referenceGridOf (const pcl::PointCloud<pcl::PointXYZ>& reference, double spacing);

/** \brief The local schedule of a format-3 stream, as the decoder will read it: at each decoded base
 * point, the sampling interval at which R's local density is reached there (R's local spacing x
 * rho_over_level_spacing). \a grid: referenceGridOf R. */
SpacingCodes localScheduleCodes (const mls::CellGrid& grid, const pcl::PointCloud<pcl::PointXYZ>& base, double spacing);

/** \brief R's noise relative to its spacing s: the RMS distance from up to 2,000 evenly strided points
 * of R to R's MLS surface at h = 2 s (mls::default_h_over_spacing), over s (docs/DESIGN.md 5.1).
 * \a grid: referenceGridOf R. */
double relativeNoise (const pcl::PointCloud<pcl::PointXYZ>& cloud, const mls::CellGrid& grid, double spacing);

/** \brief The map both sides interpolate from the decoded base set and its codes: nodes about one
 * base spacing apart (\a base_spacing: mls::estimatePointSpacing (base)), on a lattice anchored at the
 * box's corner (so it moves with the cloud). */
refine::SpacingMap spacingMapOf (const pcl::PointCloud<pcl::PointXYZ>& base, double base_spacing,
                                 const SpacingCodes& codes, const StreamHeader& header);

/** \brief spacingMapOf on a lattice with a node at \a origin (the box's corner of positions that are not
 * relative to it); \a diagonal: the box's, whose 64th is the step without a base spacing. */
refine::SpacingMap spacingMapAt (const pcl::PointCloud<pcl::PointXYZ>& base, double base_spacing,
                                 const SpacingCodes& codes, const Eigen::Vector3d& origin, double diagonal);

/** \brief The width of S_R at x that R's own spacing there asks (referenceWidthFor (\a error_abs, its
 * spacing, \a noise)), from the map's interval (R's spacing x rho_over_level_spacing); 0 where the map
 * holds none. */
std::function<double (const Eigen::Vector3d&)> localReferenceWidths (const refine::SpacingMap& map, double error_abs,
                                                                     double noise);

/** \brief Steps of the local schedule, with the base points as samples of the surface: a step of
 * interval rho projects the points where t < settled_ratio x rho and adds about 3 x
 * refine::densityKeepFraction (t, rho) points per point there (a full step has 4x the points of the
 * one before). Steps are added while that yield is at least least_level_yield (at least 1 step): on an
 * evenly sampled cloud the step after R's density would project every point for a few percent of
 * new ones. */
int localLevelCount (double rho0, const SpacingCodes& codes);

/** \brief The refinement's schedule-dependent settings on both sides: the map as the target (within
 * the refine region, when the header has one), settled points not projected, thinning after packing. */
void setLocalSchedule (refine::RefinementSettings& settings, const refine::SpacingMap& map, const StreamHeader& header);

} // namespace detail
} // namespace codec
} // namespace pcl_ppss
