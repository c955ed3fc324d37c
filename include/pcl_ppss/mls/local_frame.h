// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file local_frame.h
 * \brief The local coordinate frame (e1, e2, n) over a reference plane (Sec. 3).
 */
#pragma once

#include <pcl_ppss/pcl_ppss_export.h>

#include <Eigen/Core>

namespace pcl_ppss {
namespace mls {

/** \brief Right-handed orthonormal frame: e1 x e2 = n. */
struct LocalFrame
{
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitX ();
  Eigen::Vector3d e2 = Eigen::Vector3d::UnitY ();
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ ();

  /** \brief Coordinates (x, y, f) of \a v in the frame. */
  Eigen::Vector3d toLocal (const Eigen::Vector3d& v) const { return {e1.dot (v), e2.dot (v), n.dot (v)}; }
  /** \brief The vector x e1 + y e2 + f n. */
  Eigen::Vector3d toWorld (const Eigen::Vector3d& l) const { return l.x () * e1 + l.y () * e2 + l.z () * n; }
};

/** \brief The frame over a unit normal \a n, by one fixed procedure (the paper: "any solution will do
 * as long as we use the same procedure ... in all of our computations"): the branchless
 * orthonormal basis of Duff et al. 2017, "Building an Orthonormal Basis, Revisited".
 * Encoder and decoder both call this function; it is continuous except across n.z = 0.
 * \param[in] n unit normal
 */
PCL_PPSS_EXPORT LocalFrame makeLocalFrame (const Eigen::Vector3d& n);

} // namespace mls
} // namespace pcl_ppss
