// The calibration step of the pipeline (pipeline.hpp): rest window, gyro bias, hard iron, b0,
// and their database records.
#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include "estimators/initialisation.hpp"
#include "estimators/plausibility.hpp"
#include "estimators/stillness.hpp"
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
  r.method = c.starts_in_motion ? "mean-quietest-still-window" : "mean-first-window";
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
  const bool ellipsoid = h.calibration.model == est::MagFitModel::kEllipsoid;
  r.method = ellipsoid                                           ? "ellipsoid-fit-recording"
             : h.calibration.model == est::MagFitModel::kEllipse ? "ellipse-fit-in-plane"
                                                                 : "circle-fit-in-plane";
  r.value = {{"offset_uT", vec_json(h.offset_uT)},
             {"radius_uT", number_or_null(h.radius_uT)},
             {"applied", h.applied}};
  if (!ellipsoid && h.plane_normal_s.norm() > 0.0) {
    // One axis of rotation: the plane's axis, the in-plane correction, and what it cannot see.
    r.value["plane_normal"] = vec_json(h.plane_normal_s);
    r.value["correction"] = {vec_json(h.correction.row(0).transpose()),
                             vec_json(h.correction.row(1).transpose()),
                             vec_json(h.correction.row(2).transpose())};
    r.value["unobserved"] =
        "the offset along plane_normal (the rotation axis): one axis of rotation does not "
        "determine it, so it stays in the samples";
  }
  r.quality = {{"reason", h.reason},
               {"fit_status", std::string(est::to_string(h.calibration.status))},
               {"points", h.points},
               {"rms_residual_uT", number_or_null(q.rms_residual_uT)},
               {"rms_ratio", number_or_null(q.rms_ratio)},
               {"arc_rad", number_or_null(q.arc_rad)},
               {"condition_number", number_or_null(q.condition_number)},
               {"plane_tilt_sigma_deg", number_or_null(h.plane_tilt_sigma_deg)},
               {"normal_to_gyro_axis_deg", number_or_null(h.normal_to_gyro_axis_deg)},
               {"normal_to_gravity_deg", number_or_null(h.normal_to_gravity_deg)},
               {"plane_warning", h.plane_warning},
               {"sphere_coverage", number_or_null(q.sphere_coverage)},
               {"thickness_ratio", number_or_null(q.thickness_ratio)},
               {"converged", q.converged}};
  if (h.calibration.model == est::MagFitModel::kEllipsoid && h.applied) {
    const Mat3& w = h.calibration.soft_iron;
    r.value["soft_iron"] = {vec_json(w.row(0).transpose()), vec_json(w.row(1).transpose()),
                            vec_json(w.row(2).transpose())};
  }
  r.status = !h.applied                ? db::CalibrationStatus::kRejected
             : h.plane_warning.empty() ? db::CalibrationStatus::kOk
                                       : db::CalibrationStatus::kWarning;
  r.program_version = options.program_version;
  return r;
}

// The span that holds the first two samples of every sensor (q_method_weights needs two):
// initialisation from the first samples of a recording without rest at its start.
double first_samples_window_s(const ImuRecording& imu) {
  double w = 0.0;
  for (const std::vector<TriadSample>* s : {&imu.gyr, &imu.acc, &imu.mag}) {
    if (s->size() >= 2) w = std::max(w, ns_to_s((*s)[1].t_ns - (*s)[0].t_ns));
  }
  return w + 1e-9;
}

// Gyro bias from the quietest still window of the whole recording (lowest gyro std among the
// stillness detector's still windows): never a fixed window that may contain motion.
est::BiasCalibration quietest_window_bias(const ImuRecording& imu) {
  const est::StillnessResult still = est::detect_stillness(imu);
  const est::StillnessWindow* best = nullptr;
  for (const est::StillnessWindow& w : still.windows) {
    if (w.still && (best == nullptr || w.gyro_std_rad_s < best->gyro_std_rad_s)) best = &w;
  }
  est::BiasCalibration b;
  if (best == nullptr) {
    b.status = est::BiasStatus::kNoRest;
    b.message = "no still window in the recording: gyro bias 0, left to the filters";
    return b;
  }
  ImuRecording window;
  for (const TriadSample& s : imu.gyr) {
    if (s.t_ns >= best->start_ns && s.t_ns <= best->end_ns) window.gyr.push_back(s);
  }
  est::BiasCalibrationOptions o;
  o.mode = est::BiasWindowMode::kFirst;
  o.first_window_s = ns_to_s(best->end_ns - best->start_ns) + 1e-9;
  o.check_first_window = false;
  o.min_samples = 2;
  return est::calibrate_bias(window, o);
}

