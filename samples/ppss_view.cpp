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
    case ColorMode::Level: return "level";
    case ColorMode::Displacement: return "|displacement|";
    case ColorMode::Curvature: return "curvature";
    default: return "height (z)";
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

/** \brief True when a file can be created beside \a path (probed with a temporary name, removed). */
bool
canWrite (const std::string& path)
{
  const std::string probe = path + ".probe" + std::to_string (::getpid ());
  const bool ok = static_cast<bool> (std::ofstream (probe, std::ios::binary));
  std::remove (probe.c_str ());
  return ok;
}

std::string
baseName (const std::string& path)
{
  const auto slash = path.find_last_of ('/');
  return slash == std::string::npos ? path : path.substr (slash + 1);
}

} // namespace

int
main (int argc, char** argv)
{
  if (int exit_code = 0; pcl_ppss::tools::helpRequested (argc, argv, printHelp, exit_code))
    return exit_code;
  std::vector<std::string> paths;
  if (!pcl_ppss::tools::splitArguments (argc, argv, {"-color", "-screenshot", "-size", "-camera", "-point_size", "-range"}, {},
                                        paths))
    return EXIT_FAILURE;
  if (paths.empty ())
  {
    print_error ("Expected at least one input file (.pcd or .ply); see %s -h.\n", argv[0]);
    return EXIT_FAILURE;
  }

  // Options, all checked before anything is loaded or drawn.
  std::string color_text, screenshot, size_text = "1024x768", camera_text = "0,0", range_text;
  double point_size = 2.0;
  int width = 0, height = 0;
  ColorMode mode = ColorMode::Automatic;
  pcl_ppss::tools::ViewCamera camera;
  if (!pcl_ppss::tools::parseStringOption (argc, argv, "-color", color_text) ||
      !pcl_ppss::tools::parseStringOption (argc, argv, "-screenshot", screenshot) ||
      !pcl_ppss::tools::parseStringOption (argc, argv, "-size", size_text) ||
      !pcl_ppss::tools::parseStringOption (argc, argv, "-camera", camera_text) ||
      !pcl_ppss::tools::parseStringOption (argc, argv, "-range", range_text) ||
      !pcl_ppss::tools::parseDoubleOption (argc, argv, "-point_size", point_size, 1.0, 64.0))
    return EXIT_FAILURE;
  if (!color_text.empty () && !pcl_ppss::tools::parseColorMode (color_text, mode))
  {
    print_error ("-color %s: expected level, displacement, curvature, normal, rgb or height.\n", color_text.c_str ());
    return EXIT_FAILURE;
  }
  if (!pcl_ppss::tools::parseSize (size_text, width, height))
  {
    print_error ("-size %s: expected WxH, both in [16, 16384] (e.g. 1024x768).\n", size_text.c_str ());
    return EXIT_FAILURE;
  }
  if (!pcl_ppss::tools::parseCamera (camera_text, camera))
    return EXIT_FAILURE;
  double range_lo = 0.0, range_hi = 0.0;
  if (!range_text.empty ())
  {
    char rest = 0;
    if (std::sscanf (range_text.c_str (), "%lf,%lf%c", &range_lo, &range_hi, &rest) != 2 || !std::isfinite (range_lo) ||
        !std::isfinite (range_hi) || !(range_lo < range_hi))
    {
      print_error ("-range %s: expected lo,hi with lo < hi (e.g. -100,100).\n", range_text.c_str ());
      return EXIT_FAILURE;
    }
    if (mode != ColorMode::Automatic && !pcl_ppss::tools::isScalarMode (mode))
    {
      print_error ("-range needs a scalar -color (level, displacement, curvature or height).\n");
      return EXIT_FAILURE;
    }
  }
  if (!screenshot.empty () && pcl_ppss::tools::extensionOf (screenshot) != ".png")
  {
    print_error ("-screenshot %s: the picture must be a .png file.\n", screenshot.c_str ());
    return EXIT_FAILURE;
  }

  if (!screenshot.empty () && !canWrite (screenshot))
  {
    print_error ("%s: cannot write the file (missing directory or no permission).\n", screenshot.c_str ());
    return EXIT_FAILURE;
  }

  // Load every input, check the fields the colouring needs, and build the compact view clouds.
  pcl::console::TicToc timer;
  timer.tic ();
  std::vector<pcl::PCLPointCloud2::ConstPtr> inputs;
  for (const auto& path : paths)
  {
    auto cloud = pcl_ppss::tools::loadForView (path);
    if (!cloud)
      return EXIT_FAILURE;
    inputs.push_back (cloud);
  }
  if (mode == ColorMode::Automatic)
    mode = pcl_ppss::tools::resolveAutomaticMode (inputs);
  if (!range_text.empty () && !pcl_ppss::tools::isScalarMode (mode))
  {
    print_error ("-range needs a scalar colouring; the inputs are coloured by %s.\n", toString (mode));
    return EXIT_FAILURE;
  }
  for (std::size_t i = 0; i < inputs.size (); ++i)
    if (!pcl_ppss::tools::supportsMode (*inputs[i], mode))
    {
      const char* wanted = mode == ColorMode::Normal ? "normal_x, normal_y, normal_z fields"
                           : mode == ColorMode::Rgb  ? "rgb or rgba field"
                                                     : nullptr;
      print_error ("%s: no %s%s for -color %s (fields: %s).\n", paths[i].c_str (), wanted ? wanted : toString (mode),
                   wanted ? "" : " field", toString (mode), pcl_ppss::tools::fieldList (*inputs[i]).c_str ());
      return EXIT_FAILURE;
    }
  const double read_ms = timer.toc ();
  timer.tic ();
  std::vector<pcl::PCLPointCloud2::Ptr> views;
  std::vector<std::size_t> dropped;
  double lo = std::numeric_limits<double>::infinity (), hi = -lo;
  Eigen::Vector3d box_lo = Eigen::Vector3d::Constant (lo), box_hi = Eigen::Vector3d::Constant (hi);
  for (std::size_t i = 0; i < inputs.size (); ++i)
  {
    views.push_back (pcl::make_shared<pcl::PCLPointCloud2> ());
    dropped.push_back (pcl_ppss::tools::makeViewCloud (*inputs[i], mode, *views.back ()));
    if (views.back ()->width == 0)
    {
      print_error ("%s: the cloud has no finite points (%zu non-finite).\n", paths[i].c_str (), dropped.back ());
      return EXIT_FAILURE;
    }
    pcl_ppss::tools::extendValueRange (*views.back (), lo, hi);
    pcl_ppss::tools::extendBounds (*views.back (), box_lo, box_hi);
  }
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
    print_info ("Loaded %s: %u points (fields: %s", paths[i].c_str (), views[i]->width,
                pcl_ppss::tools::fieldList (*inputs[i]).c_str ());
    if (dropped[i] > 0)
      print_info ("; %zu non-finite skipped", dropped[i]);
    print_info (").\n");
  }
  print_info ("Read %zu file(s) in %.0f ms, prepared the view clouds in %.0f ms.\n", inputs.size (), read_ms,
              prepare_ms);
  inputs.clear (); // the view clouds hold what is drawn
  timer.tic ();
  const bool scalar = pcl_ppss::tools::isScalarMode (mode);
  if (scalar)
  {
    // One range for every viewport; |displacement| starts at 0. A constant field gets a unit range.
    if (!(lo <= hi))
      lo = hi = 0.0;
    if (mode == ColorMode::Displacement)
      lo = 0.0;
    if (hi - lo <= 1e-12 * std::max (1.0, std::abs (hi)))
    {
      lo -= mode == ColorMode::Displacement ? 0.0 : 0.5;
      hi = lo + 1.0;
    }
    if (!range_text.empty ())
    {
      lo = range_lo;
      hi = range_hi;
    }
    print_info ("Colouring by %s, common range [%g, %g].\n", legendTitle (mode), lo, hi);
  }
  else
    print_info ("Colouring by %s.\n", toString (mode));

  // Window layout: one viewport per input across the top, the colour scale in a strip below.
  const bool offscreen = !screenshot.empty ();
  viz::PCLVisualizer viewer ("ppss_view", !offscreen);
  vtkRenderWindow* window = viewer.getRenderWindow ();
  if (offscreen)
    window->SetOffScreenRendering (1); // before the first render: no window is mapped
  viewer.setShowFPS (false);
  window->SetSize (width, height);
  const double strip = scalar ? std::clamp (0.12 * height, 48.0, 110.0) / height : 0.0;
  const int n = static_cast<int> (views.size ());
  const int font_size = std::clamp (height / 48, 10, 24);
  for (int i = 0; i < n; ++i)
  {
    int viewport = 0;
    viewer.createViewPort (static_cast<double> (i) / n, strip, static_cast<double> (i + 1) / n, 1.0, viewport);
    const std::string id = "cloud" + std::to_string (i);
    viz::PointCloudGeometryHandler<pcl::PCLPointCloud2>::ConstPtr geometry (
        new viz::PointCloudGeometryHandlerXYZ<pcl::PCLPointCloud2> (views[i]));
    viz::PointCloudColorHandler<pcl::PCLPointCloud2>::ConstPtr color;
    if (scalar)
      color.reset (new viz::PointCloudColorHandlerGenericField<pcl::PCLPointCloud2> (
          views[i], pcl_ppss::tools::view_value_field));
    else
      color.reset (new viz::PointCloudColorHandlerRGBField<pcl::PCLPointCloud2> (views[i]));
    viewer.addPointCloud (views[i], geometry, color, Eigen::Vector4f::Zero (), Eigen::Quaternionf::Identity (), id,
                          viewport);
    viewer.setPointCloudRenderingProperties (viz::PCL_VISUALIZER_POINT_SIZE, point_size, id);
    if (scalar)
    {
      viewer.setPointCloudRenderingProperties (viz::PCL_VISUALIZER_LUT, colormap, id);
      viewer.setPointCloudRenderingProperties (viz::PCL_VISUALIZER_LUT_RANGE, lo, hi, id);
    }
    const std::string label = baseName (paths[i]) + "  " + std::to_string (views[i]->width) + " points";
    const int viewport_height = static_cast<int> (std::lround ((1.0 - strip) * height));
    viewer.addText (label, 8, viewport_height - font_size - 8, font_size, 1.0, 1.0, 1.0, "label" + std::to_string (i),
                    viewport);
  }
  viewer.setBackgroundColor (0.0, 0.0, 0.0); // every renderer, the strip's too
  if (scalar)
  {
    addLegend (viewer, mode, lo, hi, strip);
    viewer.setLookUpTableID ("cloud0"); // PCL's own scale on 'u' in the interactive window
  }
  if (camera.orbit)
  {
    const double aspect = (static_cast<double> (width) / n) / ((1.0 - strip) * height);
    pcl_ppss::tools::placeOrbitCamera (box_lo, box_hi, aspect, camera);
  }
  applyCamera (viewer, camera);
  print_info ("Built the scene in %.0f ms.\n", timer.toc ());
  timer.tic ();

  if (offscreen)
  {
    if (!writeScreenshot (viewer, screenshot, width, height))
      return EXIT_FAILURE;
    print_info ("Rendered and wrote %s (%dx%d) in %.0f ms.\n", screenshot.c_str (), width, height, timer.toc ());
    return EXIT_SUCCESS;
  }
  viewer.spin ();
  return EXIT_SUCCESS;
}
