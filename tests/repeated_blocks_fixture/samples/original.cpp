// SPDX-License-Identifier: BSD-3-Clause
// A block of 12 lines, written again in bench/copy.cpp: refused.
#include <vector>

double
weighted (const std::vector<double>& weights, const std::vector<double>& values)
{
  double total = 0.0;
  total += weights[0] * values[0];
  total += weights[1] * values[1];
  total += weights[2] * values[2];
  total += weights[3] * values[3];
  total += weights[4] * values[4];
  total += weights[5] * values[5];
  total += weights[6] * values[6];
  total += weights[7] * values[7];
  total += weights[8] * values[8];
  total += weights[9] * values[9];
  return total;
}

int
flagCount (const std::vector<bool>& flags)
{
  int count = 0;
  count += flags[0] ? 1 : 0;
  count += flags[1] ? 1 : 0;
  count += flags[2] ? 1 : 0;
  count += flags[3] ? 1 : 0;
  count += flags[4] ? 1 : 0;
  count += flags[5] ? 1 : 0;
  count += flags[6] ? 1 : 0;
  count += flags[7] ? 1 : 0;
  count += flags[8] ? 1 : 0;
  return count;
}
