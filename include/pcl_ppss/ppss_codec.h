// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file ppss_codec.h
 * \brief The compressed progressive point set surface (Fleishman et al. 2003, Sec. 5): encode a
 * cloud into a .ppss stream, decode a stream (or any prefix of it) to a chosen level.
 */
#pragma once

#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/refine/hierarchy.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <limits>
#include <string>

namespace pcl_ppss {

/** \brief Encodes a point cloud R as a base set plus one quantized displacement per inserted point,
 * and decodes such streams (docs/FORMAT.md).
 *
 * Encoding samples the base set from R (PPSSBaseSampler), quantizes it on a grid (every base point
 * within base error bound x D of its input point, D the bounding-box diagonal) and codes it as an
 * octree; PPSSRefiner then builds the levels from the *decoded* base set towards R, each displacement
 * quantized with step 2 e D (within e D of the unquantized one) and range coded with contexts the
 * decoder can rebuild. The decoder runs the same refiner, so its output equals the encoder's
 * reconstruction (getHierarchy() after encode()) bit for bit, for any thread count on either side.
 *
 * decode() to max_level k returns P_k; a stream cut anywhere after its base set decodes the complete
 * levels it holds (getStatistics().levels.size() says how many). Corrupt, foreign, wrong-version or
 * header-truncated input is rejected with getErrorMessage() set (and one PCL_ERROR printed).
 *
 * xyz are coded, and the colour (rgb/rgba) or intensity of a PointT that has one (format 4; see
 * setColorError, setIntensityError, setCodeAttributes): the decoded points carry xyz, normal and
 * curvature of the decoded surface, and the decoded colour or intensity, where PointOutT has them.
 * Other fields (e.g. label) are not coded.
 */
template <typename PointT>
class PPSSCodec
{
public:
  using PointCloud = pcl::PointCloud<PointT>;
  using PointCloudPtr = typename PointCloud::Ptr;
  using PointCloudConstPtr = typename PointCloud::ConstPtr;

