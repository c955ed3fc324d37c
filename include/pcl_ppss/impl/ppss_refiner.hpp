// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <pcl_ppss/impl/point_fields.hpp>
#include <pcl_ppss/ppss_refiner.h>
#include <pcl_ppss/refine/level_attributes.h>
#include <pcl_ppss/refine/refinement.h>

#include <pcl/common/copy_point.h>
#include <pcl/common/point_tests.h>
#include <pcl/console/print.h>
#include <pcl/type_traits.h>

#include <vector>

template <typename PointInT, typename PointOutT>
void
pcl_ppss::PPSSRefiner<PointInT, PointOutT>::process (PointCloudOut& output)
{
  output.clear ();
  hierarchy_.clear ();
  base_indices_.clear ();
  used_schedule_.clear ();
  used_h0_ = 0.0;
  used_base_scale_ = 0.0;
  skipped_non_finite_ = 0;
  skipped_reference_non_finite_ = 0;
  used_reference_width_ = 0.0;
  error_.clear ();
  if (!input_ || input_->empty ())
  {
    setError ("process", "the input cloud is missing or empty");
    return;
  }
  output.header = input_->header;
  if (!this->initCompute ())
  {
    setError ("process", "initCompute failed (invalid indices?)");
    return;
  }
  performProcessing (output);
  this->deinitCompute ();
}

template <typename PointInT, typename PointOutT>
void
pcl_ppss::PPSSRefiner<PointInT, PointOutT>::setError (const char* method, const std::string& reason)
{
  PCL_ERROR ("[pcl_ppss::%s::%s] %s.\n", getClassName ().c_str (), method, reason.c_str ());
  error_ = "[pcl_ppss::" + getClassName () + "::" + method + "] " + reason;
}

template <typename PointInT, typename PointOutT>
pcl::PointCloud<pcl::PointXYZ>::Ptr
pcl_ppss::PPSSRefiner<PointInT, PointOutT>::collectBase (std::vector<Eigen::Vector3f>& orientation)
{
  // The base set: finite points of indices_, in order, with their orientation hints.
  const Eigen::Vector3d viewpoint = input_->sensor_origin_.template head<3> ().template cast<double> ();
  auto base = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  base->reserve (indices_->size ());
  for (const auto index : *indices_)
  {
    const PointInT& p = (*input_)[index];
    if (!pcl::isFinite (p))
    {
      ++skipped_non_finite_;
      continue;
    }
    base->push_back (pcl::PointXYZ (p.x, p.y, p.z));
    base_indices_.push_back (index);
    const Eigen::Vector3d position (p.x, p.y, p.z);
    orientation.push_back (detail::normalHintOf (p, position, viewpoint).template cast<float> ());
  }
  return base;
}

template <typename PointInT, typename PointOutT>
pcl::PointCloud<pcl::PointXYZ>::Ptr
pcl_ppss::PPSSRefiner<PointInT, PointOutT>::collectReference ()
{
  if (!reference_)
    return nullptr;
  auto reference = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  reference->reserve (reference_->size ());
  for (const auto& r : *reference_)
  {
    if (pcl::isFinite (r))
      reference->push_back (pcl::PointXYZ (r.x, r.y, r.z));
    else
      ++skipped_reference_non_finite_;
  }
  return reference;
}

template <typename PointInT, typename PointOutT>
pcl_ppss::refine::RefinementSettings
pcl_ppss::PPSSRefiner<PointInT, PointOutT>::refinementSettings () const
{
  refine::RefinementSettings settings;
  settings.levels = levels_ == -1 ? 3 : levels_; // the uniform schedule's derived count
  settings.h0 = h0_;
  settings.rho0 = rho0_;
  settings.schedule = schedule_;
  settings.reference_width = reference_width_;
  settings.mls.order = order_;
  settings.mls.cutoff = cutoff_;
  settings.mls.kernel = kernel_;
  settings.mls.max_rounds = max_rounds_;
  settings.final_geometry = final_geometry_;
  settings.final_width = final_width_;
  settings.curvature_field = curvature_field_;
  settings.threads = threads_;
  settings.progress = progress_;
  settings.hook = hook_;
  settings.gains = gains_;
  settings.target_spacing = target_spacing_;
  settings.settled_ratio = settled_ratio_;
  settings.thin_after_packing = thin_after_packing_;
  settings.local_widths = local_widths_;
  settings.reference_width_at = reference_width_at_;
  return settings;
}

