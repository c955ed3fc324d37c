// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/io/cloud_header.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace pcl_ppss {
namespace io {

namespace {

bool
parseCount (const std::string& word, std::uint64_t& value)
{
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull (word.c_str (), &end, 10);
  if (word.empty () || word[0] == '-' || *end != '\0' || errno == ERANGE)
    return false;
  value = v;
  return true;
}

/** Adds \a size x \a count to \a total; false when the sum would pass 2^64. */
bool
addBytes (std::uint64_t& total, std::uint64_t size, std::uint64_t count)
{
  std::uint64_t bytes = 0;
  return !__builtin_mul_overflow (size, count, &bytes) && !__builtin_add_overflow (total, bytes, &total);
}

// ---- PCD -----------------------------------------------------------------------------------------

/** The declarations of a PCD header before its DATA line. */
struct PcdLines
{
  std::vector<std::string> fields, sizes, types, counts;
  std::uint64_t width = 0, height = 1, points = 0;
};

/** Takes one header line into \a lines; false with \a error on a WIDTH, HEIGHT or POINTS that is not
 * a count. */
bool
pcdLine (const std::string& key, const std::vector<std::string>& rest, PcdLines& lines, std::string& error)
{
  if (key == "FIELDS")
    lines.fields = rest;
  else if (key == "SIZE")
    lines.sizes = rest;
  else if (key == "TYPE")
    lines.types = rest;
  else if (key == "COUNT")
    lines.counts = rest;
  else if ((key == "WIDTH" || key == "HEIGHT" || key == "POINTS") && rest.size () == 1 &&
           !parseCount (rest[0], key == "WIDTH"    ? lines.width
                                 : key == "HEIGHT" ? lines.height
                                                   : lines.points))
  {
    error = "the header's " + key + " is not a count";
    return false;
  }
  return true;
}

/** The points element of a PCD header: a field for every SIZE, named and typed by FIELDS and TYPE. */
bool
pcdPoints (const PcdLines& lines, CloudHeader& header, std::string& error)
{
  CloudElement points;
  points.name = "points";
  std::uint64_t grid = 0;
  if (__builtin_mul_overflow (lines.width, lines.height, &grid))
  {
    error = "the header's WIDTH x HEIGHT is beyond 2^64 points";
    return false;
  }
  points.records = std::max (lines.points, grid);
  for (std::size_t f = 0; f < lines.sizes.size (); ++f)
  {
    CloudField field;
    field.name = f < lines.fields.size () ? lines.fields[f] : "";
    field.type = f < lines.types.size () ? lines.types[f][0] : '?';
    if (!parseCount (lines.sizes[f], field.size) ||
        (f < lines.counts.size () && !parseCount (lines.counts[f], field.count)))
    {
      error = "the header's SIZE or COUNT is not a list of counts";
      return false;
    }
    field.offset = points.record_bytes;
    if (!addBytes (points.record_bytes, field.size, field.count))
    {
      error = "the header's SIZE and COUNT make a record of more than 2^64 bytes";
      return false;
    }
    points.fields.push_back (field);
  }
  const std::size_t n = lines.sizes.size ();
  header.consistent = lines.fields.size () == n && lines.types.size () == n &&
                      (lines.counts.empty () || lines.counts.size () == n) && lines.points == grid;
  header.elements.push_back (std::move (points));
  return true;
}

bool
readPcd (std::istream& in, CloudHeader& header, std::string& error)
{
  PcdLines lines;
  std::string line;
  for (int count = 0; count < 64 && std::getline (in, line); ++count)
  {
    header.header_bytes += line.size () + 1;
    std::istringstream words (line);
    std::string key, word;
    words >> key;
    std::vector<std::string> rest;
    while (words >> word)
      rest.push_back (word);
    if (key == "DATA")
    {
      const std::string kind = rest.empty () ? "" : rest[0];
      header.data = kind == "ascii"               ? CloudData::ascii
                    : kind == "binary"            ? CloudData::binary
                    : kind == "binary_compressed" ? CloudData::binary_compressed
                                                  : CloudData::unknown;
      return pcdPoints (lines, header, error);
    }
    if (!pcdLine (key, rest, lines, error))
      return false;
  }
  error = "no PCD header (no DATA line)";
  return false;
}

// ---- PLY -----------------------------------------------------------------------------------------

/** Bytes of a PLY scalar type; 0 for an unknown one. */
std::uint64_t
plyTypeSize (const std::string& type)
{
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8")
    return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16")
    return 2;
  if (type == "int" || type == "uint" || type == "float" || type == "int32" || type == "uint32" || type == "float32")
    return 4;
  if (type == "double" || type == "float64")
    return 8;
  return 0;
}

/** PCD's letter of a known PLY scalar type. */
char
plyTypeLetter (const std::string& type)
{
  if (type == "float" || type == "float32" || type == "double" || type == "float64")
    return 'F';
  return type[0] == 'u' ? 'U' : 'I';
}

/** A property line's words after "property": "TYPE NAME" or "list COUNT_TYPE ITEM_TYPE NAME". */
bool
plyProperty (const std::string& a, const std::string& b, const std::string& c, const std::string& d,
             CloudHeader& header, std::string& error)
{
  const bool list = a == "list";
  const std::string& type = list ? b : a;
  for (const std::string* t : {&type, list ? &c : &type})
    if (plyTypeSize (*t) == 0)
    {
      error = "the header has a property of unknown type '" + *t + "'";
      return false;
    }
  if (header.elements.empty ()) // a property of no element: nothing to hold
    return true;
  CloudElement& element = header.elements.back ();
  CloudField field;
  field.name = list ? d : b;
  field.size = plyTypeSize (type);
  field.type = plyTypeLetter (type);
  field.offset = element.record_bytes;
  field.list = list; // a list holds at least its count (a list of 0 items)
  element.record_bytes += field.size;
  element.fields.push_back (field);
  return true;
}

bool
readPly (std::istream& in, CloudHeader& header, std::string& error)
{
  std::string line;
  for (int lines = 0; lines < 4096 && std::getline (in, line); ++lines)
  {
    header.header_bytes += line.size () + 1;
    if (!line.empty () && line.back () == '\r')
      line.pop_back ();
    if (lines == 0 && line != "ply")
      break;
    std::istringstream words (line);
    std::string key, a, b, c, d;
    words >> key >> a >> b >> c >> d;
    if (key == "format")
      header.data = a == "ascii"                  ? CloudData::ascii
                    : a == "binary_little_endian" ? CloudData::binary
                    : a == "binary_big_endian"    ? CloudData::binary_big_endian
                                                  : CloudData::unknown;
    else if (key == "element")
    {
      CloudElement element;
      element.name = a;
      if (!parseCount (b, element.records))
      {
        error = "the header's element " + a + " has no count";
        return false;
      }
      header.elements.push_back (std::move (element));
    }
    else if (key == "property" && !plyProperty (a, b, c, d, header, error))
      return false;
    else if (key == "end_header")
      return true;
  }
  error = "no PLY header (the file does not start with 'ply' and a header ending in end_header)";
  return false;
}

// ---- What the header declares ------------------------------------------------------------------

/** \brief A PCD or PLY header's promise: \a records of at least \a min_bytes (binary) or \a values
 * values (ascii, at least 2 bytes each: a digit and a separator). Long double: a hostile header's
 * products may pass 2^64. */
struct DeclaredData
{
  long double min_bytes = 0; ///< binary: bytes the records need at least
  long double values = 0;    ///< ascii: values the records hold at least
  long double records = 0;
};

DeclaredData
declaredData (const CloudHeader& header)
{
  DeclaredData data;
  for (const auto& element : header.elements)
  {
    const auto records = static_cast<long double> (element.records);
    long double values = 0;
    for (const auto& f : element.fields)
      values += static_cast<long double> (f.count);
    data.records += records;
    data.min_bytes += records * static_cast<long double> (element.record_bytes);
    data.values += records * values;
  }
  return data;
}

} // namespace

bool
CloudElement::hasList () const
{
  return std::any_of (fields.begin (), fields.end (), [] (const CloudField& f) { return f.list; });
}

bool
readCloudHeader (std::istream& in, bool ply, CloudHeader& header, std::string& error)
{
  header = CloudHeader ();
  header.ply = ply;
  return ply ? readPly (in, header, error) : readPcd (in, header, error);
}

bool
holdsDeclaredData (const CloudHeader& header, std::istream& in, std::uint64_t file_bytes, std::string& error)
{
  const DeclaredData data = declaredData (header);
  const std::uint64_t header_bytes = header.header_bytes;
  const long double held = file_bytes > header_bytes ? static_cast<long double> (file_bytes - header_bytes) : 0;
  long double needed = header.data == CloudData::ascii ? 2 * data.values - 1 : data.min_bytes;
  if (header.data == CloudData::binary_compressed)
  {
    // binary_compressed: two u32 sizes, then LZF data, which shrinks at most about 90 times.
    std::uint32_t sizes[2] = {0, 0};
    in.read (reinterpret_cast<char*> (sizes), sizeof (sizes));
    if (!in || sizes[1] != data.min_bytes || sizes[0] + 8.0L > held || data.min_bytes > 100.0L * sizes[0] + 1024)
      needed = held + 1;
    else
      needed = 0;
  }
  if (needed <= held)
    return true;
  char text[160];
  std::snprintf (text, sizeof (text), "the header declares %.0Lf points, more than the file's %llu bytes can hold",
                 data.records, static_cast<unsigned long long> (file_bytes));
  error = std::string (text) + "; the file is cut short or its header is wrong";
  return false;
}

} // namespace io
} // namespace pcl_ppss
