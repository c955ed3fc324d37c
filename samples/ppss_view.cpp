// SPDX-License-Identifier: BSD-3-Clause
// ppss_view: show point clouds side by side, one viewport each (like Fig. 7 of Fleishman et al. 2003,
// the levels of one model), coloured by a per-point field (level, |displacement|, curvature, normal,
// rgb or height) with one common colour scale; interactive, or an off-screen PNG with -screenshot.
#include "tool_common.h"
#include "view_common.h"

#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/console/time.h>
#include <pcl/visualization/common/common.h>
#include <pcl/visualization/pcl_visualizer.h>
#include <pcl/visualization/point_cloud_color_handlers.h>
#include <pcl/visualization/point_cloud_geometry_handlers.h>

#include <vtkCamera.h>
#include <vtkCoordinate.h>
#include <vtkImageData.h>
#include <vtkLookupTable.h>
#include <vtkPNGWriter.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkTextProperty.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>
#include <vector>
#include <unistd.h>

using namespace pcl::console;
namespace viz = pcl::visualization;
using pcl_ppss::tools::ColorMode;

namespace {

/** \brief The colormap of every scalar mode: blue (low) through green to red (high). PCL's "JET" runs
 * the other way (red = low), its "JET_INVERSE" is the usual jet. */
constexpr viz::LookUpTableRepresentationProperties colormap = viz::PCL_VISUALIZER_LUT_JET_INVERSE;

void
printHelp (const char* name)
{
  print_info ("Usage: %s IN [IN2 ...] [options]\n"
              "  Shows each IN (.pcd or .ply, any fields, or a .ppss stream: STREAM.ppss decodes all its\n"
              "  levels, STREAM.ppss@k levels 0..k) in its own viewport, side by side, with one camera for\n"
              "  all and one colour scale (drawn as a legend) for scalar colourings.\n"
              "Options:\n"
              "  -color MODE       level | displacement | curvature | normal | rgb | height\n"
              "                    level: the hierarchy level of each point (0 = base set);\n"
              "                    displacement: |Delta|, the magnitude of the signed displacement, from 0;\n"
              "                    curvature: PCL's curvature field; normal: normal_x/y/z as (n+1)/2 in RGB;\n"
              "                    rgb: the file's rgb/rgba; height: z.\n"
              "                    Default: level if every input has it, else rgb if every input has\n"
              "                    it, else height.\n"
              "  -screenshot F.png render off-screen, write F.png and exit (needs an X display: on a\n"
              "                    machine without one, run under xvfb-run -a)\n"
              "  -size WxH         window (and picture) size in pixels (default 1024x768)\n"
              "  -camera az,el[,zoom]\n"
              "                    orbit the centre of the data's bounding box: azimuth about +y and\n"
              "                    elevation in degrees, zoom > 1 closer (default 0,0: from +z looking\n"
              "                    towards -z, +y up, the whole box in view)\n"
              "  -camera near,far/fx,fy,fz/px,py,pz/ux,uy,uz[/fovy]\n"
              "                    PCL's camera string (as printed by PCL's viewers on 'c'; fovy in\n"
              "                    radians; a window size/position after it is ignored, see -size)\n"
              "  -point_size n     point size in pixels, 1..64 (default 2)\n"
              "  -range lo,hi      the colour scale of a scalar colouring (default: the data's\n"
              "                    range over all inputs); values outside take the end colours\n"
              "  -h, --help        this text\n"
              "Interactive keys are PCL's (h in the window lists them; u shows the colour scale).\n",
              name);
}

/** \brief Title of the colour scale of \a mode. */
const char*
legendTitle (ColorMode mode)
{
  switch (mode)
  {
  case ColorMode::Level:
    return "level";
  case ColorMode::Displacement:
    return "|displacement|";
  case ColorMode::Curvature:
    return "curvature";
  default:
    return "height (z)";
  }
}

/** \brief Add a horizontal colour scale for [lo, hi] in the strip [0, strip] of the window (renderer 0
 * spans the window; the viewports leave that strip free). */
void
addLegend (viz::PCLVisualizer& viewer, ColorMode mode, double lo, double hi, double strip)
{
  vtkSmartPointer<vtkLookupTable> table;
  viz::getColormapLUT (colormap, table);
  table->SetRange (lo, hi);
  auto bar = vtkSmartPointer<vtkScalarBarActor>::New ();
  bar->SetLookupTable (table);
  bar->SetOrientationToHorizontal ();
  bar->SetTitle (legendTitle (mode));
  const bool integral = mode == ColorMode::Level && hi - lo <= 10.0;
  bar->SetNumberOfLabels (integral ? static_cast<int> (std::lround (hi - lo)) + 1 : 5);
  bar->SetLabelFormat (integral ? "%.0f" : "%-#.3g");
  bar->GetPositionCoordinate ()->SetCoordinateSystemToNormalizedViewport ();
  bar->SetPosition (0.2, 0.02 * strip);
  bar->SetPosition2 (0.6, 0.96 * strip);
  for (vtkTextProperty* text : {bar->GetTitleTextProperty (), bar->GetLabelTextProperty ()})
  {
    text->SetColor (1.0, 1.0, 1.0);
    text->ShadowOff ();
    text->ItalicOff ();
  }
  viewer.getRendererCollection ()->GetFirstRenderer ()->AddActor2D (bar);
}

/** \brief Set the camera shared by every viewport (createViewPort gives them renderer 0's camera). */
void
applyCamera (viz::PCLVisualizer& viewer, const pcl_ppss::tools::ViewCamera& camera)
{
  vtkCamera* shared = viewer.getRendererCollection ()->GetFirstRenderer ()->GetActiveCamera ();
  shared->SetFocalPoint (camera.focal.data ());
  shared->SetPosition (camera.position.data ());
  shared->SetViewUp (camera.view_up.data ());
  shared->OrthogonalizeViewUp ();
  shared->SetUseHorizontalViewAngle (0);
  shared->SetViewAngle (camera.fovy_degrees);
  shared->SetClippingRange (camera.clip[0], camera.clip[1]);
}

/** \brief Render off-screen and write the window as a PNG of exactly width x height, atomically
 * (temporary file beside \a path, then rename). PCLVisualizer::saveScreenshot needs an interactor. */
bool
writeScreenshot (viz::PCLVisualizer& viewer, const std::string& path, int width, int height)
{
  vtkRenderWindow* window = viewer.getRenderWindow ();
  window->Render ();
  auto grab = vtkSmartPointer<vtkWindowToImageFilter>::New ();
  grab->SetInput (window);
  grab->SetInputBufferTypeToRGB ();
  grab->ReadFrontBufferOff ();
  grab->Update ();
  int dims[3] = {0, 0, 0};
  grab->GetOutput ()->GetDimensions (dims);
  if (dims[0] != width || dims[1] != height)
  {
    print_error ("%s: the renderer gave a %dx%d picture instead of %dx%d.\n", path.c_str (), dims[0], dims[1], width,
                 height);
    return false;
  }
  const std::string temporary = path + ".tmp" + std::to_string (::getpid ()) + ".png";
  auto writer = vtkSmartPointer<vtkPNGWriter>::New ();
  writer->SetFileName (temporary.c_str ());
  writer->SetInputConnection (grab->GetOutputPort ());
  writer->Write ();
  if (writer->GetErrorCode () != 0 || std::rename (temporary.c_str (), path.c_str ()) != 0)
  {
    std::remove (temporary.c_str ());
    print_error ("%s: cannot write the file.\n", path.c_str ());
    return false;
  }
  return true;
}

std::string
baseName (const std::string& path)
{
  const auto slash = path.find_last_of ('/');
  return slash == std::string::npos ? path : path.substr (slash + 1);
}

/** \brief The command line, every option checked before anything is loaded or drawn. */
struct ViewOptions
{
  std::vector<std::string> paths;
  std::string screenshot, range_text;
  double point_size = 2.0, range_lo = 0.0, range_hi = 0.0;
  int width = 0, height = 0;
  ColorMode mode = ColorMode::Automatic;
  pcl_ppss::tools::ViewCamera camera;
};

bool
parseRange (const std::string& text, ColorMode mode, double& lo, double& hi)
{
  char rest = 0;
  if (std::sscanf (text.c_str (), "%lf,%lf%c", &lo, &hi, &rest) != 2 || !std::isfinite (lo) || !std::isfinite (hi) ||
      !(lo < hi))
  {
    print_error ("-range %s: expected lo,hi with lo < hi (e.g. -100,100).\n", text.c_str ());
    return false;
  }
  if (mode != ColorMode::Automatic && !pcl_ppss::tools::isScalarMode (mode))
  {
    print_error ("-range needs a scalar -color (level, displacement, curvature or height).\n");
    return false;
  }
  return true;
}

bool
parseViewOptions (int argc, char** argv, ViewOptions& o)
{
  if (!pcl_ppss::tools::splitArguments (
        argc, argv, {"-color", "-screenshot", "-size", "-camera", "-point_size", "-range"}, {}, o.paths))
    return false;
  if (o.paths.empty ())
  {
    print_error ("Expected at least one input file (.pcd or .ply); see %s -h.\n", argv[0]);
    return false;
  }
  std::string color_text, size_text = "1024x768", camera_text = "0,0";
  if (!pcl_ppss::tools::parseStringOption (argc, argv, "-color", color_text) ||
      !pcl_ppss::tools::parseStringOption (argc, argv, "-screenshot", o.screenshot) ||
      !pcl_ppss::tools::parseStringOption (argc, argv, "-size", size_text) ||
      !pcl_ppss::tools::parseStringOption (argc, argv, "-camera", camera_text) ||
      !pcl_ppss::tools::parseStringOption (argc, argv, "-range", o.range_text) ||
      !pcl_ppss::tools::parseDoubleOption (argc, argv, "-point_size", o.point_size, 1.0, 64.0))
    return false;
  if (!color_text.empty () && !pcl_ppss::tools::parseColorMode (color_text, o.mode))
  {
    print_error ("-color %s: expected level, displacement, curvature, normal, rgb or height.\n", color_text.c_str ());
    return false;
  }
  if (!pcl_ppss::tools::parseSize (size_text, o.width, o.height))
  {
    print_error ("-size %s: expected WxH, both in [16, 16384] (e.g. 1024x768).\n", size_text.c_str ());
    return false;
  }
  if (!pcl_ppss::tools::parseCamera (camera_text, o.camera) ||
      (!o.range_text.empty () && !parseRange (o.range_text, o.mode, o.range_lo, o.range_hi)))
    return false;
  if (o.screenshot.empty ())
    return true;
  if (pcl_ppss::tools::extensionOf (o.screenshot) != ".png")
  {
    print_error ("-screenshot %s: the picture must be a .png file.\n", o.screenshot.c_str ());
    return false;
  }
  std::vector<std::string> files; // STREAM.ppss@k reads STREAM.ppss
  for (const auto& path : o.paths)
    files.push_back (path.substr (0, path.rfind ('@') != std::string::npos &&
                                         pcl_ppss::tools::extensionOf (path.substr (0, path.rfind ('@'))) == ".ppss"
                                       ? path.rfind ('@')
                                       : path.size ()));
  return pcl_ppss::tools::checkOutputPaths ({o.screenshot}, files);
}

/** \brief Every input loaded, the automatic colouring resolved, and the fields it needs checked. */
bool
loadInputs (ViewOptions& o, std::vector<pcl::PCLPointCloud2::ConstPtr>& inputs)
{
  for (const auto& path : o.paths)
  {
    auto cloud = pcl_ppss::tools::loadForView (path);
    if (!cloud)
      return false;
    inputs.push_back (cloud);
  }
  if (o.mode == ColorMode::Automatic)
    o.mode = pcl_ppss::tools::resolveAutomaticMode (inputs);
  if (!o.range_text.empty () && !pcl_ppss::tools::isScalarMode (o.mode))
  {
    print_error ("-range needs a scalar colouring; the inputs are coloured by %s.\n", toString (o.mode));
    return false;
  }
  for (std::size_t i = 0; i < inputs.size (); ++i)
    if (!pcl_ppss::tools::supportsMode (*inputs[i], o.mode))
    {
      const char* wanted = o.mode == ColorMode::Normal ? "normal_x, normal_y, normal_z fields"
                           : o.mode == ColorMode::Rgb  ? "rgb or rgba field"
                                                       : nullptr;
      print_error ("%s: no %s%s for -color %s (fields: %s).\n", o.paths[i].c_str (),
                   wanted ? wanted : toString (o.mode), wanted ? "" : " field", toString (o.mode),
                   pcl_ppss::tools::fieldList (*inputs[i]).c_str ());
      return false;
    }
  return true;
}

/** \brief The compact view clouds, their common value range [lo, hi] and bounding box. */
struct Scene
{
  std::vector<pcl::PCLPointCloud2::Ptr> views;
  std::vector<std::size_t> dropped;
  double lo = std::numeric_limits<double>::infinity (), hi = -std::numeric_limits<double>::infinity ();
  Eigen::Vector3d box_lo = Eigen::Vector3d::Constant (std::numeric_limits<double>::infinity ());
  Eigen::Vector3d box_hi = Eigen::Vector3d::Constant (-std::numeric_limits<double>::infinity ());
};

bool
prepareScene (const ViewOptions& o, const std::vector<pcl::PCLPointCloud2::ConstPtr>& inputs, Scene& scene)
{
  for (std::size_t i = 0; i < inputs.size (); ++i)
  {
    scene.views.push_back (pcl::make_shared<pcl::PCLPointCloud2> ());
    scene.dropped.push_back (pcl_ppss::tools::makeViewCloud (*inputs[i], o.mode, *scene.views.back ()));
    if (scene.views.back ()->width == 0)
    {
      print_error ("%s: the cloud has no finite points (%zu non-finite).\n", o.paths[i].c_str (),
                   scene.dropped.back ());
      return false;
    }
    pcl_ppss::tools::extendValueRange (*scene.views.back (), scene.lo, scene.hi);
    pcl_ppss::tools::extendBounds (*scene.views.back (), scene.box_lo, scene.box_hi);
  }
  return true;
}

/** \brief One range for every viewport: -range, else the data's; |displacement| starts at 0, a
 * constant field gets a unit range. */
void
resolveRange (const ViewOptions& o, Scene& scene)
{
  double& lo = scene.lo;
  double& hi = scene.hi;
  if (!(lo <= hi))
    lo = hi = 0.0;
  if (o.mode == ColorMode::Displacement)
    lo = 0.0;
  if (hi - lo <= 1e-12 * std::max (1.0, std::abs (hi)))
  {
    lo -= o.mode == ColorMode::Displacement ? 0.0 : 0.5;
    hi = lo + 1.0;
  }
  if (!o.range_text.empty ())
  {
    lo = o.range_lo;
    hi = o.range_hi;
  }
}

/** \brief One viewport per input across the top, the colour scale in a strip below. */
void
buildScene (viz::PCLVisualizer& viewer, ViewOptions& o, const Scene& scene)
{
  const bool scalar = pcl_ppss::tools::isScalarMode (o.mode);
  const int width = o.width, height = o.height;
  vtkRenderWindow* window = viewer.getRenderWindow ();
  if (!o.screenshot.empty ())
    window->SetOffScreenRendering (1); // before the first render: no window is mapped
  viewer.setShowFPS (false);
  window->SetSize (width, height);
  const double strip = scalar ? std::clamp (0.12 * height, 48.0, 110.0) / height : 0.0;
  const int n = static_cast<int> (scene.views.size ());
  const int font_size = std::clamp (height / 48, 10, 24);
  for (int i = 0; i < n; ++i)
  {
    const auto& view = scene.views[static_cast<std::size_t> (i)];
    int viewport = 0;
    viewer.createViewPort (static_cast<double> (i) / n, strip, static_cast<double> (i + 1) / n, 1.0, viewport);
    const std::string id = "cloud" + std::to_string (i);
    viz::PointCloudGeometryHandler<pcl::PCLPointCloud2>::ConstPtr geometry (
      new viz::PointCloudGeometryHandlerXYZ<pcl::PCLPointCloud2> (view));
    viz::PointCloudColorHandler<pcl::PCLPointCloud2>::ConstPtr color;
    if (scalar)
      color.reset (
        new viz::PointCloudColorHandlerGenericField<pcl::PCLPointCloud2> (view, pcl_ppss::tools::view_value_field));
    else
      color.reset (new viz::PointCloudColorHandlerRGBField<pcl::PCLPointCloud2> (view));
    viewer.addPointCloud (view, geometry, color, Eigen::Vector4f::Zero (), Eigen::Quaternionf::Identity (), id,
                          viewport);
    viewer.setPointCloudRenderingProperties (viz::PCL_VISUALIZER_POINT_SIZE, o.point_size, id);
    if (scalar)
    {
      viewer.setPointCloudRenderingProperties (viz::PCL_VISUALIZER_LUT, colormap, id);
      viewer.setPointCloudRenderingProperties (viz::PCL_VISUALIZER_LUT_RANGE, scene.lo, scene.hi, id);
    }
    const std::string label =
      baseName (o.paths[static_cast<std::size_t> (i)]) + "  " + std::to_string (view->width) + " points";
    const int viewport_height = static_cast<int> (std::lround ((1.0 - strip) * height));
    viewer.addText (label, 8, viewport_height - font_size - 8, font_size, 1.0, 1.0, 1.0, "label" + std::to_string (i),
                    viewport);
  }
  viewer.setBackgroundColor (0.0, 0.0, 0.0); // every renderer, the strip's too
  if (scalar)
  {
    addLegend (viewer, o.mode, scene.lo, scene.hi, strip);
    viewer.setLookUpTableID ("cloud0"); // PCL's own scale on 'u' in the interactive window
  }
  if (o.camera.orbit)
  {
    const double aspect = (static_cast<double> (width) / n) / ((1.0 - strip) * height);
    pcl_ppss::tools::placeOrbitCamera (scene.box_lo, scene.box_hi, aspect, o.camera);
  }
  applyCamera (viewer, o.camera);
}

} // namespace

