// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file stream_codec.h
 * \brief Encoding a point set into a .ppss stream and decoding it (Sec. 5, docs/DESIGN.md 5), over plain
 * PointXYZ clouds: the non-template core behind PPSSCodec.
 *
 * Encoding: the base set (refine::selectBaseSet, PPSSBaseSampler's core) is quantized on a grid and
 * coded; the levels are then built by refine::refineBaseSet (PPSSRefiner's core) from the *decoded* base
 * set, and every displacement is quantized inside the displacement hook, so that the encoder places
 * each point exactly where the decoder will (closed loop). Decoding runs the same refinement without a
 * reference, its hook returning the decoded values.
 */
#pragma once

#include <pcl_ppss/codec/depth_image_coder.h>
#include <pcl_ppss/codec/attribute_coder.h>
#include <pcl_ppss/codec/displacement_coder.h>
#include <pcl_ppss/codec/stream_header.h>
#include <pcl_ppss/common/progress.h>
#include <pcl_ppss/mls/curvature_field.h>
#include <pcl_ppss/pcl_ppss_export.h>
#include <pcl_ppss/refine/hierarchy.h>
#include <pcl_ppss/refine/level_attributes.h>
#include <pcl_ppss/refine/target_spacing.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace pcl_ppss {
namespace codec {

/** \brief Base-set width h of the encoder's sampler when unset: this times R's spacing (the bench's setting). */
constexpr double default_base_width_over_spacing = 3.4;
/** \brief The old name of default_base_width_over_spacing, kept for one release. */
[[deprecated ("use default_base_width_over_spacing")]] constexpr double default_base_radius_over_spacing =
  default_base_width_over_spacing;
/** \brief rho_0 when unset: this times R's spacing (three levels then end near R's density). */
constexpr double default_rho0_over_spacing = 3.2;

/** \brief What the levels are displaced toward (EncoderOptions::reference_surface). */
enum class ReferenceSurface
{
  /** \brief S_R, R's MLS surface at the ladder's width (the paper's; the default): the truth where R
   * samples a smooth surface. */
  Mls,
  /** \brief R's points themselves, linearly interpolated (refine::BuildOptions::interpolate_reference):
   * the truth where R's points are a mesh's vertices. On a smooth surface it adds the chords' error
   * (docs/DESIGN.md 5.1). */
  Points
};

/** \brief What the error bound e holds for (EncoderOptions::bound). */
enum class ErrorBound
{
  /** \brief The levels' displacements: every one within e D of its unquantized value, so the decoded
   * surface is within e D of the encoder's MLS surface (the paper's; the default). Not a bound on R's
   * points: where that surface does not fit them (vegetation, edges, outliers), they are farther. */
  Surface,
  /** \brief R's points themselves (format 7): after the surface levels, a points chunk codes R on a
   * grid of step 2 e D (EncoderOptions::point_step), so that every point of R is within e D of a decoded
   * point in every coordinate (plus half a float's spacing, the output being PCL's floats). The
   * surface is the coder's predictor (codec/point_layer_coder.h); a stream cut before the points chunk
   * decodes to the surface. */
  Points
};

/** \brief The surface's own error bound in ErrorBound::Points when EncoderOptions::surface_error_bound
 * is 0: the surface only sharpens the points' contexts, so it is coded coarsely. */
constexpr double default_points_surface_error_bound = 1e-3;
/** \brief The surface's refinement steps in ErrorBound::Points when EncoderOptions::levels is -1: the
 * levels past the first cost more bits than their contexts save the points (measured on a LiDAR tile
 * and an RGB-D frame, docs/DESIGN.md 5.6), and a given count skips the base-scale search. */
constexpr int default_points_surface_levels = 1;
/** \brief The surface's largest base scale in ErrorBound::Points when EncoderOptions::base_scale is 0
 * (less where R is too small for about 64 base points): about R / 2,000 base points. The surface is a
 * preview: its contexts save the points a few percent at most, and its points barely matter to that
 * (the points chunk moved by under 3% from scale 3 to 12 on a room scan, a LiDAR tile and an RGB-D
 * frame), while each base point costs about 20 bits. Scale 11 against 3 takes 14-26% off a stream at
 * e = 1e-3 and 2-7% at 3e-4 (docs/DESIGN.md 5.7). */
constexpr double default_points_base_scale = 11.0;

/** \brief Above this base scale the base sampler tests an even subset of R (the first point per cube
 * of R's spacing x scale / this), so that its plane tests gather as many points as at this scale. */
constexpr double largest_undecimated_base_scale = 3.0;

/** \brief EncoderOptions::color_loss of PPSSCodec and ppss_encode when no colour bound is given: the
 * luma PSNR within 0.9 dB of what the decoded points allow (issue 14's target: within 1 dB). */
constexpr double default_color_loss = 0.9;

/** \brief The (luma, chroma) bounds EncoderOptions::color_loss chooses from, coarse to fine. It stops at
 * (2, 4): 0.34 dB below the ceiling on an RGB-D frame, where finer pairs cost 30-220% more bits for the
 * last 0.3 dB (docs/RESULTS.md), and where a smooth synthetic ramp, whose ceiling is far above any
 * sensor's, would otherwise be driven to lossless colour. Finer bounds are given, not chosen. */
constexpr int color_bound_ladder[][2] = {{8, 16}, {6, 12}, {4, 12}, {4, 8}, {3, 8}, {3, 6}, {2, 6}, {2, 4}};

/** \brief How the levels' density is scheduled. */
enum class LevelSchedule
{
  Uniform, ///< every level refines everywhere: one density at the end (format 1 or 2)
  /** \brief Each region stops refining at R's own local density (format 3): R's local spacing at every
   * base point is coded in the stream (codec/spacing_coder.h) and interpolated (refine::SpacingMap). */
  Local
};

/** \brief A level refined at sampling interval rho has about this x rho as its point spacing
 * (estimatePointSpacing; measured on evenly sampled scans): the local schedule refines a region
 * while rho is above this x R's local spacing there. */
constexpr double rho_over_level_spacing = 0.8;

/** \brief The rate-distortion ladder's width of S_R (referenceWidthFor) on a clean sample: R's narrowest
 * stable fit, in units of R's spacing (the compact kernel then holds about 19 of R's points, 6
 * coefficients to fit). */
constexpr double narrowest_reference_width_over_spacing = 1.0;

/** \brief R's relative noise (RMS distance to R's MLS surface at 2 s, over s) of a clean scan: the
 * residual of a quadratic over that width (docs/DESIGN.md 5.1). */
constexpr double clean_relative_noise = 0.05;

/** \brief R's narrowest stable width of S_R, over R's spacing s, for R's relative noise \a noise (RMS
 * distance to its own MLS surface at 2 s, over s): 1 on a clean sample, widening by 6 per unit of
 * noise above clean_relative_noise, at most 3 (what it was fitted to: docs/DESIGN.md 5.1). */
PCL_PPSS_EXPORT double narrowestReferenceWidth (double noise);

/** \brief h of S_R for an error bound: the levels approximate S_R, so its smoothing is an error floor
 * that only a narrower S_R lowers. With the displacements' quantization error e D at most 2% of R's
 * spacing s, R's narrowest stable width (narrowestReferenceWidth (\a noise) x s); from 20% of s up,
 * the default 2 s (default_h_over_spacing, or the narrowest when that is wider), where quantization
 * dominates and a wider S_R costs fewer bits; log-linear in between. Lowering e never widens it. */
PCL_PPSS_EXPORT double referenceWidthFor (double error_abs, double spacing, double noise = 0.0);

/** \brief The encoder's own check of its reconstruction (EncoderOptions::base_scale): at least this
 * share of R's points (the lower end of what the local schedule aims at)... */
constexpr double least_point_ratio = 0.95;
/** \brief ... and at most this share of R's points in a hole (refine::hole_radius_over_spacing; an
 * evenly sampled scan's default encoding has about 0.4-1.4%). */
constexpr double most_hole_share = 0.02;
/** \brief At most this many finer base scales are tried, each 2^(-1/3) x the one before. */
constexpr int max_base_scale_steps = 2;
/** \brief No finer base scale is tried where the base grid (the base bound's e D) keeps fewer than this
 * share of the sampled base points: the grid, not the sampler, limits the base set there. */
constexpr double least_kept_base_share = 0.99;
/** \brief ... unless it keeps fewer than this share: then it has collapsed whole parts of R into a few
 * cells (two spheres 10,000 radii apart keep 33 of 578), which the fine base grid mends at a finer
 * scale. The sensor clouds whose grids merge at e = 5e-3 keep 38-89%. */
constexpr double least_limited_base_share = 0.25;

/** \brief Everything the encoder can be told; zeros derive a value (see each field). */
struct EncoderOptions
{
  double error_bound = 1e-4;     ///< e: every displacement within e D of the unquantized one (D: box diagonal)
  double base_error_bound = 0.0; ///< every base point within this x D of its input point; 0: error_bound
  /** \brief Refinement steps L; -1: 3 with the uniform schedule, with the local one as many as R's
   * densest region needs (at most max_stream_levels); with ErrorBound::Points,
   * default_points_surface_levels. */
  int levels = -1;
  LevelSchedule schedule = LevelSchedule::Local; ///< with the Gaussian kernel (format 1): always uniform
  double base_width = 0.0; ///< Gaussian width h of the base sampler (Sec. 4.2); 0: 3.4 x spacing(R) x the base scale
  double max_normal_deviation = 0.01; ///< epsilon of the base sampler
  std::uint64_t seed = 0x5eed;        ///< the base sampler's seed
  double sampling_interval = 0.0;     ///< rho_0; 0: 3.2 x spacing(R) x the base scale
  /** \brief The derived base width and rho_0 (those left 0 above) are this x their defaults; 0: chosen
   * by the encoder. With the local schedule, derived levels and no refine region it starts at 1 and,
   * while its reconstruction falls short of R (refine::measureCoverage: fewer than
   * least_point_ratio x R's points, or more than most_hole_share of R's points in a hole), encodes
   * again a third of an octave finer, at most max_base_scale_steps times (where the base set was too
   * coarse for R's thin or noisy parts; progress then starts again from 0); else 1. The search stops
   * where a finer scale cannot add base points: where the base grid keeps fewer than
   * least_kept_base_share of the sampled base points (that scale is kept). A scale found short
   * stops at its coverage measure: its attributes and stream are never coded, so the outputs are those
   * of one encoding at the scale chosen (bit for bit), but its base set and levels were built in full
   * (what the measure needs: neither is predicted from a partial encoding, docs/DESIGN.md 5.1). */
  double base_scale = 0.0;
  double gaussian_width = 0.0;  ///< h_0; 0: 2 x spacing of the decoded base set
  double reference_width = 0.0; ///< h of S_R; 0: referenceWidthFor (e D, R's local spacing, R's noise)
  /** \brief What the levels are displaced toward (encoder only; the decoder is the same). */
  ReferenceSurface reference_surface = ReferenceSurface::Mls;
  int polynomial_order = 2;
  /** \brief The weight of every fit: compact (format 2, the default) or Gaussian (format 1). */
  mls::WeightKernel kernel = mls::WeightKernel::Compact;
  double cutoff = 3.0; ///< Gaussian kernel only: neighbours within cutoff x h
  /** \brief Newton rounds on Eq. (1) of every fit, 0..64 (the header's plane rounds, which the decoder
   * repeats). 16 (the default) iterates to convergence; 1, one step from the weighted covariance plane,
   * measured at -1.2% to +1.0% of the bits and 4-7% fewer decode instructions, with Metro errors up to
   * 3% higher or 10% lower (docs/DESIGN.md 9.1). */
  int max_rounds = 16;
  ContextMode context_mode = ContextMode::Neighbourhood;
  unsigned int threads = 0;  ///< 0: OpenMP's default; the stream never depends on it
  ProgressCallback progress; ///< thousandths of the whole encoding; false cancels
  /** \brief The attribute of R to code (format 4, with the local schedule and the compact kernel only);
   * None: none, and the stream is the same as without these fields. */
  AttributeKind attribute_kind = AttributeKind::None;
  /** \brief One row per point of R, in R's order: r, g, b (0..255, rounded) or one intensity. */
  refine::AttributeTable attributes;
  double color_error = 0.0;  ///< bound on the luma Y of every decoded colour, in levels: an integer 0..127
  double chroma_error = 0.0; ///< bound on Co and Cg, in levels: an integer 0..127 (0 and 0: lossless colour)
  /** \brief Colour only, when > 0 (dB, at most 20): color_error and chroma_error are chosen per cloud
   * instead, the coarsest pair of color_bound_ladder whose decoded colours' luma PSNR (symmetric,
   * eval::attributePsnr's) is within this of the ceiling, the PSNR of R's colours moved onto the
   * decoded points by nearest neighbour; the finest pair when none is. */
  double color_loss = 0.0;
  double intensity_error = 0.0; ///< bound on every decoded intensity, in its units: (0, 1e20] for an intensity
  /** \brief What the bounds are measured from. false: every decoded row is within them of the row of
   * its nearest point of R (0 and 0: R's colours exactly). true: of the mean of that row and the rows
   * of the points of R whose nearest decoded point it is (recolouring, as MPEG's point-cloud codecs do):
   * a smoother field, closer to R's colours in the symmetric measure (eval::attributePsnr) and cheaper
   * to code, but no longer R's own values. The decoder does not depend on it. */
  bool blend_attribute_targets = false;
  /** \brief Refine only within this region (formats 5, 6; a tile's own box): the levels' points beyond
   * it, farther than its margin x rho, are neither added nor projected, and the base set keeps only
   * its points within margin x rho_0 (the encoder's choice; all of them when fewer than 3 are).
   * Empty: everywhere. */
  std::optional<RefineRegion> refine_region;
  /** \brief What error_bound holds for: the surface (the default) or R's own points (format 7). */
  ErrorBound bound = ErrorBound::Surface;
  /** \brief ErrorBound::Points: the points grid's step, absolute; 0: 2 e D. A cloud whose coordinates
   * are multiples of it (measured on a grid; the box's corner is one) decodes to its own points. */
  double point_step = 0.0;
  /** \brief ErrorBound::Points: the error bound of the surface levels (relative to D, as error_bound);
   * 0: the larger of error_bound and default_points_surface_error_bound. */
  double surface_error_bound = 0.0;
  /** \brief ErrorBound::Points: code how many of R's points share a grid cell (false: one decoded point
   * per occupied cell, duplicates merged, as MPEG's G-PCC does by default). */
  bool keep_duplicates = false;
  /** \brief ErrorBound::Points: where R's points (in R's order) lay on their sensor's image, for an
   * organized cloud (an RGB-D frame). With it, the points chunk codes them as a depth image wherever that
   * holds the bound and is smaller than the octree (docs/DESIGN.md 5.8); null: the octree alone. Used
   * only with the derived point_step and without keep_duplicates. */
  std::shared_ptr<const PixelGrid> pixels;
};

/** \brief Everything the decoder can be told. */
struct DecoderOptions
{
  int max_level = -1; ///< decode levels 0..max_level (-1: all the stream holds)
  unsigned int threads = 0;
  /** \brief Refuse streams that announce more points in total (a guard for untrusted input). */
  std::size_t max_points = std::size_t{1} << 26;
  /** \brief Normals and curvature of the decoded surface: from the levels' own projections (format 8)
   * or one more projection of every point onto S_{P_L} (formats 1-7, or \c final_pass); false: the
   * reference planes' normals, no curvature. */
  bool final_geometry = true;
  /** \brief Format 8: the final projection anyway (formats 1-7 always have it). Ignored when a points
   * chunk is decoded: its contexts need the normals the encoder saw. */
  bool final_pass = false;
  CurvatureField curvature_field = CurvatureField::SurfaceVariation;
  /** \brief The band filter on the decoded levels (refine::filterHierarchy): level gain g_i on the
   * displacements of level i + 1; empty or all 1: none. The stream is decoded unfiltered first. */
  std::vector<double> level_gains;
  /** \brief Reference-free levels after the decoded ones, only where \c target_spacing asks
   * (refine::refineAdaptively); 0: none. */
  int adaptive_levels = 0;
  refine::TargetSpacing target_spacing;
  /** \brief A point budget for the adaptive levels (refine::AdaptiveOptions::max_points); 0: none. */
  std::size_t adaptive_max_points = 0;
  ProgressCallback progress;
  /** \brief Skip a format-4 stream's attribute chunks by their length, without decoding (or checking)
   * them: the geometry is the same as a full decode's. */
  bool geometry_only = false;
  /** \brief Decode a format-7 stream's points chunk (DecodedPoints) when every level was decoded;
   * false: the surface only. Not with level gains or adaptive levels (the points are R's, not a band). */
  bool points_layer = true;
};

/** \brief R's points decoded from a format-7 stream's points chunk (ErrorBound::Points). */
struct DecodedPoints
{
  bool present = false; ///< the chunk was decoded (false: no chunk, not asked for, or a prefix without it)
  std::vector<Eigen::Vector3f> positions; ///< grid cell positions in Morton order, repeated by their counts
  /** \brief Each point's normal: the least-squares plane's through the decoded points within 2 of their
   * spacings, oriented along its nearest surface point's normal (that normal where fewer than 6 points
   * are near). */
  std::vector<Eigen::Vector3f> normals;
  /** \brief Each point's nearest decoded surface point (an index into the decoded hierarchy). */
  std::vector<std::uint32_t> nearest;
  /** \brief A format-7 stream's colour or intensity at each point: its nearest surface point's row
   * (the points chunk codes no attribute); empty when the attributes were not decoded. */
  refine::AttributeTable attributes;
};

/** \brief The attributes decoded from a format-4 stream (or the encoder's reconstruction of them). */
struct DecodedAttributes
{
  AttributeKind kind = AttributeKind::None;
  /** \brief r, g, b (0..255) or the intensity: one row per point of the prefix P_levels of the decoded
   * points, in their order (all of them when every attribute chunk was decoded; with adaptive levels,
   * their points' rows are interpolated, refine::predictLevelAttributes). Empty when kind is None. */
  refine::AttributeTable values;
  /** \brief The coded levels whose attribute chunks were decoded (-1: none; 0: the base set's only). */
  int levels = -1;
};

/** \brief One level of a stream. */
struct LevelCodeStatistics
{
  double rho = 0.0, h = 0.0;
  std::size_t symbols = 0;            ///< coded symbols: insertions and left-out candidates
  std::size_t points = 0;             ///< inserted points
  std::size_t bytes = 0;              ///< the whole chunk (tag, length, CRC, counts, coded bytes)
  std::size_t attribute_bytes = 0;    ///< the level's attribute chunk (format 4; 0 when none or not read)
  double bits_per_displacement = 0.0; ///< 8 x bytes / points
};

/** \brief Sizes and rates of a stream, filled by encoding and by decoding. */
struct CodecStatistics
{
  std::size_t input_points = 0;  ///< |R|
  std::size_t output_points = 0; ///< points of the levels coded (encoder) or decoded (decoder)
  std::size_t base_points = 0;
  std::size_t header_bytes = 0;
  std::size_t base_bytes = 0;              ///< the base chunk
  std::size_t spacing_bytes = 0;           ///< the spacing chunk (format 3; 0 otherwise)
  std::size_t base_attribute_bytes = 0;    ///< the base set's attribute chunk (format 4; 0 otherwise)
  std::size_t attribute_bytes = 0;         ///< all attribute chunks read or written (whole chunks)
  bool local_schedule = false;             ///< the stream's levels follow a coded spacing map (format 3)
  std::size_t total_bytes = 0;             ///< of the whole stream (encoder) or of what was decoded (decoder)
  std::vector<LevelCodeStatistics> levels; ///< coded (encoder) or decoded (decoder) levels
  int levels_in_stream = 0;                ///< levels the header announces
  bool truncated = false;                  ///< the stream ended before the levels asked for
  double diagonal = 0.0;
  double error_bound = 0.0;           ///< e
  double displacement_step = 0.0;     ///< 2 e D
  double guaranteed_error = 0.0;      ///< e D: bound on every displacement's quantization error
  double grid_step = 0.0;             ///< base-set grid step
  double reference_width = 0.0;       ///< h of S_R the encoder used (encoder only; local: at R's mean spacing)
  double relative_noise = 0.0;        ///< R's noise over its spacing (encoder only; see narrowestReferenceWidth)
  double base_guaranteed_error = 0.0; ///< sqrt(3)/2 x grid step: bound on every base point's error
  double bits_per_input_point = 0.0;
  double bits_per_output_point = 0.0;
  double mean_bits_per_displacement = 0.0; ///< all level chunks' bits / inserted points
  double base_scale = 1.0;                 ///< the base scale used (encoder only; EncoderOptions::base_scale)
  bool interpolated_reference = false;     ///< displaced toward R's points (encoder only; reference_surface)
  /** \brief How the reconstruction covers R (refine::measureCoverage of 10,000 of R's points); encoder
   * only, measured when it chooses the base scale, else zeros. */
  double point_ratio = 0.0, hole_share = 0.0;
  /** \brief The points chunk (format 7; zeros otherwise): its whole size, its grid step (absolute),
   * its cells and points. And R's points off its MLS surface, where the fit does not represent R
   * (mls::summarizeResiduals: farther from S_R than 3 x R's robust noise; vegetation, edges, outliers),
   * measured by every encoding with the local schedule, stored in the points chunk. */
  std::size_t points_bytes = 0, points_cells = 0, points_count = 0, off_surface_points = 0;
  /** \brief The points chunk codes a depth image (PixelGrid), not the octree of its grid's cells. */
  bool points_image = false;
  double point_step = 0.0;
  double seconds = 0.0;
};

/** \brief Encodes the finite cloud \a reference; \a reconstruction is what a decoder will output
 * (bit for bit). False (\a error set) on bad input or options, or when cancelled. */
PCL_PPSS_EXPORT bool encodePointSet (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference,
                                     const EncoderOptions& options, std::vector<std::uint8_t>& stream,
                                     refine::Hierarchy& reconstruction, CodecStatistics& statistics,
                                     std::string& error);

/** \brief encodePointSet, with the attributes a decoder will output (bit for bit) in
 * \a reconstruction_attributes when options.attribute_kind is not None. */
PCL_PPSS_EXPORT bool encodePointSet (const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& reference,
                                     const EncoderOptions& options, std::vector<std::uint8_t>& stream,
                                     refine::Hierarchy& reconstruction, DecodedAttributes& reconstruction_attributes,
                                     CodecStatistics& statistics, std::string& error);

/** \brief Decodes a stream, or a prefix of one: the base set and the complete levels it holds
 * (statistics.levels says how many; statistics.truncated is set when it held fewer than asked for).
 * False (\a error set) on a stream that is not ppss, of another version, corrupt (CRC or content), or
 * cut inside its header or base set; never reads outside \a data. */
PCL_PPSS_EXPORT bool decodePointSet (const std::uint8_t* data, std::size_t size, const DecoderOptions& options,
                                     refine::Hierarchy& result, CodecStatistics& statistics, std::string& error);

/** \brief decodePointSet, with a format-4 stream's attributes in \a attributes (kind None for other
 * streams and with options.geometry_only). A stream cut inside a level's attribute chunk decodes that
 * level's geometry; \a attributes then covers the levels before it (docs/FORMAT.md, "Attribute chunk"). */
PCL_PPSS_EXPORT bool decodePointSet (const std::uint8_t* data, std::size_t size, const DecoderOptions& options,
                                     refine::Hierarchy& result, DecodedAttributes& attributes,
                                     CodecStatistics& statistics, std::string& error);

/** \brief decodePointSet, with a format-7 stream's points in \a points (when options.points_layer and
 * every level was decoded). A stream cut inside the points chunk decodes to the surface (points.present
 * false, statistics.truncated set). */
PCL_PPSS_EXPORT bool decodePointSet (const std::uint8_t* data, std::size_t size, const DecoderOptions& options,
                                     refine::Hierarchy& result, DecodedAttributes& attributes, DecodedPoints& points,
                                     CodecStatistics& statistics, std::string& error);

/** \brief The header and the per-level sizes of a stream without decoding it (what ppss_info prints);
 * a cut stream lists its complete levels (statistics.truncated set). False on what decodePointSet
 * rejects before decoding (header, base chunk, a level chunk's CRC). */
PCL_PPSS_EXPORT bool describeStream (const std::uint8_t* data, std::size_t size, StreamHeader& header,
                                     CodecStatistics& statistics, std::string& error);

} // namespace codec
} // namespace pcl_ppss
