// imurig.estimator_names, imurig.describe_params, imurig.run_estimator and imurig.error_angles.
#include <pybind11/stl.h>

#include "estimators/metrics.hpp"
#include "estimators/registry.hpp"
#include "python/bindings.hpp"
#include "python/numpy_arrays.hpp"
#include "rig/analysis/estimate_recording.hpp"
#include "rig/analysis/run_estimators.hpp"

namespace imurig::python {

namespace {

est::EstimatorSetup setup_from(const std::map<std::string, std::string>& params,
                               const py::object& b0_world_uT) {
  est::EstimatorSetup setup;
  if (!b0_world_uT.is_none()) {
    const auto b0 = b0_world_uT.cast<std::vector<double>>();
    if (b0.size() != 3) throw py::value_error("b0_world_uT: expected three values N, E, D in µT");
    setup.b0_world_uT = Vec3(b0[0], b0[1], b0[2]);
  }
  for (const auto& [key, value] : params) setup.overrides.emplace_back(key, value);
  return setup;
}

py::dict run_estimator_arrays(const std::string& estimator, const DoubleArray& gyr_t_s,
                              const DoubleArray& gyr, const DoubleArray& acc_t_s,
                              const DoubleArray& acc, const py::object& mag_t_s,
                              const py::object& mag, const std::string& init, double init_window_s,
                              const std::map<std::string, std::string>& params,
                              const py::object& b0_world_uT) {
  const ImuRecording recording = recording_from_arrays(gyr_t_s, gyr, acc_t_s, acc, mag_t_s, mag);
  const analysis::EstimatorRun run =
      analysis::run_estimator(recording, estimator, analysis::parse_init_mode(init),
                              setup_from(params, b0_world_uT), init_window_s);
  py::dict out = estimates_to_dict(run.estimates);
  out["initial_gyro_bias"] =
      std::vector<double>{run.initial.gyro_bias_rad_s.x(), run.initial.gyro_bias_rad_s.y(),
                          run.initial.gyro_bias_rad_s.z()};
  out["gaps"] = run.replay.gaps;
  out["saturated_gyr"] = run.diagnostics.saturated_gyr;
  return out;
}

std::vector<double> components(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

// `rig estimate` on arrays: the same calibration and run (rig/analysis/estimate_recording.hpp).
py::dict estimate_arrays(const std::string& estimator, const DoubleArray& gyr_t_s,
                         const DoubleArray& gyr, const DoubleArray& acc_t_s, const DoubleArray& acc,
                         const py::object& mag_t_s, const py::object& mag, const std::string& init,
                         const py::dict& params, const py::object& gyro_range_dps,
                         const py::object& b0_world_uT, double init_window_s,
                         double motion_threshold_dps, bool hard_iron,
                         const std::string& gyro_timing) {
  ImuRecording recording = recording_from_arrays(gyr_t_s, gyr, acc_t_s, acc, mag_t_s, mag);
  analysis::EstimateRequest request;
  request.estimator = estimator;
  request.init = analysis::parse_init_mode(init);
  for (const auto& [key, value] : params) {  // in the dict's order, as --param in the CLI's
    request.overrides.emplace_back(py::str(key), py::str(value));
  }
  if (!gyro_range_dps.is_none()) request.gyro_range_dps = gyro_range_dps.cast<double>();
  if (!b0_world_uT.is_none()) {
    const auto b0 = b0_world_uT.cast<std::vector<double>>();
    if (b0.size() != 3) throw py::value_error("b0_world_uT: expected three values N, E, D in µT");
    request.b0_world_uT = Vec3(b0[0], b0[1], b0[2]);
  }
  request.init_window_s = init_window_s;
  request.motion_threshold_dps = motion_threshold_dps;
  request.hard_iron = hard_iron;
  if (gyro_timing != "interval" && gyro_timing != "hold") {
    throw py::value_error("gyro_timing '" + gyro_timing + "': expected 'interval' or 'hold'");
  }
  request.gyro_timing = gyro_timing == "interval" ? est::GyroTiming::kIntervalEndingAtSample
                                                  : est::GyroTiming::kHoldFromSample;
  const analysis::EstimateOutcome outcome = analysis::estimate_recording(recording, request);
  py::dict out = estimates_to_dict(outcome.run.estimates);
  const analysis::CalibrationResult& cal = outcome.calibration;
  py::dict calibration;
  calibration["b0_world_uT"] = components(outcome.setup.b0_world_uT);
  calibration["initial_gyro_bias_rad_s"] = components(outcome.run.initial.gyro_bias_rad_s);
  calibration["starts_in_motion"] = cal.starts_in_motion;
  calibration["rest_window_s"] = cal.rest_window_s;
  calibration["init_window_s"] = cal.init_window_s;
  calibration["hard_iron_uT"] =
      cal.hard_iron.applied ? py::cast(components(cal.hard_iron.offset_uT)) : py::none();
  calibration["hard_iron_reason"] = cal.hard_iron.reason;
  out["calibration"] = calibration;
  out["saturated_gyr"] = outcome.run.diagnostics.saturated_gyr;
  out["gaps"] = outcome.run.replay.gaps;
  return out;
}

py::dict error_angles(const DoubleArray& q_true, const DoubleArray& q_est) {
  if (q_true.ndim() != 2 || q_true.shape(1) != 4 || q_est.ndim() != 2 || q_est.shape(1) != 4 ||
      q_true.shape(0) != q_est.shape(0)) {
    throw py::value_error("q_true and q_est: expected two arrays of shape (n, 4) (w, x, y, z)");
  }
  const auto n = static_cast<std::size_t>(q_true.shape(0));
  const auto a = q_true.unchecked<2>();
  const auto b = q_est.unchecked<2>();
  py::array_t<double> total = new_array(n);
  py::array_t<double> heading = new_array(n);
  py::array_t<double> inclination = new_array(n);
  auto tw = total.mutable_unchecked<1>();
  auto hw = heading.mutable_unchecked<1>();
  auto iw = inclination.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < q_true.shape(0); ++i) {
    const est::AttitudeErrorAngles e = est::attitude_error_angles(
        Quat(a(i, 0), a(i, 1), a(i, 2), a(i, 3)), Quat(b(i, 0), b(i, 1), b(i, 2), b(i, 3)));
    tw(i) = e.total_rad * kRadToDeg;
    hw(i) = e.heading_rad * kRadToDeg;
    iw(i) = e.inclination_rad * kRadToDeg;
  }
  py::dict out;
  out["total_deg"] = total;
  out["heading_deg"] = heading;
  out["inclination_deg"] = inclination;
  return out;
}

}  // namespace

void bind_estimators(py::module_& m) {
  m.def(
      "estimator_names",
      [] {
        std::vector<std::string> names;
        for (std::string_view n : est::estimator_names()) names.emplace_back(n);
        return names;
      },
      "The estimators, in the order results are printed.");
  m.def(
      "describe_params",
      [](const std::string& estimator, const std::map<std::string, std::string>& params) {
        py::dict out;
        est::EstimatorSetup setup = setup_from(params, py::none());
        for (const est::ParamDescription& p : est::describe_params(estimator, setup)) {
          out[p.key.c_str()] = py::make_tuple(p.value, p.doc);
        }
        return out;
      },
      py::arg("estimator"), py::arg("params") = std::map<std::string, std::string>{},
      "Every parameter of the estimator: {key: (value in effect, description)}.");
  m.def("run_estimator", &run_estimator_arrays, py::arg("estimator"), py::arg("gyr_t_s"),
        py::arg("gyr"), py::arg("acc_t_s"), py::arg("acc"), py::arg("mag_t_s") = py::none(),
        py::arg("mag") = py::none(), py::arg("init") = "aligned", py::arg("init_window_s") = 60.0,
        py::arg("params") = std::map<std::string, std::string>{},
        py::arg("b0_world_uT") = py::none(),
        "Runs one estimator on a calibrated recording (each sensor on its own clock: times in s, "
        "gyro rad/s, accelerometer m/s², magnetometer µT, sensor frame), initialised over the "
        "first init_window_s seconds. No calibration step: see estimate() for rig estimate's.");
  m.def("estimate", &estimate_arrays, py::arg("estimator"), py::arg("gyr_t_s"), py::arg("gyr"),
        py::arg("acc_t_s"), py::arg("acc"), py::arg("mag_t_s") = py::none(),
        py::arg("mag") = py::none(), py::arg("init") = "aligned", py::arg("params") = py::dict(),
        py::arg("gyro_range_dps") = py::none(), py::arg("b0_world_uT") = py::none(),
        py::arg("init_window_s") = 60.0, py::arg("motion_threshold_dps") = 5.0,
        py::arg("hard_iron") = true, py::arg("gyro_timing") = "interval",
        "What `rig estimate` does, on arrays: the calibration of `rig analyze` (rest or quietest "
        "still window, gyro bias, hard iron for one-axis motion, b0), then the estimator. Returns "
        "the estimates (t_s, t_ns, q_wb, gyro_bias, flags) and the calibration it applied; equal "
        "to `rig estimate --output`'s, bit for bit.");
  m.def("error_angles", &error_angles, py::arg("q_true"), py::arg("q_est"),
        "Per-sample total, heading and inclination error (degrees) of q_est against q_true "
        "(both body → world, w, x, y, z).");
}

}  // namespace imurig::python
