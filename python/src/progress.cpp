// SPDX-License-Identifier: BSD-3-Clause
#include "progress.h"

#include <string>

namespace pcl_ppss {
namespace python {

struct PythonProgress::State
{
  py::object callable;
  std::unique_ptr<py::error_already_set> error; ///< guarded by the GIL
  std::string contract_error;                   ///< a result other than None, True or False
  bool cancelled = false;                       ///< guarded by the GIL
};

namespace {

/** None or True: go on; False: cancel (numpy's bool_ as Python's bool); anything else: the
 * contract's error, without calling the result's __bool__. */
bool
answerGoesOn (const py::object& answer, std::string& contract_error)
{
  if (answer.is_none ())
    return true;
  if (py::isinstance<py::bool_> (answer))
    return answer.ptr () == Py_True;
  const py::object numpy_bool = py::module_::import ("numpy").attr ("bool_");
  if (py::isinstance (answer, numpy_bool))
    return answer.attr ("__bool__") ().ptr () == Py_True;
  contract_error = "progress: the callback must return None or True (go on) or False (cancel), got an object of "
                   "type " +
                   py::str (answer.get_type ().attr ("__name__")).cast<std::string> ();
  return false;
}

} // namespace

PythonProgress::PythonProgress (py::object callable) : state_ (std::make_shared<State> ())
{
  if (!callable.is_none () && !PyCallable_Check (callable.ptr ()))
    throw py::type_error ("progress: expected None or a callable fn(done, total), got an object of type " +
                          py::str (callable.get_type ().attr ("__name__")).cast<std::string> ());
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
    if (state->error || state->cancelled || !state->contract_error.empty ())
      return false;
    try
    {
      const py::object answer = state->callable (done, total);
      const bool go_on = answerGoesOn (answer, state->contract_error);
      state->cancelled = !go_on && state->contract_error.empty ();
    }
    catch (py::error_already_set& e)
    {
      state->error = std::make_unique<py::error_already_set> (std::move (e));
    }
    return !state->error && !state->cancelled && state->contract_error.empty ();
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
  if (!state_->contract_error.empty ())
    throw py::type_error (state_->contract_error);
}

bool
PythonProgress::cancelled () const
{
  return state_->cancelled;
}

} // namespace python
} // namespace pcl_ppss
