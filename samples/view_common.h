// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file view_common.h
 * \brief The display-independent half of ppss_view: loading a file for viewing, the colour modes and
 * their field contract, the compact cloud handed to PCL's colour handlers, and the camera option.
 *
 * Field contract (the project's tools write these fields into PCD files):
 * - \c level: the hierarchy level a point was inserted at, 0 = base set (Fleishman et al. 2003, Sec. 4);
 * - \c displacement: the signed scalar displacement Delta of the point along its predicted normal
 *   (the paper's Fig. 4 shows its magnitude);
 * - \c curvature (PCL's field), \c normal_x / \c normal_y / \c normal_z, \c rgb (or \c rgba).
 */
#pragma once

#include <pcl_ppss/io/cloud_fields.h>

#include <pcl/PCLPointCloud2.h>

#include <Eigen/Core>

#include <string>
#include <vector>

namespace pcl_ppss {
namespace tools {

/** \brief What the points are coloured by. */
enum class ColorMode
{
  Automatic,    ///< level if every input has it, else rgb if every input has it, else height
  Level,        ///< the \c level field (scalar, colormap)
  Displacement, ///< |displacement| (scalar, colormap from 0)
  Curvature,    ///< the \c curvature field (scalar, colormap)
  Normal,       ///< normal_x/y/z mapped to red/green/blue as (n + 1) / 2
  Rgb,          ///< the file's own \c rgb or \c rgba colours
  Height        ///< z (scalar, colormap)
};

/** \brief Parse a -color value (level, displacement, curvature, normal, rgb, height).
 * \return false on any other text */
bool parseColorMode (const std::string& text, ColorMode& mode);

/** \brief The -color keyword of \a mode ("auto" for Automatic). */
const char* toString (ColorMode mode);

/** \brief True for the modes drawn through a colormap and a scalar bar. */
bool isScalarMode (ColorMode mode);

/** \brief Options of loadForView. */
struct ViewLoadOptions
{
  /** \brief For progressive streams (.ppss): decode up to this level, -1 = all (a path
   * STREAM.ppss@k overrides it). Plain point clouds (.pcd, .ply) ignore it. */
  int level = -1;
};

/** \brief Load \a path for viewing, keeping every per-point field of the file.
 *
 * The one entry point for all input kinds: .pcd and .ply are read with PCL's readers; a .ppss stream
 * is decoded (PPSSCodec) to \a options.level, or to k for a path STREAM.ppss@k, with the fields
 * level and displacement.
 * Prints one clear error and returns null on a missing, unreadable or empty file, or one without
 * x, y, z. */
pcl::PCLPointCloud2::Ptr loadForView (const std::string& path, const ViewLoadOptions& options = {});

/** \brief True when \a cloud has a field called \a name. */
bool hasField (const pcl::PCLPointCloud2& cloud, const std::string& name);

/** \brief The field names of \a cloud separated by spaces (e.g. "x y z level"; pcl_ppss/io/cloud_fields.h). */
using io::fieldList;

/** \brief True when \a cloud has the field(s) that \a mode colours by (Automatic and Height: always). */
bool supportsMode (const pcl::PCLPointCloud2& cloud, ColorMode mode);

/** \brief What mode Automatic stands for on \a clouds: Level if every cloud has \c level, else Rgb if
 * every cloud has \c rgb/\c rgba, else Height. */
ColorMode resolveAutomaticMode (const std::vector<pcl::PCLPointCloud2::ConstPtr>& clouds);

/** \brief The cloud handed to PCL's handlers: its finite points only, as float32 x, y, z and one more
 * field, \c value (float32) for a scalar mode or \c rgb (packed 0x00RRGGBB) for Normal and Rgb.
 *
 * PCL 1.13's PCLPointCloud2 handlers copy every field as 4-byte floats whatever its declared type
 * (an integer \c level would come out as denormals, a double as garbage), hence the conversion.
 * \param[out] view the compact cloud, dense
 * \return the number of points dropped for non-finite coordinates */
std::size_t makeViewCloud (const pcl::PCLPointCloud2& input, ColorMode mode, pcl::PCLPointCloud2& view);

/** \brief Name of the scalar field of a view cloud. */
inline constexpr const char* view_value_field = "value";

/** \brief Extend [\a lo, \a hi] by the finite values of a view cloud's \c value field. */
void extendValueRange (const pcl::PCLPointCloud2& view, double& lo, double& hi);

/** \brief Extend the box [\a lo, \a hi] by the points of a view cloud. */
void extendBounds (const pcl::PCLPointCloud2& view, Eigen::Vector3d& lo, Eigen::Vector3d& hi);

/** \brief A camera: either an orbit around the centre of the data (-camera az,el[,zoom]) or PCL's
 * explicit camera string (-camera near,far/fx,fy,fz/px,py,pz/ux,uy,uz[/fovy], the format printed
 * by PCL's viewers on 'c', fovy in radians; window size and position, if given, are ignored). */
struct ViewCamera
{
  bool orbit = true;
  double azimuth = 0.0;   ///< degrees about +y; 0 looks from +z towards -z
  double elevation = 0.0; ///< degrees above the x-z plane
  double zoom = 1.0;      ///< > 1 moves closer
  double clip[2] = {0.01, 1000.0};
  Eigen::Vector3d focal = Eigen::Vector3d::Zero ();
  Eigen::Vector3d position = Eigen::Vector3d::UnitZ ();
  Eigen::Vector3d view_up = Eigen::Vector3d::UnitY ();
  double fovy_degrees = 30.0; ///< vertical view angle (VTK's default)
};

/** \brief Parse a -camera value into \a camera. \return false (after an error message) on bad text */
bool parseCamera (const std::string& text, ViewCamera& camera);

/** \brief Resolve an orbit camera into focal point, position, view-up and clipping range so that the
 * sphere around the box [\a lo, \a hi] fits a viewport of aspect \a aspect (width / height). */
void placeOrbitCamera (const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double aspect, ViewCamera& camera);

/** \brief The value of string option \a flag: false (after an error) when the flag is last on the
 * command line; true otherwise, \a value unchanged when the flag is absent. */
bool parseStringOption (int argc, char** argv, const char* flag, std::string& value);

/** \brief Parse "WxH" with both in [16, 16384]. */
bool parseSize (const std::string& text, int& width, int& height);

} // namespace tools
} // namespace pcl_ppss
