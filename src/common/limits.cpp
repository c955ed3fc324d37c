// SPDX-License-Identifier: BSD-3-Clause
#include <pcl_ppss/common/limits.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

namespace pcl_ppss {

namespace {

std::string
formatted (const char* format, double a, double b = 0.0, double c = 0.0)
{
  char text[256];
  std::snprintf (text, sizeof text, format, a, b, c);
  return text;
}

} // namespace

std::string
levelsError (const std::string& name, long long levels, int min_levels, int max_levels)
{
  if (levels >= min_levels && levels <= max_levels)
    return "";
  return name + ": expected a level count in [" + std::to_string (min_levels) + ", " + std::to_string (max_levels) +
         "], got " + std::to_string (levels);
}

std::string
gainsError (const std::string& name, const std::vector<double>& gains)
{
  for (const double g : gains)
    if (!(std::abs (g) <= max_gain))
      return name + ": " + formatted ("%g", g) +
             formatted (" is beyond the limit %g (a gain that large moves points far off the surface and overflows "
                        "float arithmetic); give gains in [-%g, %g]",
                        max_gain, max_gain, max_gain);
  return "";
}

double
memoryBudgetBytes ()
{
  std::ifstream meminfo ("/proc/meminfo");
  std::string key;
  double kib = 0.0;
  while (meminfo >> key)
  {
    if (key == "MemAvailable:" && meminfo >> kib)
      return 0.5 * kib * 1024.0;
    meminfo.ignore (std::numeric_limits<std::streamsize>::max (), '\n');
  }
  return 4.0 * 1024.0 * 1024.0 * 1024.0;
}

double
densityScale (double default_rho, double rho)
{
  if (!(rho > 0.0) || !(default_rho > rho))
    return 1.0;
  return (default_rho / rho) * (default_rho / rho);
}

double
refineDensityScale (double spacing, double width, double rho)
{
  const double h0 = width > 0.0 ? width : 2.0 * spacing;
  return densityScale (h0 / 4.0, rho);
}

double
refinedPoints (double n, int levels, double density)
{
  return n + density * n * (std::pow (4.0, levels + 1) - 4.0) / 3.0;
}

double
encodedPoints (double n, int levels, double density)
{
  return n + density * n * std::pow (4.0, levels - 3) * 4.0 / 3.0;
}

std::string
memoryError (const MemoryCheckNames& names, int levels, const std::function<double (int)>& estimated_points,
             double bytes_per_point)
{
  const double budget = memoryBudgetBytes ();
  const double points = estimated_points (levels);
  if (points * bytes_per_point <= budget)
    return "";
  int fitting = levels;
  while (fitting > 0 && estimated_points (fitting) * bytes_per_point > budget)
    --fitting;
  std::string subject = names.levels + " " + std::to_string (levels);
  std::string remedy = "give " + names.levels + " " + std::to_string (fitting) + " or fewer";
  if (!names.rho.empty ())
  {
    subject += " with " + names.rho + formatted (" %g", names.rho_value);
    remedy += ", or a larger " + names.rho;
  }
  return subject +
         formatted (": about %.3g points, about %.3g GB of memory, more than the budget of %.3g GB (half the "
                    "available memory); ",
                    points, points * bytes_per_point / 1e9, budget / 1e9) +
         remedy;
}

} // namespace pcl_ppss
