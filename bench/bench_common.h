// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file bench_common.h
 * \brief Small helpers of the benchmarks: printf-style formatting, medians, wall time, and the
 * machine's description (CPU model, usable cores, load average) for the reports.
 */
#pragma once

#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

// Set by bench/CMakeLists.txt; the defaults keep a bare compile working.
#ifndef PCL_PPSS_BENCH_DATA_DIR
#define PCL_PPSS_BENCH_DATA_DIR "data"
#endif
#ifndef PCL_PPSS_BENCH_BUILD_TYPE
#define PCL_PPSS_BENCH_BUILD_TYPE "unknown"
#endif

namespace pcl_ppss_bench {

/** \brief printf into a std::string (up to 1023 characters). */
inline std::string format (const char* fmt, ...) __attribute__ ((format (printf, 1, 2)));

inline std::string
format (const char* fmt, ...)
{
  char buffer[1024];
  va_list args;
  va_start (args, fmt);
  std::vsnprintf (buffer, sizeof (buffer), fmt, args);
  va_end (args);
  return buffer;
}

/** \brief Median (NaN for no values). */
inline double
median (std::vector<double> values)
{
  if (values.empty ())
    return std::nan ("");
  std::sort (values.begin (), values.end ());
  const std::size_t n = values.size ();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

/** \brief Seconds since \a start on the steady clock. */
inline double
secondsSince (std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double> (std::chrono::steady_clock::now () - start).count ();
}

/** \brief The value of the first "key : value" line of \a path starting with \a key. */
inline std::string
readFirstValue (const char* path, const char* key)
{
  std::ifstream file (path);
  std::string line;
  while (std::getline (file, line))
    if (line.compare (0, std::strlen (key), key) == 0 && line.find (':') != std::string::npos)
    {
      std::string value = line.substr (line.find (':') + 1);
      value.erase (0, value.find_first_not_of (" \t"));
      return value;
    }
  return "unknown";
}

/** \brief The three load averages of /proc/loadavg. */
inline std::string
readLoadAverage ()
{
  std::ifstream file ("/proc/loadavg");
  std::string one, five, fifteen;
  if (!(file >> one >> five >> fifteen))
    return "unknown";
  return one + ", " + five + ", " + fifteen;
}

/** \brief Cores this process may run on (sched_getaffinity), -1 if unknown. */
inline int
affinityCpuCount ()
{
  cpu_set_t set;
  CPU_ZERO (&set);
  return sched_getaffinity (0, sizeof (set), &set) == 0 ? CPU_COUNT (&set) : -1;
}

/** \brief The program's command line, space-separated. */
inline std::string
commandLine (int argc, char** argv)
{
  std::string line;
  for (int i = 0; i < argc; ++i)
    line += (i ? " " : "") + std::string (argv[i]);
  return line;
}

/** \brief True when -h or --help is among the arguments. */
inline bool
helpRequested (int argc, char** argv)
{
  for (int i = 1; i < argc; ++i)
    if (std::strcmp (argv[i], "-h") == 0 || std::strcmp (argv[i], "--help") == 0)
      return true;
  return false;
}

/** \brief The report's command, machine and load lines. */
inline void
printRunContext (int argc, char** argv, const std::string& load_at_start, const std::string& load_at_end)
{
  std::printf ("- command: `%s`\n", commandLine (argc, argv).c_str ());
  std::printf ("- machine: CPU %s, nproc %d (%ld online), memory %s\n",
               readFirstValue ("/proc/cpuinfo", "model name").c_str (), affinityCpuCount (),
               sysconf (_SC_NPROCESSORS_ONLN), readFirstValue ("/proc/meminfo", "MemTotal").c_str ());
  std::printf ("- load average (1, 5, 15 min) at the start: %s, at the end: %s\n", load_at_start.c_str (),
               load_at_end.c_str ());
}

} // namespace pcl_ppss_bench
