// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file level_attributes.h
 * \brief Attributes (colour, intensity) as fields on the MLS surface: each inserted point's value is
 * interpolated from the points of the level it was inserted from, with the MLS weights.
 */
#pragma once

#include <pcl_ppss/mls/mls_parameters.h>
#include <pcl_ppss/pcl_ppss_export.h>
#include <pcl_ppss/refine/hierarchy.h>

#include <cstddef>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace refine {

/** \brief Attribute values of a point set: \c channels floats per point, point by point (e.g. r, g, b
 * for a colour, one channel for an intensity). */
struct AttributeTable
{
  std::size_t channels = 0;
  std::vector<float> values; ///< size () x channels values

  /** \brief The number of points (rows). */
  std::size_t size () const { return channels == 0 ? 0 : values.size () / channels; }
  const float* row (std::size_t i) const { return values.data () + i * channels; }
  float* row (std::size_t i) { return values.data () + i * channels; }
};

/** \brief One step of interpolateLevelAttributes: the rows of the points that step \a step inserted
 * (level step + 1), from the rows of P_step already in \a table (which has one row per point of
 * \a hierarchy). A codec calls it level by level, replacing the predicted rows by decoded ones before
 * the next step, so that encoder and decoder predict from the same values. With \a spread, also how
 * far the neighbours' values lie from each prediction: one row per point of the level (row i for
 * point level_offsets[step + 1] + i), per channel sum theta |a(p) - a(x)| / sum theta over the same
 * neighbours and weights (0 for a row taken from its parent): a coder's context (codec/attribute_coder.h).
 * \pre step < hierarchy.statistics.size (), table.size () == hierarchy.points.size () */
PCL_PPSS_EXPORT void predictLevelAttributes (const Hierarchy& hierarchy, std::size_t step,
                                             const mls::MLSParameters& params, unsigned int threads,
                                             AttributeTable& table, AttributeTable* spread = nullptr);

/** \brief The attributes of every point of \a hierarchy, from those of its base set.
 *
 * Level by level, a point x inserted by the step P_i -> P_{i+1} gets the theta-weighted mean of the
 * attributes of the points p of P_i within the search radius of x,
 *   a(x) = sum theta(|p - x|^2 / h_i^2) a(p) / sum theta(|p - x|^2 / h_i^2),    // Eq. (1)'s weights
 * with h_i the width the step used (hierarchy.statistics[i].parameters.h) and the kernel and cutoff of
 * \a params (the surface's own, so the attribute field is as smooth as S_{P_i}). A point with no
 * weighted neighbour (none within the support) takes its parent's values.
 *
 * The sums run in the cell grid's order (mls::CellGrid), so the result does not depend on \a threads.
 *
 * \param[in] hierarchy the levels; its first level_offsets[1] points are the base set
 * \param[in] base one row per base point (base.size () == hierarchy.level_offsets[1]), channels >= 1
 * \param[in] params kernel and cutoff of the weights (h is taken per level from the hierarchy)
 * \param[in] threads 0: OpenMP's default
 * \param[out] out one row per point of \a hierarchy
 * \param[out] error why it failed
 * \return false (and \a error set) on a table that does not fit the hierarchy */
PCL_PPSS_EXPORT bool interpolateLevelAttributes (const Hierarchy& hierarchy, const AttributeTable& base,
                                                 const mls::MLSParameters& params, unsigned int threads,
                                                 AttributeTable& out, std::string& error);

} // namespace refine
} // namespace pcl_ppss
