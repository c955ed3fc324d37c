// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file spacing_map.h
 * \brief The local level schedule of a density-adaptive stream: a point spacing known at a few sites
 * (the base set) and interpolated in between, so that each region stops refining at its own density.
 */
#pragma once

#include <pcl_ppss/common/detail/cell_hash.h>
#include <pcl_ppss/mls/cell_grid.h>
#include <pcl_ppss/mls/neighbourhood.h>
#include <pcl_ppss/pcl_ppss_export.h>
#include <pcl_ppss/refine/target_spacing.h>

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

namespace pcl_ppss {
namespace refine {

/** \brief Neighbours whose distance measures the local spacing of a reference cloud (localSpacings):
 * more than eval::spacing_neighbours, so that one stray point moves it little. */
constexpr int local_spacing_neighbours = 16;

/** \brief sqrt(pi r^2 / k), from \a r2 = r^2: the side of the square each of \a k points covers when
 * they fill a disc of radius r (a flat sample where a point's k-th nearest neighbour is r away), the
 * library's one measure of a spacing from a neighbour distance. In long double (EIGEN_PI is a long
 * double literal), rounded to double once at the end: the arithmetic the decoder's acceptance
 * spacings (spacingOfNeighbours) and the coded local schedules were always made with. */
inline double
flatSpacing (long double r2, long double k)
{
  return static_cast<double> (std::sqrt (EIGEN_PI * r2 / k));
}

/** \brief flatSpacing from the radius \a r itself, pi r^2 formed as (pi r) r: the spacing of \a k points
 * in a ball of radius r (localSpacings' isolated sites, whose spacings are coded). flatSpacing (r * r,
 * k) rounds r^2 to double first: its last bit differs for about one r in eight. */
inline double
flatSpacingOfRadius (long double r, long double k)
{
  return static_cast<double> (std::sqrt (EIGEN_PI * r * r / k));
}

/** \brief flatSpacing of the distance from \a x to its k-th nearest point of \a neighbours: the side
 * of the square each point covers on a flat sample of that density; 0 when \a neighbours holds
 * fewer than k points. \a distances is scratch. */
PCL_PPSS_EXPORT double spacingOfNeighbours (const mls::Neighbourhood& neighbours, const Eigen::Vector3d& x, int k,
                                            std::vector<double>& distances);

/** \brief The local spacing of the surface sample \a points at each of \a sites: flatSpacing, r
 * the distance from the site to its k-th nearest point of \a points (the site itself counts when it is
 * one of them), the side of the square each point covers on a flat sample of that density.
 * \param[in] points the sample, indexed by \a grid
 * \param[in] grid a CellGrid over \a points (any cell size)
 * \param[in] sites where to measure
 * \param[in] k neighbours (>= 1)
 * \param[in] start_radius the first search radius (doubled until k points are found, at most 16 x;
 *            a site with fewer than k points within 16 x gets flatSpacingOfRadius (r, n) of the n points
 *            there)
 * \return one spacing per site; 0 where the sample holds fewer than k points in all */
PCL_PPSS_EXPORT std::vector<double> localSpacings (const mls::CellGrid& grid, const std::vector<Eigen::Vector3d>& sites,
                                                   int k, double start_radius);

/** \brief A spacing field over space from values at sites: on a lattice of step \a node_step, each node
 * within reach of a site holds the weighted geometric mean of the sites' values within 1.5 steps
 * (weight (1 - d^2 / r^2)^2); a query interpolates its cell's corners trilinearly (corners without a
 * value left out, the rest renormalized). Far from every site it is 0 (refine: never a hole).
 * Pure arithmetic on the sites in their order, so encoder and decoder build the same map bit for bit;
 * queries are const and thread-safe. */
class PCL_PPSS_EXPORT SpacingMap
{
public:
  SpacingMap () = default;
  /** \param[in] sites positions (finite)
   * \param[in] spacing one value > 0 per site
   * \param[in] node_step the lattice step (> 0; about the sites' spacing)
   * \param[in] origin a lattice node (e.g. the box's minimum corner: the map then moves with the cloud) */
  SpacingMap (const std::vector<Eigen::Vector3d>& sites, const std::vector<double>& spacing, double node_step,
              const Eigen::Vector3d& origin);

  /** \brief The interpolated spacing at \a x (0 where no node is near). */
  double at (const Eigen::Vector3d& x) const;
  /** \brief The map as a TargetSpacing (shares the map). */
  TargetSpacing target () const;
  std::size_t nodes () const { return count_; }
  double nodeStep () const { return step_; }

private:
  std::uint64_t keyOf (std::int64_t i, std::int64_t j, std::int64_t k) const;

  double step_ = 1.0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero ();
  /** \brief The lattice cell with minimum corner \a base: which of its 8 corners hold a node, and their
   * values (corner c = di + 2 dj + 4 dk). */
  struct Cell
  {
    std::uint64_t map = 0; ///< the map's identity (0: none)
    std::int64_t base[3] = {0, 0, 0};
    unsigned present = 0; ///< bit c: corner c holds a node
    double value[8] = {};
  };
  void fillCell (const std::int64_t base[3], Cell& cell) const;
  /** \brief The calling thread's memo of 8 cells (one per parity class of a cell's coordinates). */
  static Cell* threadCells ();
  /** \brief The nodes: log2 of their spacing by lattice key (keyOf), shared by the map's copies. */
  std::shared_ptr<const pcl_ppss::detail::CellTable<double>> nodes_;
  std::size_t count_ = 0;
  /** \brief Distinct per constructed map (copies share it): the key of the per-thread cell memo of at(). */
  std::uint64_t identity_ = 0;
};

} // namespace refine
} // namespace pcl_ppss
