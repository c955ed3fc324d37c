// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <pcl_ppss/ppss_base_sampler.h>
#include <pcl_ppss/refine/base_selection.h>

#include <pcl/common/point_tests.h>
#include <pcl/console/print.h>

#include <cstdint>
#include <string>
#include <vector>

template <typename PointT>
pcl::Indices
pcl_ppss::PPSSBaseSampler<PointT>::referenceIndices ()
{
  const std::size_t cloud_size = input_->size ();
  std::vector<std::uint8_t> in_r (cloud_size, 0);
  for (const auto index : *indices_)
  {
    if (index < 0 || static_cast<std::size_t> (index) >= cloud_size || !pcl::isFinite ((*input_)[index]))
      ++statistics_.non_finite;
    else
      in_r[static_cast<std::size_t> (index)] = 1;
  }
  pcl::Indices reference;
  for (std::size_t i = 0; i < cloud_size; ++i)
    if (in_r[i])
      reference.push_back (static_cast<pcl::index_t> (i));
  return reference;
}

template <typename PointT>
bool
pcl_ppss::PPSSBaseSampler<PointT>::selectBase ()
{
  refine::BaseSelectionOptions options;
  options.h = width_;
  options.max_normal_deviation = max_normal_deviation_;
  options.seed = seed_;
  options.coverage_pass = coverage_pass_;
  options.cutoff = cutoff_;
  options.kernel = kernel_;
  options.threads = threads_;
  options.progress = progress_;
  std::string error = refine::checkBaseSelectionOptions (options);
  if (error.empty () && input_->empty ())
    error = "The input cloud is empty.";
  if (!error.empty ())
  {
    setError ("applyFilter", error);
    return false;
  }

  // R: the distinct finite points of indices_, in increasing index order, as a plain cloud.
  const pcl::Indices reference = referenceIndices ();
  auto positions = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  positions->reserve (reference.size ());
  for (const auto index : reference)
    positions->push_back (pcl::PointXYZ ((*input_)[index].x, (*input_)[index].y, (*input_)[index].z));
  const std::size_t non_finite = statistics_.non_finite;
  std::vector<std::size_t> chosen;
  const bool local = schedule_ == codec::LevelSchedule::Local && kernel_ == mls::WeightKernel::Compact && width_ == 0.0;
  used_base_scale_ = 1.0;
  const bool ok =
    local ? selectLocalBase (positions, options, chosen, error)
          : refine::selectBaseSet (positions, options, chosen, statistics_, error) == refine::BaseSelectionStatus::Ok;
  statistics_.non_finite = non_finite;
  statistics_.reference_points = reference.size ();
  if (!ok)
  {
    used_base_scale_ = 0.0;
    setError ("applyFilter", error);
    return false;
  }
  selection_order_.reserve (chosen.size ());
  for (const std::size_t k : chosen)
    selection_order_.push_back (reference[k]);
  return true;
}

template <typename PointT>
bool
pcl_ppss::PPSSBaseSampler<PointT>::selectLocalBase (const pcl::PointCloud<pcl::PointXYZ>::Ptr& positions,
                                                    const refine::BaseSelectionOptions& options,
                                                    std::vector<std::size_t>& chosen, std::string& error)
{
  codec::LocalReference reference;
  if (!codec::prepareLocalReference (positions, threads_, true, reference, error))
    return false;
  return codec::selectLocalBaseSet (reference, options, chosen, used_base_scale_, coverage_, statistics_, error);
}

template <typename PointT>
void
pcl_ppss::PPSSBaseSampler<PointT>::setError (const char* method, const std::string& reason)
{
  error_ = "[pcl_ppss::" + getClassName () + "::" + method + "] " + reason;
  PCL_ERROR ("[pcl_ppss::%s::%s] %s\n", getClassName ().c_str (), method, reason.c_str ());
}

template <typename PointT>
void
pcl_ppss::PPSSBaseSampler<PointT>::applyFilter (pcl::Indices& indices)
{
  indices.clear ();
  error_.clear ();
  selection_order_.clear ();
  statistics_ = PPSSBaseSamplerStatistics ();
  coverage_ = refine::Coverage ();
  used_base_scale_ = 0.0;
  if (removed_indices_)
    removed_indices_->clear ();
  const bool ok = selectBase ();
  if (!ok)
  {
    selection_order_.clear ();
    statistics_.h = 0.0;
  }

  // 0: not in indices_; 1: in indices_ and not kept; 2: kept.
  std::vector<std::uint8_t> state (input_->size (), 0);
  for (const auto index : *indices_)
    if (index >= 0 && static_cast<std::size_t> (index) < state.size ())
      state[static_cast<std::size_t> (index)] = (ok && negative_ && pcl::isFinite ((*input_)[index])) ? 2 : 1;
  for (const auto index : selection_order_)
    state[static_cast<std::size_t> (index)] = negative_ ? 1 : 2;
  for (std::size_t i = 0; i < state.size (); ++i)
  {
    if (state[i] == 2)
      indices.push_back (static_cast<pcl::index_t> (i));
    else if (state[i] == 1 && extract_removed_indices_)
      removed_indices_->push_back (static_cast<pcl::index_t> (i));
  }
}

#define PCL_PPSS_INSTANTIATE_PPSSBaseSampler(T) template class pcl_ppss::PPSSBaseSampler<T>;
