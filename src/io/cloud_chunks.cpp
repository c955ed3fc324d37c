// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/io/cloud_chunks.h>
#include <pcl_ppss/io/cloud_header.h>
#include <pcl_ppss/io/cloud_reader.h>

#include <pcl/common/point_tests.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>

namespace pcl_ppss {
namespace io {

namespace {

using Layout = FileChunks::Layout;

/** Sets the offset of field \a name (one of x, y, z) when its type is a float or a double. */
void
placeCoordinate (const std::string& name, std::uint64_t offset, std::uint64_t size, char type, Layout& layout,
                 int& found)
{
  const int axis = name == "x" ? 0 : name == "y" ? 1 : name == "z" ? 2 : -1;
  if (axis < 0 || type != 'F' || (size != 4 && size != 8))
    return;
  layout.offset[axis] = offset;
  layout.is_double[axis] = size == 8;
  found |= 1 << axis;
}

/** The layout of a file of \a file_bytes whose \a header declares fixed-size binary records in the
 * host's order, x, y, z among them, and which holds them all: a binary PCD file that PCL reads, or a
 * binary little-endian PLY file whose first element is the vertices, with no list property. binary
 * false for any other (which is then loaded whole, and refused there if it is not readable). */
Layout
layoutOf (const CloudHeader& header, std::uint64_t file_bytes)
{
  if (header.data != CloudData::binary || !header.consistent || header.elements.empty ())
    return Layout ();
  const CloudElement& points = header.elements[0];
  if ((header.ply && points.name != "vertex") || points.hasList () || header.header_bytes > file_bytes ||
      static_cast<long double> (points.records) * static_cast<long double> (points.record_bytes) >
        static_cast<long double> (file_bytes - header.header_bytes))
    return Layout ();
  Layout layout;
  int found = 0;
  for (const auto& f : points.fields)
    if (f.count == 1)
      placeCoordinate (f.name, f.offset, f.size, f.type, layout, found);
  layout.header_bytes = header.header_bytes;
  layout.record_bytes = points.record_bytes;
  layout.records = points.records;
  layout.binary = found == 7;
  return layout;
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
    CloudHeader header;
    std::string error; // a file whose header is not readable is loaded whole, and refused there
    const bool read = readCloudHeader (in, extensionOf (path) != ".pcd", header, error);
    in.clear ();
    in.seekg (0, std::ios::end);
    const std::streamoff bytes = in.tellg ();
    layouts_.push_back (read && bytes >= 0 ? layoutOf (header, static_cast<std::uint64_t> (bytes)) : Layout ());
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
    return loadCloud (paths_[file], loaded_, non_finite, error);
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
      if (file_ + 1 >= paths_.size ())
        file_ = paths_.size (); // the last file: the end
      else if (!open (file_ + 1, error))
        return false;
    }
    else if (done)
      break;
  }
  return !chunk.empty ();
}

} // namespace io
} // namespace pcl_ppss
