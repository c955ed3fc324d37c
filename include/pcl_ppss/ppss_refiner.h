// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file ppss_refiner.h
 * \brief The progressive refinement of a point set surface (Fleishman et al. 2003, Sec. 4.1): a PCL
 * surface-processing stage that turns a base set into levels of inserted, displaced points.
 */
#pragma once

#include <pcl_ppss/codec/local_hierarchy.h>
#include <pcl_ppss/mls/curvature_field.h>
#include <pcl_ppss/mls_surface.h>
#include <pcl_ppss/point_spacing.h>
#include <pcl_ppss/refine/hierarchy.h>
#include <pcl_ppss/refine/level_schedule.h>
#include <pcl_ppss/refine/refinement.h>
#include <pcl_ppss/refine/target_spacing.h>

#include <pcl/surface/processing.h>

#include <string>
#include <vector>

namespace pcl_ppss {

/** \brief Refines a point set P_0 level by level (Sec. 4.1); with a reference cloud R each inserted
 * point carries one scalar displacement towards R's MLS surface (Eq. 4, 6), without one the class is
 * an MLS upsampler (Delta = 0, the paper's Fig. 3 and 8).
 *
 * Input: the base set (setInputCloud / setIndices; typically PPSSBaseSampler's output, but any point
 * set works). Output: P_L in PointOutT, ordered by level (base set first, in input order), with the
 * fields of the input point copied (inserted points inherit those of the point that produced them,
 * except colour r, g, b and intensity: those are interpolated on S_{P_i} with the MLS weights, see
 * refine/level_attributes.h), and normal and curvature of the final surface S_{P_L} where PointOutT has them. getHierarchy()
 * holds the per-level offsets, the displacement and parent of every point, and per-level statistics.
 *
 * Schedule (setLevelSchedule): by default, with a reference cloud and the compact kernel, the encoder's
 * local schedule without quantization (codec::localRefinementSettings, docs/DESIGN.md 5.1 and 8): rho_0
 * is 3.2 x R's spacing x the base scale (setBaseScale; derived from the base set, so that
 * PPSSBaseSampler's output is refined as the encoder refines it), h_0 twice the base set's spacing,
 * each region stops refining at R's own density there (R's spacing map at the base points), the
 * levels are as many as R's densest region needs, and S_R's width follows R's local spacing; the base
 * set and the levels are then PPSSCodec's, up to its quantization. The uniform schedule (or the
 * Gaussian kernel, no reference cloud, or an explicit setSchedule()): setNumberOfLevels(L) (3 when
 * derived), setGaussianWidth(h_0), setSamplingInterval(rho_0) with both halved at every level (the
 * paper's default) everywhere; h_0 defaults to twice the base set's point spacing and rho_0 to h_0 / 4,
 * so that each level has about four times the points of the one before (the first step fewer when P_0
 * is packed tighter than rho_0 / 2). Keeping h halved even when rho_0 is set smaller relative to P_0
 * (the bench's configuration) is what measured best, against h_i = 2 rho_{i-1} (docs/DESIGN.md 4).
 *
 * The result is bit-identical for any number of threads. setDisplacementHook() sees every displacement
 * before its point is placed (the codec quantizes there).
 */
template <typename PointInT, typename PointOutT>
class PPSSRefiner : public pcl::CloudSurfaceProcessing<PointInT, PointOutT>
{
public:
  using Ptr = pcl::shared_ptr<PPSSRefiner<PointInT, PointOutT>>;
  using ConstPtr = pcl::shared_ptr<const PPSSRefiner<PointInT, PointOutT>>;
  using PointCloudIn = pcl::PointCloud<PointInT>;
  using PointCloudInConstPtr = typename PointCloudIn::ConstPtr;
  using PointCloudOut = pcl::PointCloud<PointOutT>;

  PPSSRefiner () = default;

