// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <pcl_ppss/common/detail/parallel_for.h>
#include <pcl_ppss/common/thread_count.h>
#include <pcl_ppss/mls/cloud_positions.h>
#include <pcl_ppss/mls_surface.h>

#include <pcl/common/point_tests.h>
#include <pcl/console/print.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

template <typename PointT>
void
pcl_ppss::MLSSurface<PointT>::setError (const char* method, const std::string& reason) const
{
  PCL_ERROR ("[pcl_ppss::%s::%s] %s\n", getClassName ().c_str (), method, reason.c_str ());
  error_ = "[pcl_ppss::" + getClassName () + "::" + method + "] " + reason;
}

template <typename PointT>
bool
pcl_ppss::MLSSurface<PointT>::initCompute ()
{
  error_.clear ();
  if (!params_.valid ())
  {
    char text[256];
    std::snprintf (text, sizeof text,
                   "Invalid parameters: h = %g (must be > 0), cutoff = %g, order = %d (1..4), max_rounds = %d.",
                   params_.h, params_.cutoff, params_.order, params_.max_rounds);
    setError ("initCompute", text);
    return false;
  }
  if (!input_)
  {
    setError ("initCompute", "No input cloud was given.");
    return false;
  }
  const auto finite =
    std::count_if (input_->begin (), input_->end (), [] (const PointT& p) { return pcl::isFinite (p); });
  if (finite < 3)
  {
    setError ("initCompute",
              "The input cloud has " + std::to_string (finite) + " finite points; at least 3 are needed.");
    return false;
  }
  grid_.reset ();
  if (!search_ && params_.kernel == mls::WeightKernel::Compact)
  { // the finite points only (gather returns positions, never indices into the input)
    grid_ = std::make_shared<const mls::CellGrid> (mls::finitePositionsOf (*input_), params_.searchRadius ());
    initialized_ = true;
    return true;
  }
  if (!search_)
    search_.reset (new pcl::search::KdTree<PointT> (false)); // unsorted: same order every time, no sort cost
  search_->setInputCloud (input_);
  initialized_ = true;
  return true;
}

template <typename PointT>
void
pcl_ppss::MLSSurface<PointT>::gather (const Eigen::Vector3d& x, mls::Neighbourhood& neighbours,
                                      mls::SearchScratch& scratch) const
{
  if (grid_)
    grid_->gather (x, params_.searchRadius (), neighbours);
  else
    mls::gatherNeighbourhood (*search_, x, params_.searchRadius (), neighbours, scratch);
}

template <typename PointT>
pcl_ppss::mls::MLSResult
pcl_ppss::MLSSurface<PointT>::project (const Eigen::Vector3d& x, double displacement,
                                       const Eigen::Vector3d& orientation_hint, mls::Neighbourhood& neighbours,
                                       mls::SearchScratch& scratch) const
{
  if (!x.allFinite ())
  {
    neighbours.clear ();
    mls::MLSResult result;
    result.point = x;
    return result;
  }
  gather (x, neighbours, scratch);
  mls::MLSResult result = mls::projectPoint (x, neighbours, params_, displacement, orientation_hint);
  if (displacement != 0.0)
    return result; // Eq. (6) is one step by definition
  // Settle onto a fixed point of the operator (see MLSParameters::max_settle_steps).
  Eigen::Vector3d from = x;
  for (int step = 0; step < params_.max_settle_steps && result.valid () &&
                     (result.point - from).norm () > params_.settle_tolerance * params_.h;
       ++step)
  {
    from = result.point;
    gather (from, neighbours, scratch);
    const Eigen::Vector3d& n = result.plane.normal ();
    mls::MLSResult settled = mls::projectPoint (from, neighbours, params_, 0.0, n, n);
    if (!settled.valid ())
      break;
    result = settled;
  }
  return result;
}

template <typename PointT>
pcl_ppss::mls::MLSResult
pcl_ppss::MLSSurface<PointT>::project (const Eigen::Vector3d& x) const
{
  mls::Neighbourhood neighbours;
  mls::SearchScratch scratch;
  return project (x, 0.0, Eigen::Vector3d::Zero (), neighbours, scratch);
}

template <typename PointT>
bool
pcl_ppss::MLSSurface<PointT>::projectAll (const std::vector<Eigen::Vector3d>& queries, const ResultSink& sink,
                                          const HintFunction& hint_of, const ProgressCallback& progress) const
{
  if (!initialized_)
  {
    setError ("projectAll", "initCompute() has not succeeded.");
    return false;
  }
  // Groups of 16K points bound the time between progress reports; the points are independent, so
  // the schedule cannot change any result.
  struct Scratch
  {
    mls::Neighbourhood neighbours;
    mls::SearchScratch search;
  };
  return pcl_ppss::detail::parallelForGroups<Scratch> (
    queries.size (), pcl_ppss::threadCount (threads_), std::size_t (1) << 14, 64,
    [&] (std::size_t i, Scratch& s) {
      const Eigen::Vector3d hint = hint_of ? hint_of (i) : Eigen::Vector3d::Zero ();
      sink (i, project (queries[i], 0.0, hint, s.neighbours, s.search));
    },
    [&progress] (std::size_t done, std::size_t total) { return !progress || progress (done, total); });
}

#define PCL_PPSS_INSTANTIATE_MLSSurface(T) template class pcl_ppss::MLSSurface<T>;
