// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file bench_options.h
 * \brief The command line of the benchmarks that take files and options as the tools do
 * (pcl_octree_codec, spacing_compare): positional arguments and value options, each given once, with
 * numbers checked against a range. Errors go to stderr as one line (pcl::console::print_error).
 */
#pragma once

#include <pcl/console/print.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

namespace pcl_ppss_bench {

/** \brief A command line split into positional arguments and the values of its value options. */
class CommandLine
{
public:
  std::vector<std::string> positional;

  /** \brief Splits \a argv: every argument among \a value_flags takes the next one as its value;
   * false, after one message, on an option given twice, an option without a value, or an argument
   * that starts with '-' and is none of them (numbers are values, not options). */
  bool parse (int argc, char** argv, const std::vector<std::string>& value_flags)
  {
    for (int i = 1; i < argc; ++i)
    {
      const std::string arg = argv[i];
      const bool known = std::find (value_flags.begin (), value_flags.end (), arg) != value_flags.end ();
      const char* refusal = nullptr;
      if (!known && arg.size () > 1 && arg[0] == '-' && !isNumber (arg))
        refusal = "Unknown option %s (see %s -h).\n";
      else if (!known)
        positional.push_back (arg);
      else if (values_.count (arg))
        refusal = "%s is given twice; give it once.\n";
      else if (i + 1 >= argc || argv[i + 1][0] == '\0')
        refusal = "%s needs a value.\n";
      else
        values_[arg] = argv[++i];
      if (refusal)
      {
        pcl::console::print_error (refusal, arg.c_str (), argv[0]);
        return false;
      }
    }
    return true;
  }

  /** \brief The value of \a flag into \a value when it is given (unchanged otherwise): false, after
   * one message, when it is not a number in [\a lo, \a hi] (an integer when \a integer). */
  bool number (const std::string& flag, double lo, double hi, double& value, bool integer = false) const
  {
    const auto it = values_.find (flag);
    if (it == values_.end ())
      return true;
    const double parsed = std::strtod (it->second.c_str (), nullptr);
    if (!isNumber (it->second) || !(parsed >= lo && parsed <= hi) || (integer && parsed != std::floor (parsed)))
    {
      pcl::console::print_error (integer ? "%s %s: expected an integer in [%.0f, %.0f].\n"
                                         : "%s %s: expected a number in [%g, %g].\n",
                                 flag.c_str (), it->second.c_str (), lo, hi);
      return false;
    }
    value = parsed;
    return true;
  }

private:
  std::map<std::string, std::string> values_;

  static bool isNumber (const std::string& text)
  {
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod (text.c_str (), &end);
    return !text.empty () && *end == '\0' && errno != ERANGE && std::isfinite (v);
  }
};

} // namespace pcl_ppss_bench
