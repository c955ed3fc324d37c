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

bool
loadCloud (const std::string& path, pcl::PointCloud<pcl::PointXYZ>& cloud, std::size_t& non_finite)
{
  non_finite = 0;
  cloud.clear ();
  if (!isCloudExtension (path))
  {
    pcl::console::print_error ("%s: unsupported file type (expected .pcd or .ply).\n", path.c_str ());
    return false;
  }
  std::ifstream probe (path, std::ios::binary);
  if (!probe)
  {
    pcl::console::print_error ("%s: cannot open the file (missing or unreadable).\n", path.c_str ());
    return false;
  }
  probe.close ();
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
  if (blob.width * blob.height > 0)
  {
    for (const char* name : {"x", "y", "z"})
      if (std::none_of (blob.fields.begin (), blob.fields.end (), [&] (const pcl::PCLPointField& f) { return f.name == name; }))
      {
        pcl::console::print_error ("%s: the points have no %s coordinate.\n", path.c_str (), name);
        return false;
      }
    pcl::fromPCLPointCloud2 (blob, cloud);
  }
  const std::size_t before = cloud.size ();
  cloud.erase (std::remove_if (cloud.begin (), cloud.end (), [] (const pcl::PointXYZ& p) { return !pcl::isFinite (p); }),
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
  return true;
}

namespace {

/** \brief Run \a write on a temporary file beside \a path, then rename it into place. */
template <typename Writer>
bool
writeAtomically (const std::string& path, Writer&& write)
{
  const std::string ext = extensionOf (path);
  if (ext != ".pcd" && ext != ".ply")
  {
    pcl::console::print_error ("%s: unsupported output type (expected .pcd or .ply).\n", path.c_str ());
    return false;
  }
  // Same directory, so that rename() is atomic; the extension stays last for PCL's writers.
  const std::string temporary = path + ".tmp" + std::to_string (::getpid ()) + ext;
  int status = -1;
  {
    const ScopedQuietConsole quiet;
    // PCL's binary PCD writer throws pcl::IOException (e.g. on an unwritable directory).
    try
    {
      status = write (temporary, ext == ".pcd");
    }
    catch (const std::exception&)
    {
      status = -1;
    }
  }
  if (status < 0 || std::rename (temporary.c_str (), path.c_str ()) != 0)
  {
    std::remove (temporary.c_str ());
    pcl::console::print_error ("%s: cannot write the file.\n", path.c_str ());
    return false;
  }
  return true;
}

} // namespace

template <typename PointT>
bool
saveCloudAtomically (const std::string& path, const pcl::PointCloud<PointT>& cloud)
{
  return writeAtomically (path, [&] (const std::string& file, bool pcd) {
    return pcd ? pcl::io::savePCDFileBinary (file, cloud) : pcl::io::savePLYFileBinary (file, cloud);
  });
}

namespace {

/** \brief PCL 1.13's binary PCD writer for PCLPointCloud2 leaves zero bytes after the last record (it
 * maps a page more than it fills); cut the file to its header plus \a data_size bytes. */
bool
trimBinaryPcd (const std::string& file, std::size_t data_size)
{
  std::ifstream in (file, std::ios::binary);
  std::string line;
  std::size_t header = 0;
  for (int lines = 0; lines < 64 && std::getline (in, line); ++lines)
  {
    header += line.size () + 1;
    if (line.compare (0, 5, "DATA ") == 0)
    {
      in.close ();
      return ::truncate (file.c_str (), static_cast<off_t> (header + data_size)) == 0;
    }
  }
  return false;
}

} // namespace

bool
saveCloudAtomically (const std::string& path, const pcl::PCLPointCloud2& cloud)
{
  return writeAtomically (path, [&] (const std::string& file, bool pcd) {
    if (!pcd)
      return pcl::io::savePLYFile (file, cloud, Eigen::Vector4f::Zero (), Eigen::Quaternionf::Identity (), true);
    const int status = pcl::io::savePCDFile (file, cloud, Eigen::Vector4f::Zero (), Eigen::Quaternionf::Identity (), true);
    const std::size_t data_size = static_cast<std::size_t> (cloud.width) * cloud.height * cloud.point_step;
    return status < 0 || !trimBinaryPcd (file, data_size) ? -1 : status;
  });
}

bool
saveBytesAtomically (const std::string& path, const std::vector<std::uint8_t>& bytes)
{
  const std::string temporary = path + ".tmp" + std::to_string (::getpid ());
  bool ok = false;
  {
    std::ofstream out (temporary, std::ios::binary | std::ios::trunc);
    if (out)
    {
      out.write (reinterpret_cast<const char*> (bytes.data ()), static_cast<std::streamsize> (bytes.size ()));
      out.close ();
      ok = static_cast<bool> (out);
    }
  }
  if (!ok || std::rename (temporary.c_str (), path.c_str ()) != 0)
  {
    std::remove (temporary.c_str ());
    pcl::console::print_error ("%s: cannot write the file.\n", path.c_str ());
    return false;
  }
  return true;
}

bool
readFileBytes (const std::string& path, std::vector<std::uint8_t>& bytes)
{
  bytes.clear ();
  std::ifstream in (path, std::ios::binary);
  if (!in)
  {
    pcl::console::print_error ("%s: cannot open the file.\n", path.c_str ());
    return false;
  }
  bytes.assign (std::istreambuf_iterator<char> (in), std::istreambuf_iterator<char> ());
  if (in.bad ())
  {
    pcl::console::print_error ("%s: cannot read the file.\n", path.c_str ());
    return false;
  }
  return true;
}

pcl::PCLPointCloud2
levelCloud (const pcl::PointCloud<pcl::PointNormal>& cloud, const refine::Hierarchy& hierarchy, std::size_t count)
{
  pcl::PCLPointCloud2 out;
  if (count >= cloud.size ())
    pcl::toPCLPointCloud2 (cloud, out); // the whole cloud: no prefix copy
  else
  {
    pcl::PointCloud<pcl::PointNormal> prefix;
    prefix.assign (cloud.begin (), cloud.begin () + static_cast<std::ptrdiff_t> (count), static_cast<pcl::index_t> (count));
    pcl::toPCLPointCloud2 (prefix, out);
  }
  const std::size_t points = std::min (count, cloud.size ());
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

template bool saveCloudAtomically<pcl::PointXYZ> (const std::string&, const pcl::PointCloud<pcl::PointXYZ>&);
template bool saveCloudAtomically<pcl::PointNormal> (const std::string&, const pcl::PointCloud<pcl::PointNormal>&);
template bool saveCloudAtomically<pcl::PointXYZRGB> (const std::string&, const pcl::PointCloud<pcl::PointXYZRGB>&);
template bool saveCloudAtomically<pcl::PointXYZRGBNormal> (const std::string&, const pcl::PointCloud<pcl::PointXYZRGBNormal>&);

bool
helpRequested (int argc, char** argv, void (*print_help) (const char* name), int& exit_code)
{
  if (argc >= 2 && !pcl::console::find_switch (argc, argv, "-h") && !pcl::console::find_switch (argc, argv, "--help"))
    return false;
  print_help (argv[0]);
  exit_code = argc < 2 ? EXIT_FAILURE : EXIT_SUCCESS;
  return true;
}

bool
splitArguments (int argc,
                char** argv,
                const std::vector<std::string>& value_flags,
                const std::vector<std::string>& switches,
                std::vector<std::string>& positional)
{
  positional.clear ();
  const auto contains = [] (const std::vector<std::string>& list, const std::string& arg) {
    return std::find (list.begin (), list.end (), arg) != list.end ();
  };
  for (int i = 1; i < argc; ++i)
  {
    const std::string arg = argv[i];
    if (contains (value_flags, arg))
      ++i; // its value is parsed and checked by parseDoubleOption / parseIntOption
    else if (arg.size () > 1 && arg[0] == '-' && !contains (switches, arg))
    {
      pcl::console::print_error ("Unknown option %s (see %s -h).\n", arg.c_str (), argv[0]);
      return false;
    }
    else if (!contains (switches, arg))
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

bool
inputAndOutputPaths (int argc,
                     char** argv,
                     const std::vector<std::string>& value_flags,
                     const std::vector<std::string>& switches,
                     std::string& in_path,
                     std::string& out_path,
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
  return true;
}

bool
deriveRadius (const pcl::PointCloud<pcl::PointXYZ>& cloud, double factor, const std::string& path, double& radius)
{
  const double spacing = estimatePointSpacing (cloud);
  radius = factor * spacing;
  if (!(radius > 0.0))
  {
    pcl::console::print_error ("%s: cannot derive -radius (fewer than 9 distinct points); give -radius.\n",
                               path.c_str ());
    return false;
  }
  pcl::console::print_info ("Derived -radius %g (%g x mean point spacing %g).\n", radius, factor, spacing);
  return true;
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