template <typename PointInT, typename PointOutT>
void
pcl_ppss::PPSSRefiner<PointInT, PointOutT>::performProcessing (PointCloudOut& output)
{
  std::vector<Eigen::Vector3f> orientation;
  const auto base = collectBase (orientation);
  const auto reference = collectReference ();
  const bool local = reference && level_schedule_ == codec::LevelSchedule::Local &&
                     kernel_ == mls::WeightKernel::Compact && schedule_.empty ();
  refine::RefinementRun run;
  const bool ok =
    local ? refineLocally (*base, orientation, reference, run)
          : refine::refineBaseSet (base, orientation, reference, refinementSettings (), run, hierarchy_, error_);
  used_schedule_ = run.schedule;
  used_h0_ = run.h0;
  used_reference_width_ = run.reference_width;
  if (!ok)
  {
    setError ("performProcessing", error_);
    hierarchy_.clear ();
    return;
  }
  writeOutput (output);
}

template <typename PointInT, typename PointOutT>
bool
pcl_ppss::PPSSRefiner<PointInT, PointOutT>::refineLocally (const pcl::PointCloud<pcl::PointXYZ>& base,
                                                           const std::vector<Eigen::Vector3f>& orientation,
                                                           const pcl::PointCloud<pcl::PointXYZ>::Ptr& reference,
                                                           refine::RefinementRun& run)
{
  if (levels_ < -1)
  {
    error_ = "the number of levels must be >= 0, or -1 (derived); got " + std::to_string (levels_);
    return false;
  }
  codec::LocalReference prepared;
  if (!codec::prepareLocalReference (reference, threads_, false, prepared, error_))
    return false;
  codec::LocalScheduleRequest request;
  request.levels = levels_;
  request.h0 = h0_;
  request.rho0 = rho0_;
  request.base_scale = base_scale_ > 0.0 ? base_scale_ : codec::baseScaleOfBaseSet (base, prepared.spacing);
  request.reference_width = reference_width_;
  request.threads = threads_;
  const refine::RefinementSettings settings = refinementSettings (); // a caller's target replaces R's map
  used_base_scale_ = request.base_scale;
  return codec::refineLocally (base, orientation, prepared, request, settings, run, hierarchy_, error_);
}

template <typename PointInT, typename PointOutT>
void
pcl_ppss::PPSSRefiner<PointInT, PointOutT>::writeOutput (PointCloudOut& output) const
{
  // The output: base points keep their input fields, inserted points inherit their parent's (colour
  // and intensity are then interpolated on the surface: interpolateAttributes).
  const auto& points = hierarchy_.points;
  const std::size_t base_count = hierarchy_.level_offsets[1];
  output.resize (points.size ());
  for (std::size_t k = 0; k < points.size (); ++k)
  {
    PointOutT& out = output[k];
    if (k < base_count)
      pcl::copyPoint ((*input_)[base_indices_[k]], out);
    else
      out = output[static_cast<std::size_t> (hierarchy_.parents[k])];
    out.x = points[k].x;
    out.y = points[k].y;
    out.z = points[k].z;
    if constexpr (pcl::traits::has_normal_v<PointOutT>)
    {
      out.normal_x = hierarchy_.normals[k].x ();
      out.normal_y = hierarchy_.normals[k].y ();
      out.normal_z = hierarchy_.normals[k].z ();
    }
    if constexpr (pcl::traits::has_curvature_v<PointOutT>)
      out.curvature = hierarchy_.curvatures.empty () ? 0.0f : hierarchy_.curvatures[k];
  }
  output.width = static_cast<std::uint32_t> (output.size ());
  output.height = 1;
  output.is_dense = true;
  if constexpr (detail::attributeChannels<PointOutT> () > 0)
    interpolateAttributes (output);
}

template <typename PointInT, typename PointOutT>
void
pcl_ppss::PPSSRefiner<PointInT, PointOutT>::interpolateAttributes (PointCloudOut& output) const
{
  // Colour and intensity as fields on the surface: each inserted point's from P_i around it.
  constexpr std::size_t channels = detail::attributeChannels<PointOutT> ();
  refine::AttributeTable base;
  base.channels = channels;
  base.values.resize (channels * hierarchy_.level_offsets[1]);
  for (std::size_t k = 0; k < hierarchy_.level_offsets[1]; ++k)
    detail::readAttributes (output[k], base.row (k));
  mls::MLSParameters params;
  params.kernel = kernel_;
  params.cutoff = cutoff_;
  refine::AttributeTable all;
  std::string error;
  if (!refine::interpolateLevelAttributes (hierarchy_, base, params, threads_, all, error))
  {
    PCL_WARN ("[pcl_ppss::PPSSRefiner] Attributes kept as the parents': %s.\n", error.c_str ());
    return;
  }
  for (std::size_t k = hierarchy_.level_offsets[1]; k < output.size (); ++k)
    detail::writeAttributes (all.row (k), output[k]);
}

#define PCL_PPSS_INSTANTIATE_PPSSRefiner(In, Out) template class pcl_ppss::PPSSRefiner<In, Out>;
