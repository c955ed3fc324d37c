// SPDX-License-Identifier: BSD-3-Clause
#include "tool_common.h"

#include <pcl_ppss/point_spacing.h>

#include <pcl/common/common.h>
#include <pcl/common/point_tests.h>
#include <pcl/conversions.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <mutex>
#include <condition_variable>
#include <thread>
#include <sstream>
#include <unistd.h>

namespace pcl_ppss {
namespace tools {

bool
hasPcdDataLine (const std::string& path)
{
  std::ifstream in (path, std::ios::binary);
  std::string line;
  for (int lines = 0; lines < 64 && std::getline (in, line); ++lines)
  {
    if (line.compare (0, 5, "DATA ") != 0)
      continue;
    const std::string kind = line.substr (5, line.find_first_of (" \r\t", 5) - 5);
    return kind == "ascii" || kind == "binary" || kind == "binary_compressed";
  }
  return false;
}

ScopedQuietConsole::ScopedQuietConsole () : saved_level_ (pcl::console::getVerbosityLevel ())
{
  if (saved_level_ < pcl::console::L_DEBUG)
    pcl::console::setVerbosityLevel (pcl::console::L_ALWAYS);
}

ScopedQuietConsole::~ScopedQuietConsole ()
{
  pcl::console::setVerbosityLevel (static_cast<pcl::console::VERBOSITY_LEVEL> (saved_level_));
}

std::string
extensionOf (const std::string& path)
{
  const auto slash = path.find_last_of ('/');
  const auto dot = path.find_last_of ('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
    return "";
  std::string ext = path.substr (dot);
  std::transform (ext.begin (), ext.end (), ext.begin (), [] (unsigned char c) { return std::tolower (c); });
  return ext;
}

bool
isCloudExtension (const std::string& path)
{
  const std::string ext = extensionOf (path);
  return ext == ".pcd" || ext == ".ply";
}

/** \brief The first element of field \a field of point \a index, converted to double from any PCL type. */
double
fieldValue (const pcl::PCLPointCloud2& cloud, const pcl::PCLPointField& field, std::size_t index)
{
  const std::uint8_t* at = cloud.data.data () + index * cloud.point_step + field.offset;
  const auto as = [at] (auto zero) {
    decltype (zero) v;
    std::memcpy (&v, at, sizeof (v));
    return static_cast<double> (v);
  };
  switch (field.datatype)
  {
  case pcl::PCLPointField::INT8:
    return as (std::int8_t ());
  case pcl::PCLPointField::UINT8:
    return as (std::uint8_t ());
  case pcl::PCLPointField::INT16:
    return as (std::int16_t ());
  case pcl::PCLPointField::UINT16:
    return as (std::uint16_t ());
  case pcl::PCLPointField::INT32:
    return as (std::int32_t ());
  case pcl::PCLPointField::UINT32:
    return as (std::uint32_t ());
  case pcl::PCLPointField::INT64:
    return as (std::int64_t ());
  case pcl::PCLPointField::UINT64:
    return as (std::uint64_t ());
  case pcl::PCLPointField::FLOAT32:
    return as (float ());
  case pcl::PCLPointField::FLOAT64:
    return as (double ());
  case pcl::PCLPointField::BOOL:
    return as (std::uint8_t ());
  default:
    return std::numeric_limits<double>::quiet_NaN ();
  }
}

namespace {

/** \brief \a blob's x, y, z into \a cloud: PCL's own conversion for float coordinates, else each value
 * converted from its type (PCL's conversion would give zeros for double x y z). False (error printed)
 * on a coordinate beyond the float range. */
bool
coordinatesOf (const std::string& path, const pcl::PCLPointCloud2& blob, pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  const pcl::PCLPointField* xyz[3] = {nullptr, nullptr, nullptr};
  const char* names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k)
  {
    for (const auto& f : blob.fields)
      if (f.name == names[k])
        xyz[k] = &f;
    if (!xyz[k])
    {
      pcl::console::print_error ("%s: the points have no %s coordinate.\n", path.c_str (), names[k]);
      return false;
    }
  }
  if (std::all_of (xyz, xyz + 3,
                   [] (const pcl::PCLPointField* f) { return f->datatype == pcl::PCLPointField::FLOAT32; }))
  {
    pcl::fromPCLPointCloud2 (blob, cloud);
    return true;
  }
  const std::size_t points = static_cast<std::size_t> (blob.width) * blob.height;
  cloud.resize (points);
  const double float_max = std::numeric_limits<float>::max ();
  for (std::size_t i = 0; i < points; ++i)
    for (int k = 0; k < 3; ++k)
    {
      const double v = fieldValue (blob, *xyz[k], i);
      if (std::isfinite (v) && std::abs (v) > float_max)
      {
        pcl::console::print_error ("%s: coordinate %g is beyond the float range the tools compute in; scale the cloud "
                                   "down.\n",
                                   path.c_str (), v);
        return false;
      }
      cloud[i].data[k] = static_cast<float> (v);
    }
  return true;
}

/** \brief False (error printed) when \a cloud's coordinates are too large for float arithmetic:
 * squared distances of points more than about 1.8e19 apart overflow float (FLT_MAX 3.4e38), and the
 * levels displace points by up to max_gain x their spacing, so |coordinates| stay within
 * max_coordinate (1e15: (max_gain 1e3 x 1e15)^2 = 1e36 < FLT_MAX). */
bool
checkCoordinateRange (const std::string& path, const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  float largest = 0.0f;
  for (const auto& p : cloud)
    largest = std::max ({largest, std::abs (p.x), std::abs (p.y), std::abs (p.z)});
  if (largest <= max_coordinate)
    return true;
  pcl::console::print_error ("%s: a coordinate of magnitude %g is beyond the tools' limit %g (squared distances would "
                             "overflow float); scale or shift the cloud nearer the origin.\n",
                             path.c_str (), static_cast<double> (largest), max_coordinate);
  return false;
}

} // namespace

bool
loadCloud (const std::string& path, pcl::PointCloud<pcl::PointXYZ>& cloud, std::size_t& non_finite,
           pcl::PCLPointCloud2* blob_out)
{
  non_finite = 0;
  cloud.clear ();
  if (!isCloudExtension (path))
  {
    pcl::console::print_error ("%s: unsupported file type (expected .pcd or .ply).\n", path.c_str ());
    return false;
  }
  if (!checkDeclaredSize (path))
    return false;
  if (extensionOf (path) == ".pcd" && !hasPcdDataLine (path))
  {
    pcl::console::print_error ("%s: not a readable pcd file (no PCD header).\n", path.c_str ());
    return false;
  }
  // PCL's readers print several diagnostics of their own for one bad file: quiet them, and print
  // one message here (they are kept at debug verbosity).
  // Read the raw fields first: converting a file without x, y, z would give silent zeros.
  pcl::PCLPointCloud2 blob;
  int status = -1;
  {
    const ScopedQuietConsole quiet;
    try
    {
      if (extensionOf (path) == ".pcd")
        status = pcl::io::loadPCDFile (path, blob);
      else
        status = pcl::io::loadPLYFile (path, blob);
    }
    catch (const std::exception&)
    {
      status = -1;
    }
  }
  if (status < 0)
  {
    pcl::console::print_error ("%s: not a readable %s file.\n", path.c_str (), extensionOf (path).c_str () + 1);
    return false;
  }
  if (blob.width * blob.height > 0 && !coordinatesOf (path, blob, cloud))
    return false;
  if (blob_out)
    *blob_out = std::move (blob); // cloud holds the coordinates now: blob is not read again here
  const std::size_t before = cloud.size ();
  cloud.erase (
    std::remove_if (cloud.begin (), cloud.end (), [] (const pcl::PointXYZ& p) { return !pcl::isFinite (p); }),
    cloud.end ());
  non_finite = before - cloud.size ();
  cloud.width = static_cast<std::uint32_t> (cloud.size ());
  cloud.height = 1;
  cloud.is_dense = true;
  if (cloud.empty ())
  {
    if (before == 0)
      pcl::console::print_error ("%s: the cloud is empty (0 points).\n", path.c_str ());
    else
      pcl::console::print_error ("%s: the cloud has no finite points (%zu non-finite).\n", path.c_str (), non_finite);
    return false;
  }
  return checkCoordinateRange (path, cloud);
}

int
maxStreamLevel ()
{
  return static_cast<int> (codec::max_stream_levels);
}

bool
decodeStreamFile (const std::string& path, PPSSCodec<pcl::PointXYZ>& codec, pcl::PointCloud<pcl::PointNormal>& cloud,
                  int level)
{
  std::vector<std::uint8_t> bytes;
  if (!readFileBytes (path, bytes))
    return false;
  std::istringstream stream (std::string (bytes.begin (), bytes.end ()));
  bytes = {};
  bool ok;
  {
    const ScopedQuietConsole quiet; // the error is printed below, once
    ok = codec.decode (stream, cloud, level);
  }
  if (!ok)
    pcl::console::print_error ("%s: %s.\n", path.c_str (), withoutClassTag (codec.getErrorMessage ()).c_str ());
  return ok;
}

bool
checkFinitePoints (const std::string& path, const pcl::PointCloud<pcl::PointNormal>& cloud)
{
  const float limit = static_cast<float> (max_gain * max_coordinate);
  for (const auto& p : cloud)
    if (!(std::abs (p.x) <= limit && std::abs (p.y) <= limit && std::abs (p.z) <= limit))
    {
      pcl::console::print_error ("%s: the result has a point at (%g, %g, %g), non-finite or beyond %g; give smaller "
                                 "-gains.\n",
                                 path.c_str (), p.x, p.y, p.z, static_cast<double> (limit));
      return false;
    }
  return true;
}

pcl::PCLPointCloud2
levelCloud (const refine::Hierarchy& hierarchy, std::size_t count)
{
  pcl::PointCloud<pcl::PointNormal> prefix;
  hierarchyToCloud (hierarchy, prefix, count);
  pcl::PCLPointCloud2 out;
  pcl::toPCLPointCloud2 (prefix, out);
  const std::size_t points = prefix.size ();
  std::vector<float> level (points), displacement (points);
  for (std::size_t i = 0; i < points; ++i)
  {
    level[i] = static_cast<float> (hierarchy.levelOf (i));
    displacement[i] = static_cast<float> (hierarchy.displacements[i]);
  }
  appendFloatFields (out, {"level", "displacement"}, {&level, &displacement});
  return out;
}

bool
appendFloatFields (pcl::PCLPointCloud2& cloud, const std::vector<std::string>& names,
                   const std::vector<const std::vector<float>*>& columns)
{
  const std::size_t points = static_cast<std::size_t> (cloud.width) * cloud.height;
  if (names.size () != columns.size ())
    return false;
  for (const auto* column : columns)
    if (!column || column->size () != points)
      return false;
  // One new buffer for all the fields (each field appended alone would copy the data again).
  const std::uint32_t old_step = cloud.point_step;
  const std::uint32_t new_step = old_step + static_cast<std::uint32_t> (names.size () * sizeof (float));
  std::vector<std::uint8_t> data (points * new_step);
  for (std::size_t i = 0; i < points; ++i)
  {
    std::copy_n (cloud.data.data () + i * old_step, old_step, data.data () + i * new_step);
    for (std::size_t f = 0; f < columns.size (); ++f)
      std::memcpy (data.data () + i * new_step + old_step + f * sizeof (float), &(*columns[f])[i], sizeof (float));
  }
  for (std::size_t f = 0; f < names.size (); ++f)
  {
    pcl::PCLPointField field;
    field.name = names[f];
    field.offset = old_step + static_cast<std::uint32_t> (f * sizeof (float));
    field.datatype = pcl::PCLPointField::FLOAT32;
    field.count = 1;
    cloud.fields.push_back (field);
  }
  cloud.point_step = new_step;
  cloud.row_step = new_step * cloud.width;
  cloud.data.swap (data);
  return true;
}

bool
appendFloatField (pcl::PCLPointCloud2& cloud, const std::string& name, const std::vector<float>& values)
{
  return appendFloatFields (cloud, {name}, {&values});
}

bool
helpRequested (int argc, char** argv, void (*print_help) (const char* name), int& exit_code)
{
  if (argc >= 2 && !pcl::console::find_switch (argc, argv, "-h") && !pcl::console::find_switch (argc, argv, "--help"))
    return false;
  print_help (argv[0]);
  exit_code = argc < 2 ? EXIT_FAILURE : EXIT_SUCCESS;
  return true;
}

namespace {

bool
listed (const std::vector<std::string>& list, const std::string& arg)
{
  return std::find (list.begin (), list.end (), arg) != list.end ();
}

/** \brief True when \a text reads as an option name rather than a value: one of the tool's options,
 * or a dash and a letter that is not a number ("-inf" and "-nan" are values, refused later). */
bool
looksLikeOption (const std::string& text, const std::vector<std::string>& value_flags,
                 const std::vector<std::string>& switches)
{
  if (listed (value_flags, text) || listed (switches, text) || text == "-h" || text == "--help")
    return true;
  if (text.size () < 2 || text[0] != '-' || !std::isalpha (static_cast<unsigned char> (text[1])))
    return false;
  char* end = nullptr;
  std::strtod (text.c_str (), &end);
  return *end != '\0';
}

} // namespace

bool
splitArguments (int argc, char** argv, const std::vector<std::string>& value_flags,
                const std::vector<std::string>& switches, std::vector<std::string>& positional)
{
  positional.clear ();
  std::vector<std::string> seen;
  for (int i = 1; i < argc; ++i)
  {
    const std::string arg = argv[i];
    const bool value_flag = listed (value_flags, arg);
    if (value_flag || listed (switches, arg))
    {
      if (listed (seen, arg))
      {
        pcl::console::print_error ("%s is given twice; give it once.\n", arg.c_str ());
        return false;
      }
      seen.push_back (arg);
      if (!value_flag)
        continue;
      if (i + 1 >= argc || argv[i + 1][0] == '\0' || looksLikeOption (argv[i + 1], value_flags, switches))
      {
        if (i + 1 < argc && argv[i + 1][0] != '\0')
          pcl::console::print_error ("%s needs a value (it is followed by the option %s).\n", arg.c_str (),
                                     argv[i + 1]);
        else
          pcl::console::print_error ("%s needs a value.\n", arg.c_str ());
        return false;
      }
      ++i; // its value is parsed and checked by parseDoubleOption / parseIntOption
    }
    else if (arg.size () > 1 && arg[0] == '-')
    {
      pcl::console::print_error ("Unknown option %s (see %s -h).\n", arg.c_str (), argv[0]);
      return false;
    }
    else
      positional.push_back (arg);
  }
  return true;
}

namespace {

/** \brief The text after \a flag: null with \a ok true when the flag is absent, null with \a ok false
 * (after an error message) when it has no value. */
const char*
optionValue (int argc, char** argv, const char* flag, bool& ok)
{
  ok = true;
  const int at = pcl::console::find_argument (argc, argv, flag);
  if (at < 0)
    return nullptr;
  if (at + 1 >= argc)
  {
    pcl::console::print_error ("%s needs a value.\n", flag);
    ok = false;
    return nullptr;
  }
  return argv[at + 1];
}

} // namespace

bool
parseDoubleOption (int argc, char** argv, const char* flag, double& value, double min_value, double max_value)
{
  bool ok = true;
  const char* text = optionValue (argc, argv, flag, ok);
  if (!text)
    return ok;
  char* end = nullptr;
  const double parsed = std::strtod (text, &end);
  if (end == text || *end != '\0' || !std::isfinite (parsed) || parsed < min_value || parsed > max_value)
  {
    const double huge = std::numeric_limits<double>::max ();
    if (max_value >= huge && min_value <= -huge)
      pcl::console::print_error ("%s %s: expected a finite number.\n", flag, text);
    else if (max_value >= huge)
      pcl::console::print_error ("%s %s: expected a number >= %g.\n", flag, text, min_value);
    else
      pcl::console::print_error ("%s %s: expected a number in [%g, %g].\n", flag, text, min_value, max_value);
    return false;
  }
  value = parsed;
  return true;
}

bool
parseWidthOption (int argc, char** argv, const char* flag, double& h)
{
  const double max_double = std::numeric_limits<double>::max ();
  if (!parseDoubleOption (argc, argv, flag, h, -max_double, max_double))
    return false;
  const int at = pcl::console::find_argument (argc, argv, flag);
  if (at >= 0 && !(h > 0.0))
  {
    pcl::console::print_error ("%s %s: the Gaussian width must be > 0.\n", flag, argv[at + 1]);
    return false;
  }
  return true;
}

bool
parseChoiceOption (int argc, char** argv, const char* flag, const std::vector<std::string>& choices, std::string& value)
{
  bool ok = true;
  const char* text = optionValue (argc, argv, flag, ok);
  if (!text)
    return ok;
  if (std::find (choices.begin (), choices.end (), std::string (text)) == choices.end ())
  {
    std::string list;
    for (const auto& c : choices)
      list += (list.empty () ? "" : " or ") + c;
    pcl::console::print_error ("%s: expected %s (got '%s').\n", flag, list.c_str (), text);
    return false;
  }
  value = text;
  return true;
}

bool
parseKernelOption (int argc, char** argv, mls::WeightKernel& kernel)
{
  std::string name = mls::toString (kernel);
  if (!parseChoiceOption (argc, argv, "-kernel", {"compact", "gaussian"}, name))
    return false;
  kernel = name == "gaussian" ? mls::WeightKernel::Gaussian : mls::WeightKernel::Compact;
  return true;
}

bool
parseCheckedIntOption (int argc, char** argv, const char* flag, int& value,
                       const std::function<std::string (long long)>& check)
{
  bool ok = true;
  const char* text = optionValue (argc, argv, flag, ok);
  if (!text)
    return ok;
  char* end = nullptr;
  errno = 0;
  const long long parsed = std::strtoll (text, &end, 10);
  if (end == text || *end != '\0' || errno == ERANGE)
  {
    pcl::console::print_error ("%s %s: expected an integer.\n", flag, text);
    return false;
  }
  const std::string error = check (parsed);
  if (!error.empty ())
  {
    pcl::console::print_error ("%s.\n", error.c_str ());
    return false;
  }
  value = static_cast<int> (parsed);
  return true;
}

bool
parseThreadsOption (int argc, char** argv, int& threads)
{
  return parseCheckedIntOption (argc, argv, "-threads", threads,
                                [] (long long t) { return pcl_ppss::threadsError ("-threads", t); });
}

bool
parseLevelsOption (int argc, char** argv, const char* flag, int& levels, int min_levels, int max_levels)
{
  return parseCheckedIntOption (argc, argv, flag, levels,
                                [&] (long long l) { return pcl_ppss::levelsError (flag, l, min_levels, max_levels); });
}

bool
parseIntOption (int argc, char** argv, const char* flag, int& value, int min_value, int max_value)
{
  bool ok = true;
  const char* text = optionValue (argc, argv, flag, ok);
  if (!text)
    return ok;
  char* end = nullptr;
  const long parsed = std::strtol (text, &end, 10);
  if (end == text || *end != '\0' || parsed < min_value || parsed > max_value)
  {
    pcl::console::print_error ("%s %s: expected an integer in [%d, %d].\n", flag, text, min_value, max_value);
    return false;
  }
  value = static_cast<int> (parsed);
  return true;
}

ProgressCallback
makeProgressPrinter (const std::string& label)
{
  const auto start = std::chrono::steady_clock::now ();
  auto last_percent = std::make_shared<int> (-1);
  const bool terminal = ::isatty (STDERR_FILENO) != 0;
  return [=] (std::size_t done, std::size_t total) {
    const int percent = total == 0 ? 100 : static_cast<int> ((100 * done) / total);
    const double seconds = std::chrono::duration<double> (std::chrono::steady_clock::now () - start).count ();
    // On a terminal, a live line; in a log, only jobs past a second report, every 10%.
    if (terminal)
      std::fprintf (stderr, "\r%s: %3d%%", label.c_str (), percent);
    else if (seconds > 1.0 && percent / 10 != *last_percent / 10)
      std::fprintf (stderr, "%s: %d%%\n", label.c_str (), percent);
    if (terminal && done >= total)
      std::fprintf (stderr, "\n");
    *last_percent = percent;
    return true;
  };
}

struct ProgressPrinter::State
{
  std::mutex mutex;
  std::condition_variable wake;
  bool stop = false;
  int percent = 0;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now (), last_print = start;
  std::thread heartbeat;
};

ProgressPrinter::ProgressPrinter (const std::string& label) : state_ (std::make_shared<State> ())
{
  double interval = 5.0;
  if (const char* text = std::getenv ("PCL_PPSS_PROGRESS_SECONDS"))
  {
    const double parsed = std::atof (text);
    if (parsed > 0.0 && parsed <= 3600.0)
      interval = parsed;
  }
  State& s = *state_;
  s.heartbeat = std::thread ([&s, label, interval] {
    std::unique_lock<std::mutex> lock (s.mutex);
    const auto period = std::chrono::duration<double> (interval);
    while (!s.stop)
    {
      s.wake.wait_for (lock, period);
      const auto now = std::chrono::steady_clock::now ();
      if (s.stop || now - s.last_print < period)
        continue;
      std::fprintf (stderr, "%s: %d%% after %.0f s\n", label.c_str (), s.percent,
                    std::chrono::duration<double> (now - s.start).count ());
      s.last_print = now;
    }
  });
}

ProgressPrinter::~ProgressPrinter ()
{
  {
    const std::lock_guard<std::mutex> lock (state_->mutex);
    state_->stop = true;
  }
  state_->wake.notify_all ();
  state_->heartbeat.join ();
}

ProgressCallback
ProgressPrinter::callback () const
{
  const std::shared_ptr<State> s = state_;
  return [s] (std::size_t done, std::size_t total) {
    const int percent = total == 0 ? 100 : static_cast<int> ((100 * done) / total);
    const std::lock_guard<std::mutex> lock (s->mutex);
    // A line at every 10% past the first second (printed by the heartbeat thread, at once).
    const auto now = std::chrono::steady_clock::now ();
    if (percent / 10 != s->percent / 10 && now - s->start > std::chrono::seconds (1))
      s->last_print = std::chrono::steady_clock::time_point ();
    s->percent = percent;
    if (s->last_print == std::chrono::steady_clock::time_point ())
      s->wake.notify_all ();
    return true;
  };
}

bool
checkLevelsFitMemory (const pcl_ppss::MemoryCheckNames& names, int levels,
                      const std::function<double (int)>& estimated_points)
{
  const std::string error = pcl_ppss::memoryError (names, levels, estimated_points);
  if (error.empty ())
    return true;
  pcl::console::print_error ("%s.\n", error.c_str ());
  return false;
}

bool
inputAndOutputPaths (int argc, char** argv, const std::vector<std::string>& value_flags,
                     const std::vector<std::string>& switches, std::string& in_path, std::string& out_path,
                     const std::string& output_extension)
{
  std::vector<std::string> paths;
  if (!splitArguments (argc, argv, value_flags, switches, paths))
    return false;
  const std::string expected = output_extension.empty () ? ".pcd or .ply" : output_extension;
  if (paths.size () != 2)
  {
    pcl::console::print_error ("Expected an input and an output file (%s); see %s -h.\n", expected.c_str (), argv[0]);
    return false;
  }
  if (!output_extension.empty ())
  {
    if (extensionOf (paths[1]) != output_extension)
    {
      pcl::console::print_error ("%s: unsupported output type (expected %s).\n", paths[1].c_str (), expected.c_str ());
      return false;
    }
  }
  else if (!isCloudExtension (paths[1]))
  {
    pcl::console::print_error ("%s: unsupported output type (expected .pcd or .ply).\n", paths[1].c_str ());
    return false;
  }
  in_path = paths[0];
  out_path = paths[1];
  return checkOutputPaths ({out_path}, {in_path});
}

bool
deriveWidth (const pcl::PointCloud<pcl::PointXYZ>& cloud, double factor, const std::string& path, double& width)
{
  const double spacing = estimatePointSpacing (cloud);
  width = factor * spacing;
  if (!(width > 0.0))
  {
    pcl::console::print_error ("%s: cannot derive -width (fewer than 9 distinct points); give -width.\n",
                               path.c_str ());
    return false;
  }
  pcl::console::print_info ("Derived -width %g (%g x mean point spacing %g).\n", width, factor, spacing);
  return true;
}

bool
acceptRenamedFlags (int argc, char** argv, const std::vector<RenamedFlag>& renamed)
{
  std::string tool = argc > 0 ? argv[0] : "";
  tool = tool.substr (tool.find_last_of ('/') + 1);
  for (const RenamedFlag& flag : renamed)
  {
    std::vector<int> at;
    for (int i = 1; i < argc; ++i)
      if (std::string (argv[i]) == flag.old_name)
        at.push_back (i);
    if (at.empty ())
      continue;
    if (at.size () > 1)
    {
      pcl::console::print_error ("%s is given twice; give it once.\n", flag.old_name);
      return false;
    }
    if (pcl::console::find_argument (argc, argv, flag.new_name) >= 0)
    {
      pcl::console::print_error ("%s and %s are one option (%s is its old name); give %s only.\n", flag.old_name,
                                 flag.new_name, flag.old_name, flag.new_name);
      return false;
    }
    std::fprintf (stderr, "%s: %s is deprecated; use %s\n", tool.c_str (), flag.old_name, flag.new_name);
    argv[at.front ()] = const_cast<char*> (flag.new_name);
  }
  return true;
}

std::string
withoutClassTag (const std::string& message)
{
  const std::size_t end = message.find ("] ");
  if (message.rfind ("[pcl_ppss::", 0) != 0 || end == std::string::npos)
    return message;
  return message.substr (end + 2);
}

double
boundingBoxDiagonal (const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  if (cloud.empty ())
    return 0.0;
  pcl::PointXYZ min_p, max_p;
  pcl::getMinMax3D (cloud, min_p, max_p);
  return (max_p.getVector3fMap ().cast<double> () - min_p.getVector3fMap ().cast<double> ()).norm ();
}

} // namespace tools
} // namespace pcl_ppss
