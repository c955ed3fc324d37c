// SPDX-License-Identifier: BSD-3-Clause
// Progress on stderr (tool_common.h): the plain printer, and the one whose thread never lets a long job
// go quiet.
#include "tool_common.h"

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <thread>
#include <unistd.h>

namespace pcl_ppss {
namespace tools {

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
} // namespace tools
} // namespace pcl_ppss
