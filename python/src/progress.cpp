// SPDX-License-Identifier: BSD-3-Clause
#include "progress.h"

namespace pcl_ppss {
namespace python {

struct PythonProgress::State
{
  py::object callable;
  std::unique_ptr<py::error_already_set> error; ///< guarded by the GIL
  bool cancelled = false;                       ///< guarded by the GIL
};

PythonProgress::PythonProgress (py::object callable) : state_ (std::make_shared<State> ())
{
  state_->callable = std::move (callable);
}

ProgressCallback
PythonProgress::callback ()
{
  if (state_->callable.is_none ())
    return {};
  auto state = state_;
  return [state] (std::size_t done, std::size_t total) {
    py::gil_scoped_acquire gil;
    if (state->error || state->cancelled)
      return false;
    try
    {
      const py::object answer = state->callable (done, total);
      state->cancelled = !answer.is_none () && !answer.cast<bool> ();
    }
    catch (py::error_already_set& e)
    {
      state->error = std::make_unique<py::error_already_set> (std::move (e));
    }
    catch (const py::cast_error&)
    {
      state->cancelled = true;
    }
    return !state->error && !state->cancelled;
  };
}

void
PythonProgress::rethrow ()
{
  if (state_->error)
  {
    auto error = std::move (state_->error);
    throw std::move (*error);
  }
}

bool
PythonProgress::cancelled () const
{
  return state_->cancelled;
}

} // namespace python
} // namespace pcl_ppss
