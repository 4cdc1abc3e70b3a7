// imurig.allan_deviation (one series) and imurig.allan_analysis (`rig allan` on a static record).
#include <pybind11/stl.h>

#include "estimators/allan_deviation.hpp"
#include "estimators/allan_identification.hpp"
#include "python/bindings.hpp"
#include "python/numpy_arrays.hpp"
#include "rig/analysis/allan_report.hpp"

namespace imurig::python {

namespace {

est::AllanCurve curve_of(const DoubleArray& rate, double tau0_s, bool overlapping,
                         int points_per_decade, bool octave, double confidence) {
  if (rate.ndim() != 1) throw py::value_error("rate: expected a 1-D array");
  est::AllanOptions options;
  options.points_per_decade = points_per_decade;
  options.octave = octave;
  options.confidence = confidence;
  const std::span<const double> values(rate.data(), static_cast<std::size_t>(rate.shape(0)));
  return overlapping ? est::overlapping_allan(values, tau0_s, options)
                     : est::nonoverlapping_allan(values, tau0_s, options);
}

py::dict curve_to_dict(const est::AllanCurve& curve) {
  const std::size_t n = curve.points.size();
  py::array_t<std::int64_t> m(static_cast<py::ssize_t>(n));
  py::array_t<double> tau = new_array(n), adev = new_array(n), lower = new_array(n),
                      upper = new_array(n), edf = new_array(n);
  for (std::size_t i = 0; i < n; ++i) {
    const est::AllanPoint& p = curve.points[i];
    const auto k = static_cast<py::ssize_t>(i);
    m.mutable_at(k) = p.m;
    tau.mutable_at(k) = p.tau_s;
    adev.mutable_at(k) = p.adev;
    lower.mutable_at(k) = p.adev_lower;
    upper.mutable_at(k) = p.adev_upper;
    edf.mutable_at(k) = p.edf;
  }
  py::dict out;
  out["m"] = m;
  out["tau_s"] = tau;
  out["adev"] = adev;
  out["adev_lower"] = lower;
  out["adev_upper"] = upper;
  out["edf"] = edf;
  return out;
}

py::dict terms_to_dict(const est::NoiseIdentification& id) {
  py::dict out;
  for (const est::TermEstimate& t : id.terms) {
    py::dict term;
    term["status"] = std::string(est::to_string(t.status));
    term["value"] = t.value;
    term["lower"] = t.lower;
    term["upper"] = t.upper;
    term["tau_window_s"] = py::make_tuple(t.window.lower_s, t.window.upper_s);
    out[std::string(est::to_string(t.term)).c_str()] = term;
  }
  out["residual"] = id.residual;
  return out;
}

py::dict analysis_to_dict(const analysis::AllanAnalysis& analysis) {
  py::dict out;
  for (const analysis::TriadAnalysis& t : analysis.triads) {
    py::dict sensor;
    sensor["tau0_s"] = t.tau0_s;
    sensor["samples"] = t.samples;
    const char* axes[] = {"x", "y", "z"};
    for (std::size_t a = 0; a < 3; ++a) {
      py::dict axis;
      axis["curve"] = curve_to_dict(t.curves[a]);
      axis["terms"] = terms_to_dict(t.terms[a]);
      sensor[axes[a]] = axis;
    }
    out[t.triad == est::ImuTriad::kGyro ? "gyro" : "accelerometer"] = sensor;
  }
  return out;
}

}  // namespace

void bind_allan(py::module_& m) {
  m.def(
      "allan_deviation",
      [](const DoubleArray& rate, double tau0_s, bool overlapping, int points_per_decade,
         bool octave, double confidence) {
        return curve_to_dict(
            curve_of(rate, tau0_s, overlapping, points_per_decade, octave, confidence));
      },
      py::arg("rate"), py::arg("tau0_s"), py::arg("overlapping") = true,
      py::arg("points_per_decade") = 10, py::arg("octave") = false, py::arg("confidence") = 0.95,
      "Allan deviation of a uniformly sampled series (IEEE 952 Annex C): {m, tau_s, adev, "
      "adev_lower, adev_upper, edf} arrays, the interval at `confidence`.");
  m.def(
      "allan_analysis",
      [](const DoubleArray& gyr_t_s, const DoubleArray& gyr, const DoubleArray& acc_t_s,
         const DoubleArray& acc, int points_per_decade, bool octave, unsigned threads) {
        const ImuRecording recording =
            recording_from_arrays(gyr_t_s, gyr, acc_t_s, acc, py::none(), py::none());
        analysis::AllanAnalysisOptions options;
        options.allan.points_per_decade = points_per_decade;
        options.allan.octave = octave;
        options.threads = threads;
        return analysis_to_dict(analysis::analyse_static_record(recording, options));
      },
      py::arg("gyr_t_s"), py::arg("gyr"), py::arg("acc_t_s"), py::arg("acc"),
      py::arg("points_per_decade") = 10, py::arg("octave") = false, py::arg("threads") = 0,
      "The Allan analysis of a static record, as `rig allan` makes it: per sensor ('gyro', "
      "'accelerometer') tau0_s and per axis ('x', 'y', 'z') the curve and the five noise terms "
      "{term: {status, value, lower, upper, tau_window_s}}.");
}

}  // namespace imurig::python
