// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file progress.h
 * \brief Progress reports of long tasks, and the one way a stage's own progress is mapped into the
 * whole's.
 *
 * Below every layer (mls/ -> refine/ -> codec/ -> PCL shells -> tools): it needs only the standard
 * library, so the cores, eval/ and the shells all report progress with the same callback type
 * without including each other.
 */
#pragma once

#include <algorithm>
#include <cstddef>
#include <functional>
#include <utility>

namespace pcl_ppss {

/** \brief Called between chunks of a long loop with (done, total). Return false to cancel. */
using ProgressCallback = std::function<bool (std::size_t done, std::size_t total)>;

/** \brief The units of a whole task's progress when its stages report through ProgressSpan by
 * default: (thousandths, 1000). */
constexpr std::size_t progress_thousandths = 1000;

/** \brief One stage of a task: the span [begin, end] of the \a total units of the whole task's
 * progress \a whole. The stage's own progress (a fraction, or its own (done, total)) is mapped
 * linearly into the span and reported to \a whole as (units, total). Without a callback every report
 * returns true (go on) and callback() is empty. */
class ProgressSpan
{
public:
  ProgressSpan (ProgressCallback whole, std::size_t begin, std::size_t end, std::size_t total = progress_thousandths)
    : whole_ (std::move (whole)), begin_ (begin), end_ (std::max (begin, end)), total_ (total)
  {}

  /** \brief Report \a fraction (clamped to [0, 1]) of the stage; false when the whole is cancelled. */
  bool fraction (double fraction) const
  {
    if (!whole_)
      return true;
    const double f = std::clamp (fraction, 0.0, 1.0);
    const auto done = begin_ + static_cast<std::size_t> (static_cast<double> (end_ - begin_) * f);
    return whole_ (std::min (done, total_), total_);
  }

  /** \brief Report the stage's own (done, total) (done <= total; total 0 reports the span's begin). */
  bool operator() (std::size_t done, std::size_t total) const
  {
    if (!whole_)
      return true;
    const std::size_t part = total > 0 ? begin_ + (end_ - begin_) * std::min (done, total) / total : begin_;
    return whole_ (std::min (part, total_), total_);
  }

  /** \brief The stage's progress as a callback for a sub-task (it copies the span), or empty when
   * the whole has none. */
  ProgressCallback callback () const
  {
    if (!whole_)
      return {};
    return [span = *this] (std::size_t done, std::size_t total) { return span (done, total); };
  }

private:
  ProgressCallback whole_;
  std::size_t begin_, end_, total_;
};

} // namespace pcl_ppss
