// Conversions between the library's sample types and numpy arrays, shared by the bindings.
// Times cross the boundary as float seconds (t_s, as in `rig estimate`'s CSVs) and are turned
// into the library's int64 ns exactly as the CSV reader does (imurig::s_to_ns), so the same
// numbers give the same samples and so the same estimates, bit for bit.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "estimators/recording.hpp"
#include "estimators/replay.hpp"

namespace imurig::python {

namespace py = pybind11;

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// t_ns as float seconds: the double nearest the exact decimal value (a correctly rounded
/// division), which is what reading the CSVs' exact t_s text gives, so times compare equal.
inline double seconds_of(std::int64_t t_ns) {
  return static_cast<double>(t_ns) / 1e9;
}

/// One sensor stream from t_s (n) and values (n × 3). Throws ValueError naming `sensor` for a
/// shape mismatch.
std::vector<TriadSample> triads_from_arrays(const DoubleArray& t_s, const DoubleArray& values,
                                            const std::string& sensor);

/// A recording from the three streams; mag may be None (no magnetometer).
ImuRecording recording_from_arrays(const DoubleArray& gyr_t_s, const DoubleArray& gyr,
                                   const DoubleArray& acc_t_s, const DoubleArray& acc,
                                   const py::object& mag_t_s, const py::object& mag);

/// {"t_s": (n,), "gyr": (n, 3), ...} of a recording's three streams.
py::dict recording_to_dict(const ImuRecording& recording);

/// {"t_s": (n,), "t_ns": (n,), "q_wb": (n, 4) w,x,y,z, "gyro_bias": (n, 3), "flags": (n,)}.
py::dict estimates_to_dict(std::span<const est::EstimateSample> estimates);

/// The inverse of estimates_to_dict (t_s, q_wb; gyro_bias optional).
std::vector<est::EstimateSample> estimates_from_arrays(const DoubleArray& t_s,
                                                       const DoubleArray& q_wb);

/// A (rows × cols) float64 array (cols = 0: one dimension).
py::array_t<double> new_array(std::size_t rows, std::size_t cols = 0);

/// Python's json.loads of a JSON text (the database keeps options and diagnostics as JSON).
py::object json_value(const std::string& json_text);

}  // namespace imurig::python
