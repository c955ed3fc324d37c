// SPDX-License-Identifier: BSD-3-Clause
#include "cloud_chunks.h"

#include "tool_common.h"

#include <pcl/common/point_tests.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

namespace pcl_ppss {
namespace tools {

namespace {

using Layout = FileChunks::Layout;

/** Sets the offset of field \a name (one of x, y, z) when its type is a float or a double. */
void
placeCoordinate (const std::string& name, std::size_t offset, std::size_t size, char type, Layout& layout, int& found)
{
  const int axis = name == "x" ? 0 : name == "y" ? 1 : name == "z" ? 2 : -1;
  if (axis < 0 || type != 'F' || (size != 4 && size != 8))
    return;
  layout.offset[axis] = offset;
  layout.is_double[axis] = size == 8;
  found |= 1 << axis;
}

/** The layout of a binary PCD file (binary false for any other kind). */
Layout
pcdLayout (std::istream& in)
{
  Layout layout;
  std::vector<std::string> fields, sizes, types, counts;
  std::size_t width = 0, height = 1, points = 0;
  std::string line;
  for (int lines = 0; lines < 64 && std::getline (in, line); ++lines)
  {
    layout.header_bytes += line.size () + 1;
    std::istringstream words (line);
    std::string key, word;
    words >> key;
    std::vector<std::string> rest;
    while (words >> word)
      rest.push_back (word);
    if (key == "FIELDS")
      fields = rest;
    else if (key == "SIZE")
      sizes = rest;
    else if (key == "TYPE")
      types = rest;
    else if (key == "COUNT")
      counts = rest;
    else if (key == "WIDTH" && rest.size () == 1)
      width = std::stoull (rest[0]);
    else if (key == "HEIGHT" && rest.size () == 1)
      height = std::stoull (rest[0]);
    else if (key == "POINTS" && rest.size () == 1)
      points = std::stoull (rest[0]);
    else if (key == "DATA")
    {
      if (rest.empty () || rest[0] != "binary" || sizes.size () != fields.size () || types.size () != fields.size ())
        return Layout ();
      int found = 0;
      for (std::size_t f = 0; f < fields.size (); ++f)
      {
        const std::size_t size = std::stoull (sizes[f]), count = f < counts.size () ? std::stoull (counts[f]) : 1;
        if (count == 1)
          placeCoordinate (fields[f], layout.record_bytes, size, types[f].empty () ? '?' : types[f][0], layout, found);
        layout.record_bytes += size * count;
      }
      layout.records = points > 0 ? points : width * height;
      layout.binary = found == 7;
      return layout;
    }
  }
  return Layout ();
}

/** Bytes of a PLY scalar type (4 for an unknown one, which the caller's checks then refuse). */
std::size_t
plyTypeBytes (const std::string& type)
{
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8")
    return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16")
    return 2;
  if (type == "double" || type == "float64")
    return 8;
  return 4;
}

/** The layout of a binary little-endian PLY file whose first element is the vertices (with no list
 * property); binary false otherwise. */
Layout
plyLayout (std::istream& in)
{
  Layout layout;
  std::string line;
  bool little = false, in_vertex = false, vertex_done = false;
  int found = 0;
  for (int lines = 0; lines < 4096 && std::getline (in, line); ++lines)
  {
    layout.header_bytes += line.size () + 1;
    if (!line.empty () && line.back () == '\r')
      line.pop_back ();
    std::istringstream words (line);
    std::string key, a, b;
    words >> key >> a >> b;
    if (key == "format")
      little = a == "binary_little_endian";
    else if (key == "element")
    {
      vertex_done = vertex_done || in_vertex;
      in_vertex = !vertex_done && a == "vertex";
      if (in_vertex)
        layout.records = std::stoull (b);
      else if (!vertex_done)
        return Layout (); // an element before the vertices
    }
    else if (key == "property" && in_vertex)
    {
      if (a == "list")
        return Layout ();
      const bool floating = a == "double" || a == "float64" || a == "float" || a == "float32";
      placeCoordinate (b, layout.record_bytes, plyTypeBytes (a), floating ? 'F' : '?', layout, found);
      layout.record_bytes += plyTypeBytes (a);
    }
    else if (key == "end_header")
    {
      layout.binary = little && found == 7;
      return layout;
    }
  }
  return Layout ();
}

double
coordinate (const std::uint8_t* record, std::size_t offset, bool is_double)
{
  if (is_double)
  {
    double v;
    std::memcpy (&v, record + offset, 8);
    return v;
  }
  float v;
  std::memcpy (&v, record + offset, 4);
  return v;
}

} // namespace

FileChunks::FileChunks (std::vector<std::string> paths, std::size_t chunk_points)
  : paths_ (std::move (paths)), chunk_points_ (chunk_points)
{
  for (const auto& path : paths_)
  {
    std::ifstream in (path, std::ios::binary);
    layouts_.push_back (extensionOf (path) == ".pcd" ? pcdLayout (in) : plyLayout (in));
  }
}

FileChunks::~FileChunks ()
{
  if (stream_)
    std::fclose (stream_);
}

bool
FileChunks::streamed () const
{
  return std::all_of (layouts_.begin (), layouts_.end (), [] (const Layout& l) { return l.binary; });
}

bool
FileChunks::rewind (std::string& error)
{
  if (stream_)
    std::fclose (stream_);
  stream_ = nullptr;
  loaded_.clear ();
  file_ = 0;
  return paths_.empty () || open (0, error);
}

bool
FileChunks::open (std::size_t file, std::string& error)
{
  file_ = file;
  record_ = loaded_next_ = 0;
  const Layout& layout = layouts_[file];
  if (!layout.binary)
  {
    std::size_t non_finite = 0;
    return loadCloud (paths_[file], loaded_, non_finite) || (error = paths_[file] + ": not readable", false);
  }
  stream_ = std::fopen (paths_[file].c_str (), "rb");
  if (!stream_ || std::fseek (stream_, static_cast<long> (layout.header_bytes), SEEK_SET) != 0)
    return (error = paths_[file] + ": cannot be read", false);
  return true;
}

bool
FileChunks::next (pcl::PointCloud<pcl::PointXYZ>& chunk, std::string& error)
{
  chunk.clear ();
  while (file_ < paths_.size () && chunk.empty ())
  {
    const Layout& layout = layouts_[file_];
    if (!layout.binary)
    {
      for (; loaded_next_ < loaded_.size () && chunk.size () < chunk_points_; ++loaded_next_)
        chunk.push_back (loaded_[loaded_next_]);
    }
    else
    {
      const std::size_t count = std::min (chunk_points_, layout.records - record_);
      std::vector<std::uint8_t> bytes (count * layout.record_bytes);
      if (std::fread (bytes.data (), 1, bytes.size (), stream_) != bytes.size ())
        return (error = paths_[file_] + ": the file ends before its " + std::to_string (layout.records) + " points",
                false);
      record_ += count;
      for (std::size_t k = 0; k < count; ++k)
      {
        const std::uint8_t* r = bytes.data () + k * layout.record_bytes;
        const double v[3] = {coordinate (r, layout.offset[0], layout.is_double[0]),
                             coordinate (r, layout.offset[1], layout.is_double[1]),
                             coordinate (r, layout.offset[2], layout.is_double[2])};
        if (!(std::isfinite (v[0]) && std::isfinite (v[1]) && std::isfinite (v[2])))
          continue;
        if (std::max ({std::abs (v[0]), std::abs (v[1]), std::abs (v[2])}) > max_coordinate)
          return (error = paths_[file_] + ": a coordinate is beyond the tools' range", false);
        chunk.push_back (pcl::PointXYZ (float (v[0]), float (v[1]), float (v[2])));
      }
    }
    const bool done = layout.binary ? record_ >= layout.records : loaded_next_ >= loaded_.size ();
    if (done && chunk.empty ())
    {
      if (stream_)
        std::fclose (stream_);
      stream_ = nullptr;
      loaded_.clear ();
      if (file_ + 1 < paths_.size () && !open (file_ + 1, error))
        return false;
      if (file_ + 1 >= paths_.size ())
        file_ = paths_.size ();
    }
    else if (done)
      break;
  }
  return !chunk.empty ();
}

} // namespace tools
} // namespace pcl_ppss
