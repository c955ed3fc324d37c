// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <pcl_ppss/impl/point_fields.hpp>
#include <pcl_ppss/impl/point_spacing.hpp>
#include <pcl_ppss/point_spacing.h>
#include <pcl_ppss/ppss_refiner.h>
#include <pcl_ppss/refine/band_filter.h>
#include <pcl_ppss/refine/hierarchy_builder.h>

#include <pcl/common/copy_point.h>
#include <pcl/common/point_tests.h>
#include <pcl/console/print.h>
#include <pcl/type_traits.h>

#include <algorithm>

template <typename PointInT, typename PointOutT>
void
pcl_ppss::PPSSRefiner<PointInT, PointOutT>::process (PointCloudOut& output)
{
  output.clear ();
  hierarchy_.clear ();
  base_indices_.clear ();
  used_schedule_.clear ();
  used_h0_ = 0.0;
  skipped_non_finite_ = 0;
  skipped_reference_non_finite_ = 0;
  used_reference_h_ = 0.0;
  error_.clear ();
  if (!input_ || input_->empty ())
  {
    error_ = "the input cloud is missing or empty";
    PCL_ERROR ("[pcl_ppss::PPSSRefiner::process] The input cloud is missing or empty.\n");
    return;
  }
  output.header = input_->header;
  if (!this->initCompute ())
  {
    error_ = "initCompute failed (invalid indices?)";
    return;
  }
  performProcessing (output);
  this->deinitCompute ();
}

template <typename PointInT, typename PointOutT>
bool
pcl_ppss::PPSSRefiner<PointInT, PointOutT>::makeSchedule (std::size_t base_size, double base_spacing)
{
  if (!schedule_.empty ())
  {
    used_schedule_ = schedule_;
    used_h0_ = schedule_.front ().h;
    return true;
  }
  if (levels_ < 0)
  {
    error_ = "the number of levels must be >= 0 (got " + std::to_string (levels_) + ")";
    return false;
  }
  double h0 = h0_;
  if (h0 == 0.0)
  {
    h0 = default_h_over_spacing * base_spacing;
    if (!(h0 > 0.0))
    {
      error_ = "cannot derive h_0 from a base set of " + std::to_string (base_size) +
               " points (fewer than 9, or no extent); set it with setGaussianWidth()";
      return false;
    }
  }
  used_h0_ = h0;
  const double rho0 = rho0_ == 0.0 ? 0.25 * h0 : rho0_;
  used_schedule_ = refine::halvingSchedule (levels_, rho0, h0);
  return true;
}

template <typename PointInT, typename PointOutT>
void
pcl_ppss::PPSSRefiner<PointInT, PointOutT>::performProcessing (PointCloudOut& output)
{
  // The base set: finite points of indices_, in order, with their orientation hints.
  const Eigen::Vector3d viewpoint = input_->sensor_origin_.template head<3> ().template cast<double> ();
  auto base = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  std::vector<Eigen::Vector3f> orientation;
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
  pcl::PointCloud<pcl::PointXYZ>::Ptr reference;
  if (reference_)
  {
    reference = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
    reference->reserve (reference_->size ());
    for (const auto& r : *reference_)
    {
      if (pcl::isFinite (r))
        reference->push_back (pcl::PointXYZ (r.x, r.y, r.z));
      else
        ++skipped_reference_non_finite_;
    }
    used_reference_h_ = reference_h_ > 0.0 ? reference_h_ : default_h_over_spacing * estimatePointSpacing (*reference);
    if (!(used_reference_h_ > 0.0))
    {
      error_ = "the reference cloud has " + std::to_string (reference->size ()) +
               " finite points and no usable spacing (fewer than 9, or no extent); set its width with "
               "setReferenceGaussianWidth()";
      PCL_ERROR ("[pcl_ppss::PPSSRefiner::performProcessing] %s.\n", error_.c_str ());
      return;
    }
  }
  if (base->size () < 3)
  {
    error_ = "the base set has " + std::to_string (base->size ()) + " finite points; at least 3 are needed";
    PCL_ERROR ("[pcl_ppss::PPSSRefiner::performProcessing] The base set has %zu finite points; at least 3 are "
               "needed.\n",
               base->size ());
    return;
  }
  const bool need_spacing = schedule_.empty () && h0_ == 0.0;
  if (!makeSchedule (base->size (), need_spacing ? estimatePointSpacing (*base) : 0.0))
  {
    PCL_ERROR ("[pcl_ppss::PPSSRefiner::performProcessing] %s.\n", error_.c_str ());
    return;
  }

  if (!refine::areFiniteGains (gains_)) // before the build: filterHierarchy would refuse them after it
  {
    error_ = "every level gain must be finite";
    PCL_ERROR ("[pcl_ppss::PPSSRefiner::performProcessing] %s.\n", error_.c_str ());
    return;
  }

  refine::BuildOptions options;
  options.mls.order = order_;
  options.mls.cutoff = cutoff_;
  options.mls.kernel = kernel_;
  options.mls.max_rounds = max_rounds_;
  options.schedule = used_schedule_;
  options.reference_h = used_reference_h_;
  if (final_geometry_)
    options.final_h = getUsedFinalGaussianWidth ();
  options.curvature_field = curvature_field_;
  options.threads = threads_;
  options.displacement_hook = hook_;
  options.progress = progress_;
  options.target_spacing = target_spacing_;
  options.settled_ratio = settled_ratio_;
  options.thin_after_packing = thin_after_packing_;
  options.local_widths = local_widths_;
  options.reference_width_at = reference_width_at_;
  // Gains 0 on every level keep nothing of the displacements: the result is the reference-free
  // upsampling (bit for bit), so the reference is not even read.
  const bool all_zero = !hook_ && !used_schedule_.empty () && gains_.size () >= used_schedule_.size () &&
                        std::all_of (gains_.begin (), gains_.begin () + static_cast<std::ptrdiff_t> (used_schedule_.size ()),
                                     [] (double g) { return g == 0.0; });
  if (all_zero)
  {
    reference.reset ();
    options.reference_h = 0.0;
  }
  const bool filtering = !all_zero && !refine::isIdentityGains (gains_);
  refine::BandFilterOptions filter;
  if (filtering)
  {
    filter.gains = gains_;
    filter.mls = options.mls;
    filter.final_h = options.final_h;
    filter.curvature_field = curvature_field_;
    filter.threads = threads_;
    options.final_h = 0.0; // the filter's own final pass gives the output geometry
    if (progress_)
    { // building: the first two thirds, filtering: the rest
      options.progress = [this] (std::size_t done, std::size_t total) { return progress_ (2 * done, 3 * total); };
      filter.progress = [this] (std::size_t done, std::size_t total) { return progress_ (2 * total + done, 3 * total); };
    }
  }
  if (!refine::buildHierarchy (base, orientation, reference, options, hierarchy_, error_))
  {
    PCL_ERROR ("[pcl_ppss::PPSSRefiner::performProcessing] %s.\n", error_.c_str ());
    hierarchy_.clear ();
    return;
  }
  if (filtering)
  {
    refine::Hierarchy filtered;
    if (!refine::filterHierarchy (hierarchy_, filter, filtered, error_))
    {
      PCL_ERROR ("[pcl_ppss::PPSSRefiner::performProcessing] %s.\n", error_.c_str ());
      hierarchy_.clear ();
      return;
    }
    hierarchy_ = std::move (filtered);
  }

  // The output: base points keep their input fields, inserted points inherit their parent's.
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
}

#define PCL_PPSS_INSTANTIATE_PPSSRefiner(In, Out) template class pcl_ppss::PPSSRefiner<In, Out>;
