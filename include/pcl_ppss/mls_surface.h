// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file mls_surface.h
 * \brief The MLS surface S_P of a point cloud P: a kd-tree plus the pure projection operator.
 */
#pragma once

#include <pcl_ppss/common/progress.h> // ProgressCallback, kept here for code that includes only this header
#include <pcl_ppss/mls/cell_grid.h>
#include <pcl_ppss/mls/gather_neighbourhood.h>
#include <pcl_ppss/mls/mls_parameters.h>
#include <pcl_ppss/mls/mls_projection.h>

#include <pcl/memory.h>
#include <pcl/point_cloud.h>
#include <pcl/search/search.h>

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

namespace pcl_ppss {

/** \brief The MLS surface S_P of a point set P (Sec. 3): projects any point near it.
 *
 * Owns the search structure over P (a FLANN kd-tree unless one is given) and the parameters;
 * the math is mls::projectPoint. Non-finite points of P are ignored by the search.
 * All const members are safe to call from several threads at once.
 */
template <typename PointT>
class MLSSurface
{
public:
  using Ptr = pcl::shared_ptr<MLSSurface<PointT>>;
  using ConstPtr = pcl::shared_ptr<const MLSSurface<PointT>>;
  using PointCloud = pcl::PointCloud<PointT>;
  using PointCloudConstPtr = typename PointCloud::ConstPtr;
  using Search = pcl::search::Search<PointT>;
  using SearchPtr = typename Search::Ptr;
  /** \brief Receives the result of query i; called concurrently for distinct i. */
  using ResultSink = std::function<void (std::size_t i, const mls::MLSResult& result)>;
  /** \brief The orientation hint of query i (a direction the normal should agree with, or zero). */
  using HintFunction = std::function<Eigen::Vector3d (std::size_t i)>;

  MLSSurface () = default;

  /** \brief Set the cloud P whose MLS surface this is. Takes effect at the next initCompute(). */
  void setInputCloud (const PointCloudConstPtr& cloud)
  {
    input_ = cloud;
    initialized_ = false;
  }
  const PointCloudConstPtr& getInputCloud () const { return input_; }

  /** \brief Use this search structure instead of the default one (its cloud is set at initCompute()).
   * The default is a cell grid for the compact kernel (mls::CellGrid, built once at initCompute())
   * and a kd-tree for the Gaussian. */
  void setSearchMethod (const SearchPtr& search)
  {
    search_ = search;
    initialized_ = false;
  }
  const SearchPtr& getSearchMethod () const { return search_; }

  void setParameters (const mls::MLSParameters& params)
  {
    params_ = params;
    initialized_ = false;
  }
  const mls::MLSParameters& getParameters () const { return params_; }

  /** \brief Threads for projectAll (0: as many as OpenMP offers). Results do not depend on it. */
  void setNumberOfThreads (unsigned int threads) { threads_ = threads; }
  unsigned int getNumberOfThreads () const { return threads_; }

  /** \brief Validate the parameters and the cloud, build the search structure.
   * \return false (with a PCL_ERROR message, also in getErrorMessage()) when the cloud is missing or
   * has fewer than 3 finite points, or the parameters are out of range. */
  bool initCompute ();

  /** \brief Why the last initCompute() or projectAll() failed, "[pcl_ppss::MLSSurface::initCompute] ..."
   * (empty after a success). */
  const std::string& getErrorMessage () const { return error_; }

  /** \brief True once initCompute() has succeeded (and no setter has invalidated it since). */
  bool isInitialized () const { return initialized_; }

  /** \brief Project one point (Eq. 3; Eq. 6 with \a displacement). Requires initCompute().
   * With no displacement the result is settled onto a fixed point of the operator (MLSParameters::
   * max_settle_steps), so that projecting it again leaves it in place.
   * \param[in] x the point to project
   * \param[in] displacement Delta of Eq. (6)
   * \param[in] orientation_hint a direction the normal should agree with, or zero
   * \param[in,out] neighbours reusable buffer; on return it holds x's neighbourhood
   * \param[in,out] scratch reusable search buffers */
  mls::MLSResult project (const Eigen::Vector3d& x, double displacement, const Eigen::Vector3d& orientation_hint,
                          mls::Neighbourhood& neighbours, mls::SearchScratch& scratch) const;

  /** \brief Convenience form of project() that allocates its own buffers. */
  mls::MLSResult project (const Eigen::Vector3d& x) const;

  /** \brief Project every query in parallel, handing each result to \a sink (concurrently, in no
   * particular order, each index once). Results are bit-identical for any thread count.
   * \param[in] queries the points to project (non-finite ones give status Degenerate)
   * \param[in] sink receives (i, result)
   * \param[in] hint_of the orientation hint of query i (called concurrently), or empty for none
   * \param[in] progress called between chunks from the calling thread, or empty
   * \return false if not initialized or cancelled by \a progress */
  bool projectAll (const std::vector<Eigen::Vector3d>& queries, const ResultSink& sink,
                   const HintFunction& hint_of = {}, const ProgressCallback& progress = {}) const;

protected:
  std::string getClassName () const { return "MLSSurface"; }
  /** \brief Records \a reason in getErrorMessage() and prints it with PCL_ERROR. */
  void setError (const char* method, const std::string& reason) const;
  /** \brief x's neighbourhood within the search radius, from the grid or the search method. */
  void gather (const Eigen::Vector3d& x, mls::Neighbourhood& neighbours, mls::SearchScratch& scratch) const;

  PointCloudConstPtr input_;
  SearchPtr search_;
  std::shared_ptr<const mls::CellGrid> grid_; ///< the default search of the compact kernel
  mls::MLSParameters params_;
  unsigned int threads_ = 0;
  bool initialized_ = false;
  mutable std::string error_; ///< set by initCompute(), and by a projectAll() that cannot start (one caller)
};

} // namespace pcl_ppss

#ifdef PCL_NO_PRECOMPILE
#include <pcl_ppss/impl/mls_surface.hpp>
#endif
