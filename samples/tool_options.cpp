// SPDX-License-Identifier: BSD-3-Clause
// The tools' command lines (tool_common.h): help, positional arguments and options, typed option values,
// renamed options, the derived width and the memory budget of a level count.
#include "tool_common.h"

#include <pcl_ppss/point_spacing.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace pcl_ppss {
namespace tools {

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

} // namespace tools
} // namespace pcl_ppss
