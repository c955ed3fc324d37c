// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <pcl_ppss/impl/mls_surface.hpp>
#include <pcl_ppss/impl/point_fields.hpp>
#include <pcl_ppss/impl/point_spacing.hpp>
#include <pcl_ppss/mls_smoothing.h>

#include <pcl/common/copy_point.h>
#include <pcl/common/point_tests.h>
#include <pcl/console/print.h>
#include <pcl/type_traits.h>

#include <limits>

template <typename PointInT, typename PointOutT>
void
pcl_ppss::MLSSmoothing<PointInT, PointOutT>::process (PointCloudOut& output)
{
  output.clear ();
  corresponding_indices_.clear ();
  status_counts_.fill (0);
  skipped_non_finite_ = 0;
  error_.clear ();
  if (!input_ || input_->empty ())
  {
    setError ("process", "The input cloud is missing or empty.");
    return;
  }
  output.header = input_->header;
  if (!this->initCompute ())
  {
    setError ("process", "initCompute failed (invalid indices?).");
    return;
  }
  performProcessing (output);
  this->deinitCompute ();
}

template <typename PointInT, typename PointOutT>
void
pcl_ppss::MLSSmoothing<PointInT, PointOutT>::setError (const char* method, const std::string& reason)
{
  PCL_ERROR ("[pcl_ppss::%s::%s] %s\n", getClassName ().c_str (), method, reason.c_str ());
  error_ = "[pcl_ppss::" + getClassName () + "::" + method + "] " + reason;
}

template <typename PointInT, typename PointOutT>
bool
pcl_ppss::MLSSmoothing<PointInT, PointOutT>::resolveGaussianWidth ()
{
  used_h_ = h_;
  if (used_h_ != 0.0)
    return true;
  used_h_ = default_h_over_spacing * estimatePointSpacing (*input_);
  if (used_h_ > 0.0)
    return true;
  setError ("performProcessing", "Cannot derive h: the cloud has fewer than 9 finite points or no extent. Set it "
                                 "with setGaussianWidth().");
  return false;
}

template <typename PointInT, typename PointOutT>
bool
pcl_ppss::MLSSmoothing<PointInT, PointOutT>::initSurface (MLSSurface<PointInT>& surface)
{
  mls::MLSParameters params;
  params.h = used_h_;
  params.order = order_;
  params.cutoff = cutoff_;
  params.kernel = kernel_;
  params.max_rounds = max_rounds_;
  params.max_settle_steps = max_settle_steps_;
  surface.setParameters (params);
  surface.setInputCloud (input_);
  surface.setNumberOfThreads (threads_);
  if (search_)
    surface.setSearchMethod (search_);
  if (surface.initCompute ())
    return true;
  error_ = "[pcl_ppss::" + getClassName () + "::performProcessing] " + surface.getErrorMessage ();
  return false;
}

template <typename PointInT, typename PointOutT>
void
pcl_ppss::MLSSmoothing<PointInT, PointOutT>::collectQueries (std::vector<Eigen::Vector3d>& queries,
                                                             pcl::Indices& query_indices)
{
  queries.reserve (indices_->size ());
  query_indices.reserve (indices_->size ());
  for (const auto index : *indices_)
  {
    const PointInT& p = (*input_)[index];
    if (!pcl::isFinite (p))
    {
      ++skipped_non_finite_;
      continue;
    }
    queries.emplace_back (p.x, p.y, p.z);
    query_indices.push_back (index);
  }
}

template <typename PointInT, typename PointOutT>
void
pcl_ppss::MLSSmoothing<PointInT, PointOutT>::keepValid (const std::vector<mls::ProjectionStatus>& statuses,
                                                        const pcl::Indices& query_indices, PointCloudOut& output)
{
  std::size_t kept = 0;
  for (std::size_t i = 0; i < statuses.size (); ++i)
  {
    ++status_counts_[static_cast<std::size_t> (statuses[i])];
    if (!mls::isValid (statuses[i]))
      continue;
    if (kept != i)
      output[kept] = output[i];
    corresponding_indices_.push_back (query_indices[i]);
    ++kept;
  }
  output.resize (kept);
  output.width = static_cast<std::uint32_t> (output.size ());
  output.height = 1;
  output.is_dense = true;
}

template <typename PointInT, typename PointOutT>
void
pcl_ppss::MLSSmoothing<PointInT, PointOutT>::performProcessing (PointCloudOut& output)
{
  MLSSurface<PointInT> surface;
  if (!resolveGaussianWidth () || !initSurface (surface))
    return;
  // The queries: finite points of indices_, in order.
  std::vector<Eigen::Vector3d> queries;
  pcl::Indices query_indices;
  collectQueries (queries, query_indices);
  const Eigen::Vector3d viewpoint = input_->sensor_origin_.template head<3> ().template cast<double> ();
  const auto hint_of = [&] (std::size_t i) {
    return detail::normalHintOf ((*input_)[query_indices[i]], queries[i], viewpoint);
  };

  // Each result goes straight to its slot of the output, which is then compacted in order.
  output.resize (queries.size ());
  std::vector<mls::ProjectionStatus> statuses (queries.size ());
  const CurvatureField field = curvature_field_;
  const auto sink = [&] (std::size_t i, const mls::MLSResult& result) {
    statuses[i] = result.status;
    if (!result.valid ())
      return;
    const double curvature = mls::curvatureOf (result, field);
    PointOutT& out = output[i];
    pcl::copyPoint ((*input_)[query_indices[i]], out);
    detail::writeSurfacePoint (result, curvature, out);
  };
  if (!surface.projectAll (queries, sink, hint_of, progress_))
  {
    setError ("performProcessing", "Cancelled.");
    output.clear ();
    return;
  }
  keepValid (statuses, query_indices, output);
}

#define PCL_PPSS_INSTANTIATE_MLSSmoothing(In, Out) template class pcl_ppss::MLSSmoothing<In, Out>;