  /** \brief e: each displacement's quantization error is at most e D (default 1e-4). */
  void setErrorBound (double e) { encoder_.error_bound = e; }
  double getErrorBound () const { return encoder_.error_bound; }
  /** \brief What the error bound holds for: the surface (codec::ErrorBound::Surface, the default) or the
   * input's own points (codec::ErrorBound::Points, format 7: every input point within e D of a decoded
   * point in every coordinate; decode() then returns those points). */
  void setErrorTarget (codec::ErrorBound target) { encoder_.bound = target; }
  codec::ErrorBound getErrorTarget () const { return encoder_.bound; }
  /** \brief ErrorBound::Points: the points grid's step, absolute (0, the default: 2 e D); a cloud whose
   * coordinates are multiples of it (from its bounding box's corner) decodes to its own points. */
  void setPointStep (double step) { encoder_.point_step = step; }
  /** \brief ErrorBound::Points: the surface levels' own error bound (0, the default: derived). */
  void setSurfaceErrorBound (double e) { encoder_.surface_error_bound = e; }
  /** \brief ErrorBound::Points: one decoded point per input point (true), or per occupied grid cell
   * (false, the default: duplicates merged). */
  void setKeepDuplicates (bool keep) { encoder_.keep_duplicates = keep; }
  /** \brief Whether decode() returns a format-7 stream's points (default) or its surface levels. */
  void setDecodePoints (bool decode) { decoder_.points_layer = decode; }
  /** \brief Each base point within this x D of its input point; 0 (default): the error bound. */
  void setBaseErrorBound (double e) { encoder_.base_error_bound = e; }
  double getBaseErrorBound () const { return encoder_.base_error_bound; }
  /** \brief Refinement steps L; -1 (default): derived (3 with the uniform schedule; with the local
   * one, as many as R's densest region needs). */
  void setNumberOfLevels (int levels) { encoder_.levels = levels; }
  int getNumberOfLevels () const { return encoder_.levels; }
  /** \brief Gaussian width h of the base sampler; 0 (default): codec::default_base_width_over_spacing x
   * spacing(R). */
  void setBaseGaussianWidth (double h) { encoder_.base_width = h; }
  double getBaseGaussianWidth () const { return encoder_.base_width; }
  /** \brief Old names of setBaseGaussianWidth and getBaseGaussianWidth, kept for one release. */
  [[deprecated ("use setBaseGaussianWidth")]] void setBaseSearchRadius (double h) { setBaseGaussianWidth (h); }
  [[deprecated ("use getBaseGaussianWidth")]] double getBaseSearchRadius () const { return getBaseGaussianWidth (); }
  /** \brief rho_0; 0 (default): codec::default_rho0_over_spacing x spacing(R). */
  void setSamplingInterval (double rho0) { encoder_.sampling_interval = rho0; }
  double getSamplingInterval () const { return encoder_.sampling_interval; }
  /** \brief The derived base width and rho_0 x \a scale; 0 (default): chosen by the encoder
   * (codec::EncoderOptions::base_scale). */
  void setBaseScale (double scale) { encoder_.base_scale = scale; }
  /** \brief With setErrorTarget (Points): where each finite point of the clouds to encode lay on its
   * sensor's image, for a cloud whose non-finite points were removed (codec::EncoderOptions::pixels);
   * an organized cloud (height > 1) gives its own. Null (default): none. */
  void setPixelGrid (std::shared_ptr<const codec::PixelGrid> pixels) { encoder_.pixels = std::move (pixels); }
  double getBaseScale () const { return encoder_.base_scale; }
  /** \brief h_0; 0 (default): twice the decoded base set's spacing. */
  void setGaussianWidth (double h0) { encoder_.gaussian_width = h0; }
  double getGaussianWidth () const { return encoder_.gaussian_width; }
  /** \brief Width of S_R; 0 (default): codec::referenceWidthFor the error bound (1-2 x R's spacing). */
  void setReferenceGaussianWidth (double h) { encoder_.reference_width = h; }
  double getReferenceGaussianWidth () const { return encoder_.reference_width; }
  /** \brief What the levels are displaced toward (codec::ReferenceSurface; default Mls). */
  void setReferenceSurface (codec::ReferenceSurface surface) { encoder_.reference_surface = surface; }
  codec::ReferenceSurface getReferenceSurface () const { return encoder_.reference_surface; }
  /** \brief Degree m of every local polynomial (default 2). */
  void setPolynomialOrder (int order) { encoder_.polynomial_order = order; }
  int getPolynomialOrder () const { return encoder_.polynomial_order; }
  /** \brief Newton rounds on Eq. (1) of every fit, 0..64 (default 16; codec::EncoderOptions::max_rounds). */
  void setMaxRounds (int rounds) { encoder_.max_rounds = rounds; }
  int getMaxRounds () const { return encoder_.max_rounds; }
  /** \brief Local (default: each region stops at R's own density; format 3) or uniform (format 2, or
   * format 1 with the Gaussian kernel, which needs it). */
  void setLevelSchedule (codec::LevelSchedule schedule) { encoder_.schedule = schedule; }
  codec::LevelSchedule getLevelSchedule () const { return encoder_.schedule; }
  /** \brief The weight of every fit (default compact, format 3 or 2; Gaussian: format 1, with the
   * uniform schedule only). */
  void setWeightKernel (mls::WeightKernel kernel) { encoder_.kernel = kernel; }
  mls::WeightKernel getWeightKernel () const { return encoder_.kernel; }
  void setCutoff (double cutoff) { encoder_.cutoff = cutoff; }
  double getCutoff () const { return encoder_.cutoff; }
  /** \brief The base sampler's seed (default 0x5eed). */
  void setSeed (std::uint64_t seed) { encoder_.seed = seed; }
  std::uint64_t getSeed () const { return encoder_.seed; }
  /** \brief The entropy coder's contexts (default codec::ContextMode::Neighbourhood). */
  void setContextMode (codec::ContextMode mode) { encoder_.context_mode = mode; }
  codec::ContextMode getContextMode () const { return encoder_.context_mode; }
  /** \brief Threads of encoding and decoding (0: OpenMP's default); the results never depend on it. */
  void setNumberOfThreads (unsigned int threads)
  {
    encoder_.threads = threads;
    decoder_.threads = threads;
  }
  unsigned int getNumberOfThreads () const { return encoder_.threads; }
  /** \brief (done, total) during encode() and decode(); returning false cancels. */
  void setProgressCallback (const ProgressCallback& progress)
  {
    encoder_.progress = progress;
    decoder_.progress = progress;
  }
  /** \brief Colour bounds of encode() for a PointT with rgb/rgba, in 8-bit levels (integers 0..127): on
   * the luma Y and on the chroma Co, Cg of every decoded colour (YCoCg-R; 0 and 0: lossless). Given
   * bounds replace the default, which chooses them per cloud (setColorLoss). */
  void setColorError (int luma, int chroma)
  {
    encoder_.color_error = luma;
    encoder_.chroma_error = chroma;
    encoder_.color_loss = 0.0;
  }
  /** \brief The colour bounds chosen per cloud (codec::EncoderOptions::color_loss): the coarsest pair
   * of codec::color_bound_ladder whose luma PSNR is within \a db of what the decoded positions allow.
   * Default codec::default_color_loss (0.9 dB); 0 takes the bounds of setColorError. */
  void setColorLoss (double db) { encoder_.color_loss = db; }
  double getColorLoss () const { return encoder_.color_loss; }
  /** \brief Bound on every decoded intensity (PointT with intensity), in its units; 0 (default):
   * 1/1000 of the input's intensity range (at least 1e-6). */
  void setIntensityError (double e) { intensity_error_ = e; }
  /** \brief Whether the colour or intensity bounds are measured from a blend of the input's values near
   * each decoded point instead of its nearest input point's (codec::EncoderOptions::blend_attribute_targets;
   * default false). */
  void setBlendAttributeTargets (bool blend) { encoder_.blend_attribute_targets = blend; }
  /** \brief Whether encode() codes the colour or intensity of a PointT that has one (format 4; default
   * true); false codes the geometry only. Colour wins when PointT has both. */
  void setCodeAttributes (bool code) { code_attributes_ = code; }
  /** \brief Colour bounds of encode() (setColorError; with setColorLoss, what the stream's header
   * says): luma, then chroma. */
  int getLumaError () const { return static_cast<int> (encoder_.color_error); }
  int getChromaError () const { return static_cast<int> (encoder_.chroma_error); }
  /** \brief The intensity bound of encode() (setIntensityError; 0: derived from the input's range). */
  double getIntensityError () const { return intensity_error_; }
  /** \brief Whether decode() also decodes a stream's colour or intensity when PointOutT has no field for
   * it (default false: the attribute chunks are then skipped), into getDecodedAttributes(); for callers
   * that write the fields themselves, as the tools do into a pcl::PCLPointCloud2. */
  void setKeepAttributes (bool keep) { keep_attributes_ = keep; }
  bool getKeepAttributes () const { return keep_attributes_; }
  /** \brief decode() refuses streams announcing more points (default 2^26): a guard for untrusted input. */
  void setMaxDecodedPoints (std::size_t points) { decoder_.max_points = points; }
  std::size_t getMaxDecodedPoints () const { return decoder_.max_points; }
  /** \brief Normals and curvature of the decoded surface (default on): from the levels' own projections
   * (format 8), or one more projection per point (older formats, or setFinalPass). */
  void setComputeNormals (bool compute) { decoder_.final_geometry = compute; }
  /** \brief Format 8: the normals and curvature from one more projection per point onto the decoded
   * surface, as formats 1-7 have them (default off; codec::DecoderOptions::final_pass). */
  void setFinalPass (bool final_pass) { decoder_.final_pass = final_pass; }
  bool getFinalPass () const { return decoder_.final_pass; }
  void setCurvatureField (CurvatureField field) { decoder_.curvature_field = field; }
  /** \brief The band filter on what decode() returns, by its level gains: gain g_i on the displacements of level
   * i + 1 (refine::filterHierarchy; missing entries 1): 0 smooths a band away, > 1 enhances it. */
  void setLevelGains (const std::vector<double>& gains) { decoder_.level_gains = gains; }
  const std::vector<double>& getLevelGains () const { return decoder_.level_gains; }
  /** \brief decode() adds \a levels reference-free levels after the decoded ones, only where \a target
   * asks (refine::refineAdaptively, e.g. refine::viewDistanceSpacing for a view), and, with
   * \a max_points > 0, no more points in all than that (the last level that does not fit keeps the
   * points the target wants most); 0 levels: none. The coded levels are always decoded whole: the
   * stream cannot be followed otherwise. */
  void setAdaptiveRefinement (int levels, const refine::TargetSpacing& target, std::size_t max_points = 0)
  {
    decoder_.adaptive_levels = levels;
    decoder_.target_spacing = target;
    decoder_.adaptive_max_points = max_points;
  }