  /** \brief The reference cloud R the levels approach; null (the default) makes an upsampler. */
  void setReferenceCloud (const PointCloudInConstPtr& reference) { reference_ = reference; }
  const PointCloudInConstPtr& getReferenceCloud () const { return reference_; }

  /** \brief How the levels are scheduled (default codec::LevelSchedule::Local; see the class). */
  void setLevelSchedule (codec::LevelSchedule schedule) { level_schedule_ = schedule; }
  codec::LevelSchedule getLevelSchedule () const { return level_schedule_; }
  /** \brief The local schedule's base scale (codec::EncoderOptions::base_scale): rho_0 is 3.2 x R's
   * spacing x it; 0 (the default) derives it from the base set (codec::baseScaleOfBaseSet). */
  void setBaseScale (double scale) { base_scale_ = scale; }
  double getBaseScale () const { return base_scale_; }
  /** \brief The base scale the last process() used (0: not the local schedule). */
  double getUsedBaseScale () const { return used_base_scale_; }

  /** \brief Refinement steps L: the output is P_L. -1 (the default) derives it: as many as R's densest
   * region needs with the local schedule, 3 with the uniform one. */
  void setNumberOfLevels (int levels) { levels_ = levels; }
  int getNumberOfLevels () const { return levels_; }
  /** \brief h_0, the Gaussian width of S_{P_0}; 0 (default) derives it: twice the base set's spacing. */
  void setGaussianWidth (double h0) { h0_ = h0; }
  double getGaussianWidth () const { return h0_; }
  /** \brief The h_0 the last process() used (derived or given). */
  double getUsedGaussianWidth () const { return used_h0_; }
  /** \brief rho_0, the sampling interval of the first step; 0 (default) derives it: h_0 / 4. */
  void setSamplingInterval (double rho0) { rho0_ = rho0; }
  double getSamplingInterval () const { return rho0_; }
  /** \brief An explicit (rho_i, h_i) per step, overriding the three setters above; empty: halving. */
  void setSchedule (const std::vector<refine::LevelParameters>& schedule) { schedule_ = schedule; }
  const std::vector<refine::LevelParameters>& getSchedule () const { return schedule_; }
  /** \brief The schedule the last process() used. */
  const std::vector<refine::LevelParameters>& getUsedSchedule () const { return used_schedule_; }

  /** \brief Width of the fits g_R to the reference: the h of S_R, R's own MLS surface, at every level
   * (Sec. 4: the levels approach one surface S_R). 0 (default) derives it as for MLSSmoothing: twice R's
   * point spacing. getUsedReferenceGaussianWidth() tells the value used. */
  void setReferenceGaussianWidth (double h) { reference_width_ = h; }
  double getReferenceGaussianWidth () const { return reference_width_; }
  double getUsedReferenceGaussianWidth () const { return used_reference_width_; }

  /** \brief Degree of the local polynomials, 1..4 (default 2). */
  void setPolynomialOrder (int order) { order_ = order; }
  int getPolynomialOrder () const { return order_; }
  /** \brief The weight theta (default compact: mls::WeightKernel). The Gaussian is the paper's and
   * format 1's; the compact kernel needs no exp and gathers 2/3 of the neighbours. */
  void setWeightKernel (mls::WeightKernel kernel) { kernel_ = kernel; }
  mls::WeightKernel getWeightKernel () const { return kernel_; }
  /** \brief Gaussian kernel: neighbours within cutoff * h are used (default 3). */
  void setCutoff (double cutoff) { cutoff_ = cutoff; }
  double getCutoff () const { return cutoff_; }
  /** \brief Cap on the reference-plane rounds (default 16). */
  void setMaxRounds (int rounds) { max_rounds_ = rounds; }
  int getMaxRounds () const { return max_rounds_; }

