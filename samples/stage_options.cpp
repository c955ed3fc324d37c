// SPDX-License-Identifier: BSD-3-Clause
#include "stage_options.h"

#include "tool_common.h"

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace pcl_ppss {
namespace tools {

namespace {

/** Comma-separated finite numbers after \a flag; false (error printed) when present but malformed or
 * of a count other than \a count (0: any count >= 1). */
bool
parseNumberList (int argc, char** argv, const char* flag, std::size_t count, std::vector<double>& values, bool& present)
{
  present = false;
  const int at = pcl::console::find_argument (argc, argv, flag);
  if (at < 0)
    return true;
  present = true;
  if (at + 1 >= argc || argv[at + 1][0] == '\0')
  {
    pcl::console::print_error ("%s needs a value.\n", flag);
    return false;
  }
  values.clear ();
  const std::string given = argv[at + 1];
  std::stringstream text (given);
  std::string item;
  // getline yields no empty item after a last comma: "1,2," is refused here, as "1,,2" is below.
  bool malformed = given.back () == ',';
  while (!malformed && std::getline (text, item, ','))
  {
    char* end = nullptr;
    const double v = std::strtod (item.c_str (), &end);
    malformed = item.empty () || *end != '\0' || !std::isfinite (v);
    if (!malformed)
      values.push_back (v);
  }
  if (malformed)
  {
    pcl::console::print_error ("%s %s: expected comma-separated finite numbers.\n", flag, argv[at + 1]);
    return false;
  }
  if (values.empty () || (count > 0 && values.size () != count))
  {
    pcl::console::print_error ("%s %s: expected %s numbers.\n", flag, argv[at + 1],
                               count > 0 ? std::to_string (count).c_str () : "one or more");
    return false;
  }
  return true;
}

} // namespace

const std::vector<std::string>&
targetSpacingFlags ()
{
  static const std::vector<std::string> flags = {
    "-view_point", "-view_angle", "-roi", "-roi_spacing", "-roi_grade", "-curvature_spacing", "-curvature_scale"};
  return flags;
}

const char*
targetSpacingHelp ()
{
  return "  -view_point x,y,z [-view_angle a]  view-dependent: points about a radians apart as seen\n"
         "                   from x,y,z (default 0.002): dense near the eye, coarse far from it\n"
         "  -roi x0,y0,z0,x1,y1,z1 -roi_spacing s [-roi_grade g]  spacing s in the box, growing by g\n"
         "                   per unit of distance outside it (default 0.1; 0: nothing outside)\n"
         "  -curvature_spacing s [-curvature_scale c]  spacing s / (1 + c |H|) (default c = 10 s)\n"
         "                   (several of these: the finest at each place)\n";
}

bool
parseGainsOption (int argc, char** argv, std::vector<double>& gains)
{
  bool present = false;
  std::vector<double> values;
  if (!parseNumberList (argc, argv, "-gains", 0, values, present))
    return false;
  const std::string error = pcl_ppss::gainsError ("-gains", values);
  if (!error.empty ())
  {
    pcl::console::print_error ("%s.\n", error.c_str ());
    return false;
  }
  if (present)
    gains = values;
  return true;
}

bool
parseTargetSpacingOptions (int argc, char** argv, refine::TargetSpacing& target, std::string& description)
{
  target = {};
  description.clear ();
  std::vector<refine::TargetSpacing> targets;
  std::vector<double> eye, box;
  bool has_eye = false, has_box = false;
  double angle = 0.002, roi_spacing = 0.0, grade = 0.1, curvature_spacing = 0.0, curvature_scale = 0.0;
  if (!parseNumberList (argc, argv, "-view_point", 3, eye, has_eye) ||
      !parseNumberList (argc, argv, "-roi", 6, box, has_box) ||
      !parseDoubleOption (argc, argv, "-view_angle", angle, 1e-9, 1.0) ||
      !parseDoubleOption (argc, argv, "-roi_spacing", roi_spacing, 0.0, 1e30) ||
      !parseDoubleOption (argc, argv, "-roi_grade", grade, 0.0, 1e30) ||
      !parseDoubleOption (argc, argv, "-curvature_spacing", curvature_spacing, 0.0, 1e30) ||
      !parseDoubleOption (argc, argv, "-curvature_scale", curvature_scale, 0.0, 1e30))
    return false;
  const auto given = [&] (const char* flag) { return pcl::console::find_argument (argc, argv, flag) >= 0; };
  if (given ("-view_angle") && !has_eye)
  {
    pcl::console::print_error ("-view_angle needs -view_point.\n");
    return false;
  }
  if (has_box != (roi_spacing > 0.0) || (given ("-roi_grade") && !has_box))
  {
    pcl::console::print_error ("-roi and -roi_spacing (> 0) go together (and -roi_grade needs them).\n");
    return false;
  }
  if (given ("-curvature_scale") && !(curvature_spacing > 0.0))
  {
    pcl::console::print_error ("-curvature_scale needs -curvature_spacing (> 0).\n");
    return false;
  }
  char text[256];
  if (has_eye)
  {
    targets.push_back (refine::viewDistanceSpacing ({eye[0], eye[1], eye[2]}, angle));
    std::snprintf (text, sizeof (text), "view point (%g, %g, %g), angle %g; ", eye[0], eye[1], eye[2], angle);
    description += text;
  }
  if (has_box)
  {
    const Eigen::Vector3d lo (std::min (box[0], box[3]), std::min (box[1], box[4]), std::min (box[2], box[5]));
    const Eigen::Vector3d hi (std::max (box[0], box[3]), std::max (box[1], box[4]), std::max (box[2], box[5]));
    targets.push_back (refine::boxSpacing (lo, hi, roi_spacing, grade));
    std::snprintf (text, sizeof (text), "box (%g, %g, %g)-(%g, %g, %g), spacing %g, grade %g; ", lo.x (), lo.y (),
                   lo.z (), hi.x (), hi.y (), hi.z (), roi_spacing, grade);
    description += text;
  }
  if (curvature_spacing > 0.0)
  {
    const double scale = given ("-curvature_scale") ? curvature_scale : 10.0 * curvature_spacing;
    targets.push_back (refine::curvatureSpacing (curvature_spacing, scale));
    std::snprintf (text, sizeof (text), "curvature: spacing %g / (1 + %g |H|); ", curvature_spacing, scale);
    description += text;
  }
  if (targets.empty ())
    return true;
  description.resize (description.size () - 2);
  if (targets.size () == 1)
    target = targets.front ();
  else
    target = [targets] (const refine::SpacingQuery& q) {
      double finest = targets.front () (q);
      for (std::size_t i = 1; i < targets.size (); ++i)
        finest = std::min (finest, targets[i](q));
      return finest;
    };
  return true;
}

bool
parseNumberListOption (int argc, char** argv, const char* flag, std::size_t count, std::vector<double>& values,
                       bool& present)
{
  return parseNumberList (argc, argv, flag, count, values, present);
}

bool
parseAttributeErrorOptions (int argc, char** argv, int& luma, int& chroma, bool& color_given, double& intensity,
                            bool& intensity_given)
{
  std::vector<double> bounds;
  bool present = false;
  if (!parseNumberList (argc, argv, "-color_error", 0, bounds, present))
    return false;
  if (present)
  {
    const bool whole = std::all_of (bounds.begin (), bounds.end (),
                                    [] (double b) { return b >= 0.0 && b <= 127.0 && std::floor (b) == b; });
    if (bounds.size () > 2 || !whole)
    {
      pcl::console::print_error ("-color_error: expected y or y,c, whole numbers of 8-bit levels in 0..127 (the "
                                 "luma bound, then the chroma bound; 0,0 is lossless).\n");
      return false;
    }
    luma = static_cast<int> (bounds[0]);
    chroma = bounds.size () == 2 ? static_cast<int> (bounds[1]) : std::min (127, 2 * luma);
    color_given = true;
  }
  if (pcl::console::find_argument (argc, argv, "-intensity_error") >= 0)
  {
    if (!parseDoubleOption (argc, argv, "-intensity_error", intensity, 1e-12, 1e20))
      return false;
    intensity_given = true;
  }
  return true;
}

} // namespace tools
} // namespace pcl_ppss
