// SPDX-License-Identifier: BSD-3-Clause
#include "arrays.h"
#include "checks.h"

#include <pcl_ppss/io/point_attributes.h>

#include <algorithm>
#include <string>

namespace pcl_ppss {
namespace python {

pcl::PointCloud<pcl::PointXYZ>::Ptr
toCloud (const PointArray& points, const char* name)
{
  if (points.ndim () != 2 || points.shape (1) != 3)
    throw py::value_error (std::string (name) + ": expected an (N, 3) array of x, y, z");
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  const auto n = static_cast<std::size_t> (points.shape (0));
  cloud->resize (n);
  const auto view = points.unchecked<2> ();
  for (std::size_t i = 0; i < n; ++i)
    (*cloud)[i] = pcl::PointXYZ (view (i, 0), view (i, 1), view (i, 2));
  cloud->width = static_cast<std::uint32_t> (n);
  cloud->height = 1;
  return cloud;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr
toOrganizedCloud (const PointArray& points, const char* name)
{
  if (points.ndim () != 3 || points.shape (2) != 3 || points.shape (0) < 1 || points.shape (1) < 1)
    return toCloud (points, name);
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>> ();
  const auto rows = static_cast<std::size_t> (points.shape (0)), columns = static_cast<std::size_t> (points.shape (1));
  cloud->resize (rows * columns);
  const auto view = points.unchecked<3> ();
  for (std::size_t v = 0; v < rows; ++v)
    for (std::size_t u = 0; u < columns; ++u)
      (*cloud)[v * columns + u] = pcl::PointXYZ (view (v, u, 0), view (v, u, 1), view (v, u, 2));
  cloud->width = static_cast<std::uint32_t> (columns);
  cloud->height = static_cast<std::uint32_t> (rows);
  cloud->is_dense = false;
  return cloud;
}

py::dict
hierarchyArrays (const refine::Hierarchy& hierarchy, std::size_t count)
{
  const std::size_t n = std::min (count, hierarchy.points.size ());
  const auto rows = static_cast<py::ssize_t> (n);
  py::array_t<float> points ({rows, py::ssize_t{3}}), normals ({rows, py::ssize_t{3}});
  py::array_t<float> curvature (rows), displacements (rows);
  py::array_t<std::int32_t> levels (rows);
  auto p = points.mutable_unchecked<2> ();
  auto nm = normals.mutable_unchecked<2> ();
  auto c = curvature.mutable_unchecked<1> ();
  auto d = displacements.mutable_unchecked<1> ();
  auto l = levels.mutable_unchecked<1> ();
  for (std::size_t i = 0; i < n; ++i)
  {
    const auto k = static_cast<py::ssize_t> (i);
    for (int a = 0; a < 3; ++a)
    {
      p (k, a) = hierarchy.points[i].data[a];
      nm (k, a) = hierarchy.normals.empty () ? 0.0f : hierarchy.normals[i][a];
    }
    c (k) = hierarchy.curvatures.empty () ? 0.0f : hierarchy.curvatures[i];
    d (k) = static_cast<float> (hierarchy.displacements[i]);
    l (k) = hierarchy.levelOf (i);
  }
  py::dict out;
  out["points"] = points;
  out["normals"] = normals;
  out["curvature"] = curvature;
  out["levels"] = levels;
  out["displacements"] = displacements;
  return out;
}

py::dict
pointsArrays (const codec::DecodedPoints& points, int level)
{
  const auto rows = static_cast<py::ssize_t> (points.positions.size ());
  py::array_t<float> positions ({rows, py::ssize_t{3}}), normals ({rows, py::ssize_t{3}});
  py::array_t<float> curvature (rows), displacements (rows);
  py::array_t<std::int32_t> levels (rows);
  auto p = positions.mutable_unchecked<2> ();
  auto nm = normals.mutable_unchecked<2> ();
  for (py::ssize_t k = 0; k < rows; ++k)
  {
    const auto i = static_cast<std::size_t> (k);
    for (int a = 0; a < 3; ++a)
    {
      p (k, a) = points.positions[i][a];
      nm (k, a) = points.normals.empty () ? 0.0f : points.normals[i][a];
    }
  }
  std::fill_n (curvature.mutable_data (), rows, 0.0f);
  std::fill_n (displacements.mutable_data (), rows, 0.0f);
  std::fill_n (levels.mutable_data (), rows, level);
  py::dict out;
  out["points"] = positions;
  out["normals"] = normals;
  out["curvature"] = curvature;
  out["levels"] = levels;
  out["displacements"] = displacements;
  return out;
}

void
addAttributeArrays (const codec::DecodedAttributes& attributes, py::dict& out)
{
  const auto rows = static_cast<py::ssize_t> (attributes.values.size ());
  if (attributes.kind == codec::AttributeKind::Color)
  {
    py::array_t<std::uint8_t> colors ({rows, py::ssize_t{3}});
    auto view = colors.mutable_unchecked<2> ();
    for (py::ssize_t k = 0; k < rows; ++k)
      for (int a = 0; a < 3; ++a)
        view (k, a) = io::colorChannel (attributes.values.row (static_cast<std::size_t> (k))[a]);
    out["colors"] = colors;
  }
  else if (attributes.kind == codec::AttributeKind::Intensity)
  {
    py::array_t<float> intensity (rows);
    auto view = intensity.mutable_unchecked<1> ();
    for (py::ssize_t k = 0; k < rows; ++k)
      view (k) = attributes.values.row (static_cast<std::size_t> (k))[0];
    out["intensity"] = intensity;
  }
}

refine::AttributeTable
colorRows (const py::array& colors, std::size_t expected)
{
  const auto values = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure (colors);
  if (!values || values.ndim () != 2 || values.shape (1) != 3 ||
      static_cast<std::size_t> (values.shape (0)) != expected)
    throw py::value_error ("colors: expected an (N, 3) array of r, g, b (0..255), one row per point");
  checkColorValues (values.data (), 3 * expected);
  refine::AttributeTable rows;
  rows.channels = 3;
  rows.values.assign (values.data (), values.data () + 3 * expected);
  return rows;
}

refine::AttributeTable
intensityRows (const py::array& intensity, std::size_t expected)
{
  const auto values = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure (intensity);
  if (!values || values.ndim () != 1 || static_cast<std::size_t> (values.shape (0)) != expected)
    throw py::value_error ("intensity: expected an (N) array, one value per point");
  checkIntensityValues (values.data (), expected);
  refine::AttributeTable rows;
  rows.channels = 1;
  rows.values.assign (values.data (), values.data () + expected);
  return rows;
}

} // namespace python
} // namespace pcl_ppss