// The rotation of the samples in [start, end]: its main axis (sensor axes, unit, any sign) and
// the fraction of the rotation energy Σ|ω|² about it, 1 for a turntable, about 1/3 for tumbling.
// The in-plane circle of the hard-iron fit assumes ~1.
struct RotationAxis {
  Vec3 axis_s = Vec3::UnitZ();
  double fraction = 0.0;
};
// The gyro bias is removed first: at 18 °/s a bias of 0.06 °/s across the axis would turn it
// by 0.2°.
RotationAxis main_rotation_axis(const ImuRecording& imu, std::int64_t start_ns, std::int64_t end_ns,
                                const Vec3& gyro_bias_rad_s) {
  Mat3 m = Mat3::Zero();
  for (const TriadSample& s : imu.gyr) {
    if (s.t_ns >= start_ns && s.t_ns <= end_ns && est::plausible_gyr(s.v)) {
      const Vec3 w = s.v - gyro_bias_rad_s;
      m += w * w.transpose();
    }
  }
  const double trace = m.trace();
  if (!(trace > 0.0)) return {};
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(m);
  return {eig.eigenvectors().col(2).normalized(), eig.eigenvalues()(2) / trace};
}

// The specific force at rest (the rest window at the start), or nullopt without one.
std::optional<Vec3> gravity_at_rest(const ImuRecording& imu, const CalibrationResult& c) {
  if (!(c.rest_window_s > 0.0) || imu.acc.empty() || imu.gyr.empty()) return std::nullopt;
  const std::int64_t end_ns = imu.gyr.front().t_ns + s_to_ns(c.rest_window_s);
  Vec3 sum = Vec3::Zero();
  std::size_t n = 0;
  for (const TriadSample& s : imu.acc) {
    if (s.t_ns > end_ns) break;
    sum += s.v;
    ++n;
  }
  if (n == 0) return std::nullopt;
  return sum / static_cast<double>(n);
}

void fit_hard_iron(ImuRecording& imu, const PipelineOptions& options, CalibrationResult& c) {
  const auto longest = std::max_element(
      c.motion.begin(), c.motion.end(),
      [](const auto& a, const auto& b) { return a.end_ns - a.start_ns < b.end_ns - b.start_ns; });
  if (longest == c.motion.end() ||
      ns_to_s(longest->end_ns - longest->start_ns) < options.min_hard_iron_motion_s) {
    c.hard_iron.reason = "no motion phase of at least " +
                         io::format_shortest(options.min_hard_iron_motion_s) +
                         " s for the circle fit";
    return;
  }
  const RotationAxis rotation =
      main_rotation_axis(imu, longest->start_ns, longest->end_ns, c.gyro_bias.gyro_bias_rad_s);
  const double fraction = rotation.fraction;
  if (fraction < options.min_one_axis_fraction) {
    // Not a turntable: the in-plane circle does not apply. An ellipsoid over the whole recording
    // does when the motion covered enough of the sphere; otherwise nothing is removed.
    c.hard_iron = estimate_hard_iron_ellipsoid(imu);
    if (!c.hard_iron.applied) {
      c.hard_iron.reason = "the motion is not about one axis (" +
                           io::format_shortest(std::round(fraction * 1000.0) / 10.0) +
                           " % of the rotation about its main axis, the in-plane circle needs " +
                           io::format_shortest(options.min_one_axis_fraction * 100.0) +
                           " %), and " + c.hard_iron.reason;
    }
    remove_hard_iron(imu, c.hard_iron);
    return;
  }
  c.hard_iron = estimate_hard_iron_in_plane(imu, longest->start_ns, longest->end_ns,
                                            rotation.axis_s, gravity_at_rest(imu, c));
  remove_hard_iron(imu, c.hard_iron);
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
  if (window_s >= options.min_rest_s) {
    c.rest_window_s = window_s;
    c.init_window_s = window_s;
    est::BiasCalibrationOptions bias_options;
    bias_options.mode = est::BiasWindowMode::kFirst;
    bias_options.first_window_s = window_s;
    c.gyro_bias = est::calibrate_bias(imu, bias_options);
  } else {
    c.starts_in_motion = true;
    c.init_window_s = first_samples_window_s(imu);
    c.gyro_bias = quietest_window_bias(imu);
  }

  c.hard_iron.reason = options.hard_iron ? "no magnetometer" : "not requested";
  if (options.hard_iron && imu.has_magnetometer()) fit_hard_iron(imu, options, c);
  if (options.b0_world_uT) {
    c.b0_world_uT = *options.b0_world_uT;
    c.b0_source = B0Source::kGiven;
  } else if (truth_b0) {
    c.b0_world_uT = *truth_b0;
    c.b0_source = B0Source::kTruth;
  } else if (imu.has_magnetometer()) {
    // After the hard iron is removed, as the estimators will see the field.
    c.b0_world_uT = est::reference_field_from_rest(imu, c.init_window_s);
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
