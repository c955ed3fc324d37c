// SPDX-License-Identifier: BSD-3-Clause
// StreamDecoder of the Python module: codec::IncrementalDecoder, levels decoded as the bytes arrive.
#include "stream_decoder.h"

#include "arrays.h"
#include "checks.h"
#include "stages.h"

#include <pcl_ppss/codec/incremental_decoder.h>
#include <pcl_ppss/common/limits.h>

#include <pybind11/stl.h>

#include <memory>
#include <string_view>
#include <vector>

namespace pcl_ppss {
namespace python {

namespace {

/** \brief An IncrementalDecoder that remembers the levels each append made ready. */
class StreamDecoder
{
public:
  StreamDecoder (int max_level, long long threads, std::size_t max_points)
  {
    raiseIfError (levelsError ("max_level", max_level, -1, max_encode_levels));
    checkThreads (threads);
    codec::DecoderOptions options;
    options.max_level = max_level;
    options.threads = static_cast<unsigned int> (threads);
    options.max_points = max_points;
    decoder_ = std::make_unique<codec::IncrementalDecoder> (options);
    decoder_->setLevelCallback ([this] (int) { made_ready_.push_back (decoder_->hierarchy ()); });
  }

  /** \brief The levels the bytes made ready, each as decode's arrays of P_level; InputError when the
   * stream is bad. */
  py::list append (const py::bytes& data)
  {
    const std::string_view bytes = data;
    made_ready_.clear ();
    bool ok;
    {
      py::gil_scoped_release release;
      ok = decoder_->append (reinterpret_cast<const std::uint8_t*> (bytes.data ()), bytes.size ());
    }
    py::list levels;
    for (const refine::Hierarchy& hierarchy : made_ready_)
    {
      py::dict level = hierarchyArrays (hierarchy, hierarchy.points.size ());
      level["level"] = static_cast<int> (hierarchy.level_offsets.size ()) - 2;
      levels.append (level);
    }
    made_ready_.clear ();
    if (!ok)
      throw InputError ("data", decoder_->error ());
    return levels;
  }

  /** \brief P_level (-1: the latest ready) as decode's arrays. */
  py::dict level (int level)
  {
    const int ready = decoder_->levelsReady ();
    if (ready == 0)
      throw InputError ("level", "no level is ready yet");
    if (level < -1 || level >= ready)
      throw py::value_error ("level: " + std::to_string (level) + " is not ready (levels_ready is " +
                             std::to_string (ready) + ")");
    const refine::Hierarchy* hierarchy;
    {
      py::gil_scoped_release release;
      hierarchy = &decoder_->hierarchy ();
    }
    if (hierarchy->points.empty ())
      throw InputError ("data", decoder_->error ());
    py::dict result =
      hierarchyArrays (*hierarchy, level < 0 ? hierarchy->points.size () : hierarchy->prefixSize (level));
    result["level"] = level < 0 ? ready - 1 : level;
    return result;
  }

  const codec::IncrementalDecoder& decoder () const { return *decoder_; }

private:
  std::unique_ptr<codec::IncrementalDecoder> decoder_;
  std::vector<refine::Hierarchy> made_ready_; ///< during append: the levels it made ready
};

} // namespace

void
defineStreamDecoder (py::module_& m)
{
  py::class_<StreamDecoder> (
    m, "StreamDecoder",
    "A stream decoded as its bytes arrive (progressive transmission): append(bytes) returns the levels "
    "those bytes made ready, each decoded as soon as the last byte of its chunk is in, from the level before "
    "(no level is decoded twice), as decode(max_level=k)'s dict (bit for bit) with its level k (0: the base "
    "set). level(k) gives P_k again later (its positions; a level before the latest has the latest level's "
    "normals). The geometry only: a stream's colours or intensities and its points chunk are not decoded "
    "(skipped names them).")
    .def (py::init<int, long long, std::size_t> (), py::kw_only (), py::arg ("max_level") = -1,
          py::arg ("threads") = 0LL, py::arg ("max_points") = codec::DecoderOptions ().max_points)
    .def ("append", &StreamDecoder::append, py::arg ("data"),
          "Decodes what the bytes complete; returns the levels made ready (a list of dicts, as decode's, with "
          "level). InputError on a bad stream (and on every append after it).")
    .def ("level", &StreamDecoder::level, py::arg ("level") = -1,
          "P_level (-1: the latest ready): points, normals, curvature, levels, displacements as decode's.")
    .def_property_readonly ("levels_ready", [] (const StreamDecoder& d) { return d.decoder ().levelsReady (); })
    .def_property_readonly ("levels_wanted", [] (const StreamDecoder& d) { return d.decoder ().levelsWanted (); })
    .def_property_readonly ("complete", [] (const StreamDecoder& d) { return d.decoder ().complete (); })
    .def_property_readonly ("bytes_received", [] (const StreamDecoder& d) { return d.decoder ().bytesReceived (); })
    .def_property_readonly ("bytes_read", [] (const StreamDecoder& d) { return d.decoder ().bytesRead (); })
    .def_property_readonly ("skipped", [] (const StreamDecoder& d) { return d.decoder ().skipped (); });
}

} // namespace python
} // namespace pcl_ppss
