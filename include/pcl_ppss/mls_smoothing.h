// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file mls_smoothing.h
 * \brief Project every point of a cloud onto the cloud's own MLS surface (Eq. 3), with normals and
 * curvature: the PCL surface-processing stage behind the ppss_smooth tool.
 */
#pragma once

#include <pcl_ppss/mls/curvature_field.h>
#include <pcl_ppss/mls_surface.h>

#include <pcl/surface/processing.h>

#include <array>
#include <string>

namespace pcl_ppss {

/** \brief MLS smoothing with the PPSS projection operator (Fleishman et al. 2003, Sec. 3).
 *
 * Every finite input point (or every point of setIndices) is projected onto the MLS surface of the
 * input cloud. The output holds the projected points in input order, with the fields of the input
 * point copied where the types share them, and normal and curvature filled where PointOutT has them.
 * Normals agree with the input's normals when PointInT has finite ones, else they point towards
 * the input's sensor origin (PCL's convention for normal estimation).
 * Points whose projection fails (see mls::ProjectionStatus) are left out and counted; getCorrespondingIndices()
 * maps each output point to its input index.
 */
template <typename PointInT, typename PointOutT>
class MLSSmoothing : public pcl::CloudSurfaceProcessing<PointInT, PointOutT>
{
public:
  using Ptr = pcl::shared_ptr<MLSSmoothing<PointInT, PointOutT>>;
  using ConstPtr = pcl::shared_ptr<const MLSSmoothing<PointInT, PointOutT>>;
  using PointCloudOut = pcl::PointCloud<PointOutT>;
  using SearchPtr = typename pcl::search::Search<PointInT>::Ptr;

  MLSSmoothing () = default;

  /** \brief Gaussian width h (Eq. 1, 2). 0 (the default) derives it from the data: twice the mean
   * point spacing (see estimatePointSpacing); getUsedGaussianWidth() tells the value used. */
  void setGaussianWidth (double h) { h_ = h; }
  double getGaussianWidth () const { return h_; }
  double getUsedGaussianWidth () const { return used_h_; }

  /** \brief Degree of the local polynomial, 1..4 (default 2). */
  void setPolynomialOrder (int order) { order_ = order; }
  int getPolynomialOrder () const { return order_; }

  /** \brief The weight theta (default compact: mls::WeightKernel). The Gaussian is the paper's and
   * format 1's; the compact kernel needs no exp and gathers 2/3 of the neighbours. */
  void setWeightKernel (mls::WeightKernel kernel) { kernel_ = kernel; }
  mls::WeightKernel getWeightKernel () const { return kernel_; }
  /** \brief Gaussian kernel: neighbours within cutoff * h are used (default 3). */
  void setCutoff (double cutoff) { cutoff_ = cutoff; }
  double getCutoff () const { return cutoff_; }

  /** \brief Cap on the reference-plane Newton rounds (default 16; 0: linear plane). */
  void setMaxRounds (int rounds) { max_rounds_ = rounds; }
  int getMaxRounds () const { return max_rounds_; }

  /** \brief Settling steps (default 0, the paper's single step): 1 projects each result once more so
   * that the output points are fixed points of the operator (see mls::MLSParameters::max_settle_steps). */
  void setMaxSettleSteps (int steps) { max_settle_steps_ = steps; }
  int getMaxSettleSteps () const { return max_settle_steps_; }

  void setCurvatureField (CurvatureField field) { curvature_field_ = field; }
  CurvatureField getCurvatureField () const { return curvature_field_; }

  /** \brief Threads (0: OpenMP's default). The output does not depend on it. */
  void setNumberOfThreads (unsigned int threads) { threads_ = threads; }
  unsigned int getNumberOfThreads () const { return threads_; }

  void setSearchMethod (const SearchPtr& search) { search_ = search; }

  void setProgressCallback (const ProgressCallback& progress) { progress_ = progress; }

  /** \brief Like the base class's process(), but checks the input before touching it. */
  void process (PointCloudOut& output) override;

  /** \brief Input index of every output point. */
  const pcl::Indices& getCorrespondingIndices () const { return corresponding_indices_; }

  /** \brief How many of the processed points ended with each mls::ProjectionStatus (indexed by it). */
  const std::array<std::size_t, 5>& getStatusCounts () const { return status_counts_; }
  /** \brief Non-finite input points that were skipped. */
  std::size_t getSkippedNonFiniteCount () const { return skipped_non_finite_; }
  /** \brief Why the last process() produced nothing, "[pcl_ppss::MLSSmoothing::process] ..." (empty after
   * a success). */
  const std::string& getErrorMessage () const { return error_; }

protected:
  void performProcessing (PointCloudOut& output) override;
  std::string getClassName () const { return "MLSSmoothing"; }
  /** \brief Records \a reason in getErrorMessage() and prints it with PCL_ERROR. */
  void setError (const char* method, const std::string& reason);
  /** \brief used_h_: h, or the default multiple of the mean spacing; false when it cannot be derived. */
  bool resolveGaussianWidth ();
  /** \brief \a surface on the input with this stage's parameters; false when it cannot start. */
  bool initSurface (MLSSurface<PointInT>& surface);
  /** \brief The finite points of indices_, in order, and their input indices (the others are counted). */
  void collectQueries (std::vector<Eigen::Vector3d>& queries, pcl::Indices& query_indices);
  /** \brief Counts every status and compacts \a output to the valid projections, in order. */
  void keepValid (const std::vector<mls::ProjectionStatus>& statuses, const pcl::Indices& query_indices,
                  PointCloudOut& output);

  using pcl::CloudSurfaceProcessing<PointInT, PointOutT>::input_;
  using pcl::CloudSurfaceProcessing<PointInT, PointOutT>::indices_;

  double h_ = 0.0;
  double used_h_ = 0.0;
  int order_ = 2;
  double cutoff_ = 3.0;
  mls::WeightKernel kernel_ = mls::WeightKernel::Compact;
  int max_rounds_ = mls::MLSParameters ().max_rounds;
  int max_settle_steps_ = mls::MLSParameters ().max_settle_steps;
  CurvatureField curvature_field_ = CurvatureField::SurfaceVariation;
  unsigned int threads_ = 0;
  SearchPtr search_;
  ProgressCallback progress_;
  pcl::Indices corresponding_indices_;
  std::array<std::size_t, 5> status_counts_{};
  std::size_t skipped_non_finite_ = 0;
  std::string error_;
};

} // namespace pcl_ppss

#ifdef PCL_NO_PRECOMPILE
#include <pcl_ppss/impl/mls_smoothing.hpp>
#endif
