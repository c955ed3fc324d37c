// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file arrays.h
 * \brief numpy arrays in and out of the Python module: one copy of an (N, 3) array into a PCL cloud,
 * and the outputs (points, normals, levels, attributes) as new arrays.
 */
#pragma once

#include <pcl_ppss/codec/stream_codec.h>
#include <pcl_ppss/refine/hierarchy.h>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace pcl_ppss {
namespace python {

namespace py = pybind11;

/** \brief An (N, 3) float32 array, C-ordered (numpy converts other dtypes and orders once). */
using PointArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

/** \brief \a points, an (N, 3) array, as a PCL cloud (the one copy); raises ValueError on another shape. */
pcl::PointCloud<pcl::PointXYZ>::Ptr toCloud (const PointArray& points, const char* name);
/** \brief An (H, W, 3) array as an organized cloud of W x H points (an RGB-D frame, NaN where there is no
 * depth), anything else as toCloud does. */
pcl::PointCloud<pcl::PointXYZ>::Ptr toOrganizedCloud (const PointArray& points, const char* name);

/** \brief The first \a count points of \a hierarchy as a dict of arrays: points and normals (N, 3),
 * curvature, displacements (N) float32, levels (N) int32. */
py::dict hierarchyArrays (const refine::Hierarchy& hierarchy, std::size_t count);

/** \brief A format-7 stream's decoded points as a dict of the same arrays: points and normals (N, 3),
 * curvature 0, displacements 0, levels \a level (the one after the surface's) for every point. */
py::dict pointsArrays (const codec::DecodedPoints& points, int level);

/** \brief \a attributes into \a out: "colors" (N, 3) uint8 or "intensity" (N) float32 for the rows the
 * stream held; nothing for none. */
void addAttributeArrays (const codec::DecodedAttributes& attributes, py::dict& out);

/** \brief Rows of r, g, b from an (N, 3) array of 0..255 values (any numeric dtype); ValueError on
 * another shape or \a expected rows. */
refine::AttributeTable colorRows (const py::array& colors, std::size_t expected);

/** \brief One row per value of an (N) array; ValueError on another shape or \a expected rows. */
refine::AttributeTable intensityRows (const py::array& intensity, std::size_t expected);

} // namespace python
} // namespace pcl_ppss
