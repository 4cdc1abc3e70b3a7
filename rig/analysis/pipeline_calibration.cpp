// The calibration step of the pipeline (pipeline.hpp): rest window, gyro bias, hard iron, b0,
// and their database records.
#include <algorithm>
#include <cmath>
#include <string>

#include "estimators/initialisation.hpp"
#include "rig/analysis/analysis_util.hpp"
#include "rig/analysis/pipeline.hpp"
#include "rig/analysis/recording_quality.hpp"
#include "rig/io/float_format.hpp"

namespace imurig::analysis {
namespace {

// NaN has no JSON form; null says "not computed" (nlohmann would write null anyway, this keeps
// the intent visible and the value comparable).
nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

db::NewCalibration gyro_bias_record(const CalibrationResult& c, const PipelineOptions& options) {
  const est::BiasCalibration& b = c.gyro_bias;
  db::NewCalibration r;
  r.kind = "gyro_bias";
  r.method = "mean-first-window";
  r.value = {{"bias_rad_s", vec_json(b.gyro_bias_rad_s)}};
  r.quality = {{"status", std::string(est::to_string(b.status))},
               {"message", b.message},
               {"window_s", c.rest_window_s},
               {"samples", b.gyr_samples},
               {"sigma_rad_s", vec_json(b.gyro_bias_sigma_rad_s)},
               {"std_rad_s", vec_json(b.gyro_std_rad_s)}};
  r.status = b.ok() ? db::CalibrationStatus::kOk : db::CalibrationStatus::kRejected;
  r.program_version = options.program_version;
  return r;
}

db::NewCalibration hard_iron_record(const CalibrationResult& c, const PipelineOptions& options) {
  const HardIronEstimate& h = c.hard_iron;
  const est::MagQuality& q = h.calibration.quality;
  db::NewCalibration r;
  r.kind = "mag_hard_iron";
  r.method = "circle-fit-motion-phase";
  r.value = {{"offset_uT", vec_json(h.offset_uT)},
             {"radius_uT", number_or_null(h.radius_uT)},
             {"applied", h.applied}};
  r.quality = {{"reason", h.reason},
               {"fit_status", std::string(est::to_string(h.calibration.status))},
               {"points", h.points},
               {"rms_residual_uT", number_or_null(q.rms_residual_uT)},
               {"rms_ratio", number_or_null(q.rms_ratio)},
               {"arc_rad", number_or_null(q.arc_rad)},
               {"condition_number", number_or_null(q.condition_number)},
               {"converged", q.converged}};
  r.status = h.applied ? db::CalibrationStatus::kOk : db::CalibrationStatus::kRejected;
  r.program_version = options.program_version;
  return r;
}

}  // namespace

std::string_view to_string(B0Source source) {
  switch (source) {
    case B0Source::kGiven:
      return "given";
    case B0Source::kTruth:
      return "truth";
    case B0Source::kRest:
      return "rest";
    case B0Source::kNone:
      break;
  }
  return "none";
}

CalibrationResult calibrate_recording(ImuRecording& imu, const std::optional<Vec3>& truth_b0,
                                      const PipelineOptions& options) {
  if (imu.gyr.size() < 2) {
    throw PipelineError("the recording has " + std::to_string(imu.gyr.size()) +
                        " gyro samples; the pipeline needs at least two");
  }
  if (imu.acc.empty()) {
    throw PipelineError("the recording has no accelerometer samples; every estimator needs them");
  }
  if (!(options.init_window_s > 0.0) || !(options.motion_threshold_dps > 0.0)) {
    throw std::invalid_argument("pipeline: init_window_s and motion_threshold_dps must be > 0");
  }
  CalibrationResult c;
  c.plausibility = est::screen_recording(imu);
  if (imu.acc.empty()) {
    throw PipelineError("none of the recording's accelerometer samples is plausible");
  }
  c.timing = est::check_sample_timing(imu);
  if (c.timing.rate_too_low()) {
    throw PipelineError(low_rate_message(c.timing));
  }
  const std::int64_t t0 = imu.gyr.front().t_ns;
  const double span_s = ns_to_s(imu.gyr.back().t_ns - t0);

  // Rest window: the first init_window_s seconds, ended at the first motion. The motion
  // detector estimates its own rest bias (a first pass with bias 0, valid since the BNO055's bias
  // is far below the threshold): a mean over a window that already contains motion would not do.
  double window_s = std::min(options.init_window_s, span_s);
  c.motion =
      est::detect_motion(imu, options.motion_threshold_dps * kDegToRad, options.min_motion_s);
  // The margin keeps the detector's smoothing (and the stillness check's) off the first ramp.
  if (!c.motion.empty()) {
    window_s = std::min(window_s, ns_to_s(c.motion.front().start_ns - t0) - options.rest_margin_s);
  }
  if (window_s < options.min_rest_s) {
    throw PipelineError("the recording starts in motion (rest of " + io::format_shortest(window_s) +
                        " s before the first motion); initialisation needs at least " +
                        io::format_shortest(options.min_rest_s) + " s at rest");
  }
  c.rest_window_s = window_s;

  est::BiasCalibrationOptions bias_options;
  bias_options.mode = est::BiasWindowMode::kFirst;
  bias_options.first_window_s = window_s;
  c.gyro_bias = est::calibrate_bias(imu, bias_options);

  c.hard_iron.reason = options.hard_iron ? "no magnetometer" : "not requested";
  if (options.hard_iron && imu.has_magnetometer()) {
    const auto longest = std::max_element(
        c.motion.begin(), c.motion.end(),
        [](const auto& a, const auto& b) { return a.end_ns - a.start_ns < b.end_ns - b.start_ns; });
    if (longest != c.motion.end() &&
        ns_to_s(longest->end_ns - longest->start_ns) >= options.min_hard_iron_motion_s) {
      c.hard_iron = estimate_hard_iron_xy(imu, longest->start_ns, longest->end_ns);
      remove_hard_iron(imu, c.hard_iron);
    } else {
      c.hard_iron.reason = "no motion phase of at least " +
                           io::format_shortest(options.min_hard_iron_motion_s) +
                           " s for the circle fit";
    }
  }

  if (options.b0_world_uT) {
    c.b0_world_uT = *options.b0_world_uT;
    c.b0_source = B0Source::kGiven;
  } else if (truth_b0) {
    c.b0_world_uT = *truth_b0;
    c.b0_source = B0Source::kTruth;
  } else if (imu.has_magnetometer()) {
    // After the hard iron is removed, as the estimators will see the field.
    c.b0_world_uT = est::reference_field_from_rest(imu, window_s);
    c.b0_source = B0Source::kRest;
  } else {
    c.b0_world_uT = est::EstimatorSetup{}.b0_world_uT;
    c.b0_source = B0Source::kNone;
  }

  c.records.push_back(gyro_bias_record(c, options));
  if (imu.has_magnetometer()) c.records.push_back(hard_iron_record(c, options));
  return c;
}

std::optional<Vec3> truth_reference_field(const nlohmann::json& truth_summary) {
  if (!truth_summary.is_object() || !truth_summary.contains("b0_world_uT")) return std::nullopt;
  const nlohmann::json& b = truth_summary.at("b0_world_uT");
  if (!b.is_array() || b.size() != 3 || !b[0].is_number() || !b[1].is_number() ||
      !b[2].is_number()) {
    throw PipelineError("truth summary: b0_world_uT must be an array of three numbers, is " +
                        b.dump());
  }
  const Vec3 v(b[0].get<double>(), b[1].get<double>(), b[2].get<double>());
  if (!v.allFinite() || v.norm() == 0.0) {
    throw PipelineError("truth summary: b0_world_uT " + b.dump() + " is not a usable field");
  }
  return v;
}

}  // namespace imurig::analysis
