// SPDX-License-Identifier: BSD-3-Clause
// The pcl_ppss Python module (_pcl_ppss): numpy arrays in and out of pcl_ppss's PCL stages. Errors
// are exceptions with the C++ message; long work runs without the GIL; progress(done, total) is
// called now and then, and returning False cancels.
#include "checks.h"
#include "stages.h"
#include "stream_decoder.h"
#include "tiles.h"

#include <pcl_ppss/common/limits.h>
#include <pcl_ppss/common/thread_count.h>

#include <pybind11/stl.h>

namespace py = pybind11;
using namespace pcl_ppss::python;

namespace {

void
defineStages (py::module_& m)
{
  m.def ("smooth", &smooth, py::arg ("points"), py::kw_only (), py::arg ("width") = 0.0, py::arg ("order") = 2,
         py::arg ("threads") = 0LL, py::arg ("progress") = py::none (),
         "Projects every point onto the cloud's own MLS surface (MLSSmoothing). width: the Gaussian width h "
         "(0: twice the mean spacing). Returns a dict of points, normals, curvature, indices (of the input "
         "point of each output point) and the width used.");
  m.def ("sample_base", &sampleBase, py::arg ("points"), py::kw_only (), py::arg ("width") = 0.0,
         py::arg ("max_normal_deviation") = 0.01, py::arg ("seed") = std::uint64_t{0x5eed}, py::arg ("threads") = 0LL,
         py::arg ("progress") = py::none (),
         "The base point set of the cloud (PPSSBaseSampler, Sec. 4.2): the indices of the chosen points, in the "
         "order they were chosen.");
  m.def (
    "refine",
    [] (const PointArray& base, std::optional<PointArray> reference, int levels, double rho, double width,
        double reference_width, std::vector<double> gains, double target_spacing,
        std::optional<std::array<double, 3>> view_point, double view_angle, long long threads, py::object progress) {
      RefineOptions o;
      o.levels = levels, o.rho = rho, o.width = width, o.reference_width = reference_width;
      o.gains = std::move (gains), o.target_spacing = target_spacing, o.view_point = view_point;
      o.view_angle = view_angle, o.threads = threads;
      return refine (base, reference, o, std::move (progress));
    },
    py::arg ("base"), py::arg ("reference") = py::none (), py::kw_only (), py::arg ("levels") = 3,
    py::arg ("rho") = 0.0, py::arg ("width") = 0.0, py::arg ("reference_width") = 0.0,
    py::arg ("gains") = std::vector<double> (), py::arg ("target_spacing") = 0.0, py::arg ("view_point") = py::none (),
    py::arg ("view_angle") = 0.002, py::arg ("threads") = 0LL, py::arg ("progress") = py::none (),
    "Levels of points inserted on the base set's MLS surface (PPSSRefiner), each displaced towards the "
    "reference's MLS surface when one is given. gains: the band filter's level gains. target_spacing > 0: "
    "refine only where the levels are coarser than it; view_point (x, y, z): only where the spacing is above "
    "view_angle x the distance to it. Returns a dict of points, normals, curvature, levels and displacements.");
}

void
defineCodec (py::module_& m)
{
  m.def (
    "encode",
    [] (const PointArray& points, std::optional<py::array> colors, std::optional<py::array> intensity, double error,
        int levels, std::optional<std::array<int, 2>> color_error, std::optional<double> color_loss,
        double intensity_error, long long threads, std::string reference_surface, std::string bound, double point_step,
        double surface_error, bool keep_duplicates, py::object progress) {
      EncodeOptions o;
      o.error = error, o.levels = levels;
      if (color_error && color_loss)
        throw py::value_error ("color_error gives the colour bounds and color_loss chooses them: give one of the two");
      o.color_given = color_error.has_value ();
      if (color_error)
        o.luma_error = (*color_error)[0], o.chroma_error = (*color_error)[1];
      if (color_loss)
        o.color_loss = *color_loss;
      o.intensity_error = intensity_error, o.threads = threads, o.reference_surface = std::move (reference_surface);
      o.bound = std::move (bound), o.point_step = point_step, o.surface_error = surface_error;
      o.keep_duplicates = keep_duplicates;
      return encode (points, colors, intensity, o, std::move (progress));
    },
    py::arg ("points"), py::kw_only (), py::arg ("colors") = py::none (), py::arg ("intensity") = py::none (),
    py::arg ("error") = 1e-4, py::arg ("levels") = -1, py::arg ("color_error") = py::none (),
    py::arg ("color_loss") = py::none (), py::arg ("intensity_error") = 0.0, py::arg ("threads") = 0LL,
    py::arg ("reference_surface") = "mls", py::arg ("bound") = "surface", py::arg ("point_step") = 0.0,
    py::arg ("surface_error") = 0.0, py::arg ("keep_duplicates") = false, py::arg ("progress") = py::none (),
    "A .ppss stream of the points (PPSSCodec), as bytes. error: the error bound, a fraction of the "
    "bounding-box diagonal D. bound: what it bounds, \"surface\" (every displacement, so the decoded surface "
    "is within error x D of the input's MLS surface) or \"points\" (format 7: every input point within "
    "error x D of a decoded point in x, y and z; point_step: that grid's step, absolute, 0: 2 x error x D; "
    "surface_error: the surface levels' own bound, 0: derived; keep_duplicates: one decoded point per input "
    "point, not per grid cell). reference_surface: \"mls\" (the input's MLS surface) or \"points\" (its "
    "points, linearly interpolated: for a mesh's vertices). colors (N, 3) of 0..255 or intensity (N): coded "
    "with the points (format 4) within color_error (luma, chroma) 8-bit levels (None: the coarsest bounds "
    "whose luma PSNR is within color_loss dB, default 0.9, of what the decoded points allow) or "
    "intensity_error (0: 1/1000 of the range). points may also be an organized (H, W, 3) frame with NaN where there is "
    "no depth (colors "
    "(H, W, 3), intensity (H, W)): its non-finite points are left out and, with bound \"points\", its finite "
    "ones are coded as its depth image where that is smaller (docs/DESIGN.md 5.8).");
  m.def ("decode", &decode, py::arg ("data"), py::kw_only (), py::arg ("max_level") = -1,
         py::arg ("gains") = std::vector<double> (), py::arg ("geometry_only") = false, py::arg ("surface") = false,
         py::arg ("threads") = 0LL, py::arg ("progress") = py::none (),
         "Levels 0..max_level (-1: all) of a stream, or of a prefix of one: a dict of points, normals, curvature, "
         "levels and displacements, with colors (N, 3) uint8 or intensity (N) when the stream has them (and "
         "geometry_only is False), and levels_decoded, levels_in_stream, truncated. A stream with a bound on "
         "its points (encode(bound=\"points\")) decoded whole gives those points instead (level "
         "levels_in_stream + 1, displacement 0, normal and attribute of the nearest surface point; "
         "points_layer True), unless surface is True; points_bytes, points_cells, points_count, points_coding, "
         "off_surface_points and point_step describe its points chunk (0 when it was not decoded).");
  m.def (
    "stream_info", &streamInfo, py::arg ("data"),
    "The header and the per-level sizes of a stream, without decoding it (what ppss_info prints); bound "
    "\"points\" and the points chunk's points_bytes, points_cells, points_count, points_coding, off_surface_points and "
    "point_step for a stream with a bound on its points.");
}

} // namespace

PYBIND11_MODULE (_pcl_ppss, m)
{
  m.doc () = "Progressive point set surfaces (Fleishman et al. 2003) on numpy arrays: MLS smoothing, the "
             "base set, refinement levels, and the .ppss codec.";
  // The limits the tools apply too (pcl_ppss/common), for the Python drivers' own checks.
  py::dict limits;
  limits["max_threads"] = pcl_ppss::max_threads;
  limits["max_encode_levels"] = pcl_ppss::max_encode_levels;
  limits["max_refine_levels"] = pcl_ppss::max_refine_levels;
  limits["min_error_bound"] = pcl_ppss::min_error_bound;
  limits["max_error_bound"] = pcl_ppss::max_error_bound;
  limits["max_gain"] = pcl_ppss::max_gain;
  m.attr ("limits") = limits;
  // The library refused an argument's data: a ValueError (a bad argument) and, as it always was, a
  // RuntimeError (the work failed).
  py::register_exception<InputError> (m, "InputError",
                                      py::make_tuple (py::handle (PyExc_ValueError), py::handle (PyExc_RuntimeError)));
  defineStages (m);
  defineCodec (m);
  defineTiles (m);
  defineStreamDecoder (m);
}