  /** \brief Project every output point once more onto S_{P_L} for its normal and curvature
   * (default true); off, normals are the reference planes' and curvature is 0. */
  void setComputeFinalGeometry (bool compute) { final_geometry_ = compute; }
  bool getComputeFinalGeometry () const { return final_geometry_; }
  /** \brief Width of S_{P_L}; 0 (default): 2 rho_{L-1}, twice the spacing of the last level's points. */
  void setFinalGaussianWidth (double h) { final_width_ = h; }
  double getFinalGaussianWidth () const { return final_width_; }
  /** \brief The width of S_{P_L} the last process() used or would have used (given or derived). */
  double getUsedFinalGaussianWidth () const
  {
    if (final_width_ > 0.0)
      return final_width_;
    return used_schedule_.empty () ? used_h0_ : default_h_over_spacing * used_schedule_.back ().rho;
  }
  void setCurvatureField (CurvatureField field) { curvature_field_ = field; }
  CurvatureField getCurvatureField () const { return curvature_field_; }

  /** \brief Threads (0: OpenMP's default). The output does not depend on it. */
  void setNumberOfThreads (unsigned int threads) { threads_ = threads; }
  unsigned int getNumberOfThreads () const { return threads_; }
  /** \brief Progress (done, total), from the calling thread; returning false cancels. */
  void setProgressCallback (const ProgressCallback& progress) { progress_ = progress; }
  /** \brief Sees every displacement, in acceptance order, and returns the one to place (see
   * refine::DisplacementHook). With the local schedule, as in the encoder, the positions it sees are
   * relative to the reference cloud's box corner. */
  void setDisplacementHook (const refine::DisplacementHook& hook) { hook_ = hook; }

  /** \brief The band filter, by its level gains: gain g_i on the displacements of level i + 1 (missing entries: 1),
   * applied to the finished hierarchy (refine::filterHierarchy): 0 removes a band, > 1 enhances it.
   * Unit gains give the plain result bit for bit; all-zero gains the reference-free upsampling of the
   * base set with the uniform schedule (without a displacement hook the reference is then not read at
   * all; the local schedule still reads R's spacing map, so its levels end where R's density does).
   * getHierarchy() is then the filtered one. */
  void setLevelGains (const std::vector<double>& gains) { gains_ = gains; }
  const std::vector<double>& getLevelGains () const { return gains_; }
  /** \brief Adaptive refinement: every step keeps only the candidates where \a target asks for a finer
   * spacing than the level has (refine::TargetSpacing, e.g. refine::viewDistanceSpacing); empty
   * (default): uniform levels, or with the local schedule R's own spacing map (which a target replaces). */
  void setTargetSpacing (const refine::TargetSpacing& target) { target_spacing_ = target; }
  /** \brief Settled points are not projected (refine::BuildOptions::settled_ratio); default 0. */
  void setSettledRatio (double ratio) { settled_ratio_ = ratio; }
  /** \brief Thin by the target after packing (refine::BuildOptions::thin_after_packing); default false. */
  void setThinAfterPacking (bool after) { thin_after_packing_ = after; }
  /** \brief Local widths of S_{P_i} (refine::BuildOptions::local_widths); default false. */
  void setLocalWidths (bool local) { local_widths_ = local; }
  /** \brief A local width of S_R (refine::BuildOptions::reference_width_at); empty (default): one width. */
  void setReferenceWidthField (const std::function<double (const Eigen::Vector3d&)>& width)
  {
    reference_width_at_ = width;
  }

  /** \brief Like the base class's process(), but checks the input before touching it. */
  void process (PointCloudOut& output) override;