int
main (int argc, char** argv)
{
  if (int exit_code = 0; pcl_ppss::tools::helpRequested (argc, argv, printHelp, exit_code))
    return exit_code;
  ViewOptions o;
  if (!parseViewOptions (argc, argv, o))
    return EXIT_FAILURE;
  // Load every input, check the fields the colouring needs, and build the compact view clouds.
  pcl::console::TicToc timer;
  timer.tic ();
  std::vector<pcl::PCLPointCloud2::ConstPtr> inputs;
  if (!loadInputs (o, inputs))
    return EXIT_FAILURE;
  const double read_ms = timer.toc ();
  timer.tic ();
  Scene scene;
  if (!prepareScene (o, inputs, scene))
    return EXIT_FAILURE;
  const double prepare_ms = timer.toc ();
  // Last check before any output: VTK's X render window aborts the process without a display.
  const char* display = std::getenv ("DISPLAY");
  if (!display || !*display)
  {
    print_error ("No X display (DISPLAY is unset): run under xvfb-run -a (Debian packages xvfb, xauth).\n");
    return EXIT_FAILURE;
  }
  for (std::size_t i = 0; i < inputs.size (); ++i)
  {
    print_info ("Loaded %s: %u points (fields: %s", o.paths[i].c_str (), scene.views[i]->width,
                pcl_ppss::tools::fieldList (*inputs[i]).c_str ());
    if (scene.dropped[i] > 0)
      print_info ("; %zu non-finite skipped", scene.dropped[i]);
    print_info (").\n");
  }
  print_info ("Read %zu file(s) in %.0f ms, prepared the view clouds in %.0f ms.\n", inputs.size (), read_ms,
              prepare_ms);
  inputs.clear (); // the view clouds hold what is drawn
  timer.tic ();
  if (pcl_ppss::tools::isScalarMode (o.mode))
  {
    resolveRange (o, scene);
    print_info ("Colouring by %s, common range [%g, %g].\n", legendTitle (o.mode), scene.lo, scene.hi);
  }
  else
    print_info ("Colouring by %s.\n", toString (o.mode));
  const bool offscreen = !o.screenshot.empty ();
  viz::PCLVisualizer viewer ("ppss_view", !offscreen);
  buildScene (viewer, o, scene);
  print_info ("Built the scene in %.0f ms.\n", timer.toc ());
  timer.tic ();
  if (offscreen)
  {
    if (!writeScreenshot (viewer, o.screenshot, o.width, o.height))
      return EXIT_FAILURE;
    print_info ("Rendered and wrote %s (%dx%d) in %.0f ms.\n", o.screenshot.c_str (), o.width, o.height, timer.toc ());
    return EXIT_SUCCESS;
  }
  viewer.spin ();
  return EXIT_SUCCESS;
}
