// The parts of the `imurig` Python module (python/module.cpp), one function per file.
#pragma once

#include <pybind11/pybind11.h>

namespace imurig::python {

void bind_estimators(pybind11::module_& m);
void bind_allan(pybind11::module_& m);
void bind_database(pybind11::module_& m);

}  // namespace imurig::python
