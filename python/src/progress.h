// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file progress.h
 * \brief A Python progress callback as a pcl_ppss::ProgressCallback that may be called from any thread
 * while the GIL is released: it takes the GIL, calls fn(done, total), and cancels the work when the
 * callable returns False or raises (the exception is kept and raised again when the work returns).
 * The contract: None or True go on, False cancels; any other result (a string, a number, an object
 * whose __bool__ might raise) stops the work with TypeError naming progress, without being converted.
 */
#pragma once

#include <pcl_ppss/common/progress.h>

#include <pybind11/pybind11.h>

#include <memory>

namespace pcl_ppss {
namespace python {

namespace py = pybind11;

class PythonProgress
{
public:
  /** \brief \a callable: None, or fn(done, total) -> None, True or False; TypeError (naming
   * progress) for anything else that is not callable. */
  explicit PythonProgress (py::object callable);
  /** \brief The callback for the C++ side (empty when the callable is None). */
  ProgressCallback callback ();
  /** \brief Raises the callable's exception, if it raised one, or TypeError for a result outside the
   * contract (call with the GIL held). */
  void rethrow ();
  /** \brief Whether the callable asked to cancel (returned False). */
  bool cancelled () const;

private:
  struct State;
  std::shared_ptr<State> state_;
};

} // namespace python
} // namespace pcl_ppss
