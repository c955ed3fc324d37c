// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file fuzz_check.h
 * \brief The fuzz targets' promise check. FUZZ_CHECK (condition) aborts, when the condition fails,
 * with "NAME: check failed (NAME.cpp:LINE): condition", NAME the fuzz_target_name the target's file
 * defines before its first check (scripts/fuzz_decoder.sh finds a report by that line).
 */
#pragma once

#include <cstdio>
#include <cstdlib>

namespace pcl_ppss_fuzz {

/** \brief Reports the failed \a condition of \a target at \a line and aborts. */
[[noreturn]] inline void
checkFailed (const char* target, int line, const char* condition)
{
  std::fprintf (stderr, "%s: check failed (%s.cpp:%d): %s\n", target, target, line, condition);
  std::fflush (stderr);
  std::abort ();
}

} // namespace pcl_ppss_fuzz

#define FUZZ_CHECK(condition)                                                                                          \
  do                                                                                                                   \
  {                                                                                                                    \
    if (!(condition))                                                                                                  \
      ::pcl_ppss_fuzz::checkFailed (fuzz_target_name, __LINE__, #condition);                                           \
  } while (false)