  /** \brief Encodes the finite points of \a cloud into \a out; false (getErrorMessage()) on failure,
   * and then nothing is written. */
  bool encode (const PointCloud& cloud, std::ostream& out);
  /** \brief Encodes into \a stream (replaced); false (getErrorMessage()) on failure, and then \a stream is empty. */
  bool encode (const PointCloud& cloud, std::vector<std::uint8_t>& stream);

  /** \brief pcl::io::OctreePointCloudCompression's call, so that a pipeline switches codecs by its
   * type alone: encode (*cloud, out). Returns false (getErrorMessage()) for a null cloud or a failure,
   * where the octree codec returns nothing. */
  bool encodePointCloud (const PointCloudConstPtr& cloud, std::ostream& out);
  /** \brief pcl::io::OctreePointCloudCompression's call: every level of the stream in \a in (read to
   * its end) into \a cloud, allocated when null. One cloud per std::istream: a .ppss stream does not
   * carry its own length (any prefix of it decodes), so several clouds in one std::istream need a
   * framing of their own (e.g. a length before each). */
  bool decodePointCloud (std::istream& in, PointCloudPtr& cloud);

  /** \brief Decodes levels 0..max_level (-1: all) of the stream in \a in into \a out. */
  template <typename PointOutT>
  bool decode (std::istream& in, pcl::PointCloud<PointOutT>& out, int max_level = -1);
  /** \brief Decodes levels 0..max_level (-1: all) of the \a size bytes at \a data (a stream in memory,
   * or a prefix of one) into \a out. */
  template <typename PointOutT>
  bool decode (const std::uint8_t* data, std::size_t size, pcl::PointCloud<PointOutT>& out, int max_level = -1);

