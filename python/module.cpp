// The `imurig` Python module: the estimators, metrics, Allan analysis and results database of the
// rig controller on numpy arrays (docs/python.md). The functions call the same library code as the
// `rig` commands, so equal inputs give equal results, bit for bit.
#include "python/bindings.hpp"
#include "rig/common/version.hpp"

PYBIND11_MODULE(imurig, m) {
  m.doc() = "imurig: attitude estimators, metrics, Allan analysis and results of the IMU test rig";
  m.attr("__version__") = std::string(imurig::version());
  imurig::python::bind_estimators(m);
  imurig::python::bind_allan(m);
  imurig::python::bind_database(m);
}