  /** \brief Levels, displacements, parents and statistics of the last process(). */
  const refine::Hierarchy& getHierarchy () const { return hierarchy_; }
  /** \brief Moves the hierarchy of the last process() out, without a copy (getHierarchy() is then empty). */
  refine::Hierarchy takeHierarchy () { return std::move (hierarchy_); }
  /** \brief Input index of each base point (the first getHierarchy().level_offsets[1] output points). */
  const pcl::Indices& getBaseIndices () const { return base_indices_; }
  /** \brief Non-finite points skipped in the input and in the reference. */
  std::size_t getSkippedNonFiniteCount () const { return skipped_non_finite_; }
  std::size_t getSkippedReferenceNonFiniteCount () const { return skipped_reference_non_finite_; }
  /** \brief Why the last process() produced nothing, "[pcl_ppss::PPSSRefiner::process] ..." (empty after
   * a success). */
  const std::string& getErrorMessage () const { return error_; }

protected:
  /** \brief The local schedule's refinement of this run (codec::refineLocally) into hierarchy_; false
   * (error_ set) when it cannot be derived or fails. */
  bool refineLocally (const pcl::PointCloud<pcl::PointXYZ>& base, const std::vector<Eigen::Vector3f>& orientation,
                      const pcl::PointCloud<pcl::PointXYZ>::Ptr& reference, refine::RefinementRun& run);
  /** \brief The stages of a run: the base set, R, refine::refineBaseSet, the output cloud. */
  void performProcessing (PointCloudOut& output) override;
  /** \brief The finite points of indices_ (their indices into base_indices_), with the direction
   * each normal should agree with (the point's normal, else towards the sensor origin). */
  pcl::PointCloud<pcl::PointXYZ>::Ptr collectBase (std::vector<Eigen::Vector3f>& orientation);
  /** \brief The finite points of the reference cloud, or null without one. */
  pcl::PointCloud<pcl::PointXYZ>::Ptr collectReference ();
  /** \brief The setters' values, as the refinement core takes them. */
  refine::RefinementSettings refinementSettings () const;
  /** \brief The hierarchy as PointOutT: base points keep their fields, inserted ones inherit their parent's. */
  void writeOutput (PointCloudOut& output) const;
  /** \brief Colour and intensity of the inserted points, interpolated on the surface (refine/level_attributes.h). */
  void interpolateAttributes (PointCloudOut& output) const;
  std::string getClassName () const { return "PPSSRefiner"; }
  /** \brief Records \a reason in getErrorMessage() and prints it with PCL_ERROR. */
  void setError (const char* method, const std::string& reason);

  using pcl::CloudSurfaceProcessing<PointInT, PointOutT>::input_;
  using pcl::CloudSurfaceProcessing<PointInT, PointOutT>::indices_;

  PointCloudInConstPtr reference_;
  codec::LevelSchedule level_schedule_ = codec::LevelSchedule::Local;
  double base_scale_ = 0.0;
  double used_base_scale_ = 0.0;
  int levels_ = -1;
  double h0_ = 0.0;
  double used_h0_ = 0.0;
  double rho0_ = 0.0;
  std::vector<refine::LevelParameters> schedule_;
  std::vector<refine::LevelParameters> used_schedule_;
  double reference_width_ = 0.0;
  double used_reference_width_ = 0.0;
  int order_ = 2;
  double cutoff_ = 3.0;
  mls::WeightKernel kernel_ = mls::WeightKernel::Compact;
  int max_rounds_ = mls::MLSParameters ().max_rounds;
  bool final_geometry_ = true;
  double final_width_ = 0.0;
  CurvatureField curvature_field_ = CurvatureField::SurfaceVariation;
  unsigned int threads_ = 0;
  ProgressCallback progress_;
  refine::DisplacementHook hook_;
  std::vector<double> gains_;
  refine::TargetSpacing target_spacing_;
  double settled_ratio_ = 0.0;
  bool thin_after_packing_ = false;
  bool local_widths_ = false;
  std::function<double (const Eigen::Vector3d&)> reference_width_at_;
  refine::Hierarchy hierarchy_;
  pcl::Indices base_indices_;
  std::size_t skipped_non_finite_ = 0;
  std::size_t skipped_reference_non_finite_ = 0;
  std::string error_;
};

} // namespace pcl_ppss

#ifdef PCL_NO_PRECOMPILE
#include <pcl_ppss/impl/ppss_refiner.hpp>
#endif
