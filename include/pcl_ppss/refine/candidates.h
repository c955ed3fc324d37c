// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file candidates.h
 * \brief Candidate points of the refinement operator (Sec. 4.1, Fig. 2a): the reference plane
 * H_P(p) sampled regularly at intervals rho, lifted onto the polynomial g_P(p).
 */
#pragma once

#include <pcl_ppss/mls/mls_projection.h>
#include <pcl_ppss/pcl_ppss_export.h>

#include <Eigen/Core>

#include <vector>

namespace pcl_ppss {
namespace refine {

/** \brief One candidate a_j: its plane coordinates a'_j = (u, v) = (a rho, b rho) about q and its
 * position a_j = q + u e1 + v e2 + g(u, v) n. */
struct Candidate
{
  Eigen::Vector2d uv = Eigen::Vector2d::Zero ();
  Eigen::Vector3d position = Eigen::Vector3d::Zero ();
};

/** \brief The grid points (a rho, b rho), a and b integers, with (a rho)^2 + (b rho)^2 <= extent^2, on
 * the reference plane of \a projection, lifted by its polynomial. Fixed order: b, then a, ascending.
 * \param[in] projection a valid projection of p onto S_P (its plane and polynomial are used)
 * \param[in] rho the sampling interval (> 0)
 * \param[in] extent radius of the sampled disc (the local neighbourhood: h)
 * \param[out] out the candidates (cleared first)
 */
PCL_PPSS_EXPORT void generateCandidates (const mls::MLSResult& projection, double rho, double extent,
                                         std::vector<Candidate>& out);

} // namespace refine
} // namespace pcl_ppss