  /** \brief Sizes and rates of the last encode() or decode(). */
  const codec::CodecStatistics& getStatistics () const { return statistics_; }
  /** \brief The levels of the last encode() (what a decoder reproduces) or decode(). */
  const refine::Hierarchy& getHierarchy () const { return hierarchy_; }
  /** \brief Why the last encode() or decode() failed, "[pcl_ppss::PPSSCodec::decode] ..." (empty after a
   * success). */
  const std::string& getErrorMessage () const { return error_; }
  /** \brief The colour or intensity rows of the last decode() (kind None when the stream has none, or
   * when they were skipped: PointOutT without the field and setKeepAttributes (false)), or the
   * encoder's reconstruction of them after encode(). */
  const codec::DecodedAttributes& getDecodedAttributes () const { return attributes_; }
  /** \brief A format-7 stream's points from the last decode() (present false otherwise). */
  const codec::DecodedPoints& getDecodedPoints () const { return points_; }
  /** \brief Non-finite points of the last encode()'s input, left out. */
  std::size_t getSkippedNonFiniteCount () const { return skipped_non_finite_; }

protected:
  std::string getClassName () const { return "PPSSCodec"; }
  /** \brief Prefixes error_ (the reason) with the class and \a method, and prints it with PCL_ERROR. */
  void reportError (const char* method);
  /** \brief The encoder's attribute rows (and kind, bound) from the finite points of \a cloud. */
  void collectAttributes (const PointCloud& cloud, codec::EncoderOptions& options) const;

private:
  codec::EncoderOptions encoder_ = [] {
    codec::EncoderOptions o;
    o.color_error = 3;
    o.chroma_error = 8;
    o.color_loss = codec::default_color_loss;
    return o;
  }();
  double intensity_error_ = 0.0;
  bool code_attributes_ = true;
  bool keep_attributes_ = false;
  codec::DecodedAttributes attributes_;
  codec::DecodedPoints points_;
  codec::DecoderOptions decoder_;
  codec::CodecStatistics statistics_;
  refine::Hierarchy hierarchy_;
  std::string error_;
  std::size_t skipped_non_finite_ = 0;
};

/** \brief The first \a count points of a hierarchy (all by default; P_k for hierarchy.prefixSize (k)):
 * xyz, and normal and curvature where PointOutT has them, the other fields default. */
template <typename PointOutT>
void hierarchyToCloud (const refine::Hierarchy& hierarchy, pcl::PointCloud<PointOutT>& out,
                       std::size_t count = std::numeric_limits<std::size_t>::max ());

/** \brief A format-7 stream's decoded points into \a out: xyz, normal where PointOutT has one (curvature 0),
 * and their colour or intensity rows where PointOutT has the field. */
template <typename PointOutT>
void decodedPointsToCloud (const codec::DecodedPoints& points, codec::AttributeKind kind,
                           pcl::PointCloud<PointOutT>& out);

/** \brief A format-4 stream's decoded colour (r, g, b; alpha 255) or intensity into the points of
 * \a out that have rows, where PointOutT has the field; nothing for another kind. */
template <typename PointOutT>
void writeDecodedAttributes (const codec::DecodedAttributes& attributes, pcl::PointCloud<PointOutT>& out);

} // namespace pcl_ppss

#include <pcl_ppss/impl/ppss_codec.hpp>
