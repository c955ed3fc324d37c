// SPDX-License-Identifier: BSD-3-Clause
/**
 * \file stream_decoder.h
 * \brief The Python module's StreamDecoder: codec::IncrementalDecoder (progressive transmission), a
 * stream decoded as its bytes arrive.
 */
#pragma once

#include <pybind11/pybind11.h>

namespace pcl_ppss {
namespace python {

namespace py = pybind11;

/** \brief Defines pcl_ppss.StreamDecoder in \a m. */
void defineStreamDecoder (py::module_& m);

} // namespace python
} // namespace pcl_ppss
