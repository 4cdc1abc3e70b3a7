// `rig estimate`: any estimator on a recording made elsewhere (CSV, sensor frame, SI units).
// Calibration as `rig analyze` does it (rig/analysis/pipeline.hpp, calibrate_recording): the rest
// at the start (or, without one, the first samples and the quietest still window's gyro bias), the
// reference field from it (B0 = [|B_h|, 0, B_v], magnetic-north NED) unless --b0 gives it, and the
// magnetometer hard iron by the x-y circle fit only when the motion is about one axis.
// --noise imu.yaml|noise.json sets the filter's noise parameters from an identified model
// (estimators/noise_model.hpp, filter_noise); --param still overrides single keys.
#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "estimators/initialisation.hpp"
#include "estimators/noise_model.hpp"
#include "estimators/plausibility.hpp"
#include "estimators/registry.hpp"
#include "estimators/replay.hpp"
#include "rig/analysis/estimate_recording.hpp"
#include "rig/analysis/hard_iron.hpp"
#include "rig/analysis/orientation_scores.hpp"
#include "rig/analysis/pipeline.hpp"
#include "rig/analysis/recording_quality.hpp"
#include "rig/analysis/run_estimators.hpp"
#include "rig/cli/commands.hpp"
#include "rig/cli/option_checks.hpp"
#include "rig/io/float_format.hpp"
#include "rig/io/noise_model_io.hpp"
#include "rig/io/recording_csv.hpp"
#include "rig/io/result_table.hpp"

namespace imurig::cli {
namespace {

struct EstimateOptions {
  std::string input;
  std::string estimator;
  std::vector<std::string> params;
  std::vector<double> b0;
  std::string output_frame = "ned";
  std::string output;
  std::string init = "aligned";
  double init_window_s = 60.0;
  std::string hard_iron = "auto";
  double motion_threshold_dps = 5.0;
  std::string format = "table";
  std::string noise;
  std::optional<double> gyro_range_dps;
  std::string gyro_timing = "interval";
  std::string truth;
};

// BROAD's scores of the estimates against a truth CSV (rig evaluate's defaults: moving samples,
// 1 ms tolerance, no heading offset), in the world frame the truth uses (NED).
analysis::OrientationScores estimate_truth_scores(
    const std::string& truth_path, const std::vector<est::EstimateSample>& estimates) {
  const analysis::AttitudeSeries truth = analysis::read_attitude_csv(truth_path);
  std::vector<analysis::TimedAttitude> series;
  series.reserve(estimates.size());
  for (const est::EstimateSample& e : estimates) series.push_back({ns_to_s(e.t_ns), e.q_wb, true});
  try {
    return analysis::score_orientation(series, truth.samples);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(truth_path + ": " + e.what());
  }
}

std::string vec_text(const Vec3& v) {
  return io::format_shortest(v.x()) + "," + io::format_shortest(v.y()) + "," +
         io::format_shortest(v.z());
}

// The filter parameters a noise model sets, as overrides: the ESKFs take the gyro white noise,
// the gyro bias walk and the accelerometer σ; the complementary filters the accelerometer σ
// (their q-method weight).
est::ParamOverrides noise_overrides(const est::NoiseModel& model, const std::string& estimator) {
  const est::FilterNoise f = est::filter_noise(model);
  est::ParamOverrides out;
  if (estimator == "eskf" || estimator == "eskf-adaptive" || estimator == "eskf-lever") {
    out.emplace_back("gyro_noise", vec_text(f.gyro_noise));
    out.emplace_back("gyro_bias_walk", vec_text(f.gyro_bias_walk));
  }
  out.emplace_back("acc_sigma", io::format_shortest(f.acc_sigma));
  return out;
}

// Runs `f`; an error that does not name `input` yet is rethrown as "<input>: <message>".
template <class F>
auto naming_input(const std::string& input, F f) -> decltype(f()) {
  try {
    return f();
  } catch (const std::exception& e) {
    const std::string what = e.what();
    if (what.rfind(input, 0) == 0) throw;
    throw std::runtime_error(input + ": " + what);
  }
}

void run_estimate(const EstimateOptions& o) {
  const io::OutputFormat format = io::parse_output_format(o.format);
  ImuRecording recording = io::read_recording_csv(o.input);
  if (recording.gyr.size() < 2) {
    throw std::runtime_error(o.input + ": needs at least two gyro samples, has " +
                             std::to_string(recording.gyr.size()));
  }
  if (recording.acc.empty()) {
    throw std::runtime_error(o.input +
                             ": has no accelerometer samples; every estimator needs them");
  }
  analysis::EstimateRequest request;
  request.estimator = o.estimator;
  request.init = analysis::parse_init_mode(o.init);
  if (!o.noise.empty()) {
    if (!est::is_estimator_name(o.estimator)) est::make_estimator(o.estimator);  // names the set
    request.overrides = noise_overrides(io::read_noise_model(o.noise), o.estimator);
  }
  const std::size_t noise_keys = request.overrides.size();
  for (const std::string& p : o.params) {
    const std::size_t eq = p.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw UsageError("--param '" + p + "': expected key=value");
    }
    request.overrides.emplace_back(p.substr(0, eq), p.substr(eq + 1));
  }
  request.gyro_range_dps = o.gyro_range_dps;
  if (!o.b0.empty()) request.b0_world_uT = Vec3(o.b0[0], o.b0[1], o.b0[2]);
  request.init_window_s = o.init_window_s;
  request.motion_threshold_dps = o.motion_threshold_dps;
  request.hard_iron = o.hard_iron == "auto";
  request.gyro_timing = o.gyro_timing == "interval" ? est::GyroTiming::kIntervalEndingAtSample
                                                    : est::GyroTiming::kHoldFromSample;
  // The calibration of `rig analyze` (rig/analysis/pipeline.hpp) and the run, shared with the
  // Python module (rig/analysis/estimate_recording.hpp). Its errors name the input file.
  const analysis::EstimateOutcome outcome =
      naming_input(o.input, [&] { return analysis::estimate_recording(recording, request); });
  const analysis::CalibrationResult& cal = outcome.calibration;
  const analysis::EstimatorRun& run = outcome.run;
  const est::EstimatorSetup& setup = outcome.setup;
  for (const std::string& w : analysis::recording_quality_warnings(cal.plausibility, cal.timing)) {
    std::cerr << "warning: " << o.input << ": " << w << "\n";
  }
  if (cal.starts_in_motion) {
    std::cerr << "note: " << o.input
              << ": no rest at the start; initialised from the first samples, gyro bias: "
              << (cal.gyro_bias.ok() ? "quietest still window" : cal.gyro_bias.message) << "\n";
  }
  const est::PlausibilityReport& plausibility = cal.plausibility;
  const analysis::HardIronEstimate& hard_iron = cal.hard_iron;
  const double window_s = cal.rest_window_s;
  io::write_estimates_csv(o.output, run.estimates,
                          o.output_frame == "enu" ? io::OutputFrame::kEnu : io::OutputFrame::kNed);

  io::ResultTable table({{"field"}, {"value"}});
  auto row = [&](const std::string& k, io::Cell v) { table.add_row({k, std::move(v)}); };
  row("input", o.input);
  row("estimator", o.estimator);
  row("init", o.init);
  row("gyro_samples", static_cast<std::int64_t>(recording.gyr.size()));
  row("acc_samples", static_cast<std::int64_t>(recording.acc.size()));
  row("mag_samples", static_cast<std::int64_t>(recording.mag.size()));
  row("rest_window_s", window_s);
  row("init_window_s", cal.init_window_s);
  row("gyro_bias_source", cal.starts_in_motion ? "quietest still window" : "rest window");
  row("b0_uT", vec_text(setup.b0_world_uT) + (o.b0.empty() ? " (from rest)" : " (given)"));
  row("hard_iron_uT",
      hard_iron.applied ? vec_text(hard_iron.offset_uT) : "not removed: " + hard_iron.reason);
  if (!o.noise.empty()) {
    std::string applied;
    for (std::size_t i = 0; i < noise_keys; ++i) {
      const auto& [key, value] = request.overrides[i];
      applied += (applied.empty() ? "" : "; ") + key + "=" + value;
    }
    row("noise_model", o.noise + ": " + applied + (o.params.empty() ? "" : " (then --param)"));
  }
  row("initial_bias_rad_s", vec_text(run.initial.gyro_bias_rad_s));
  row("rejected_gyr", static_cast<std::int64_t>(run.diagnostics.rejected_gyr));
  row("rejected_acc",
      static_cast<std::int64_t>(run.diagnostics.rejected_acc + plausibility.acc.count));
  row("rejected_mag",
      static_cast<std::int64_t>(run.diagnostics.rejected_mag + plausibility.mag.count));
  row("saturated_gyr", static_cast<std::int64_t>(run.diagnostics.saturated_gyr));
  row("implausible_samples", static_cast<std::int64_t>(plausibility.total()));
  row("gaps", static_cast<std::int64_t>(run.replay.gaps));
  row("flags", static_cast<std::int64_t>(run.diagnostics.sticky_flags));
  row("output",
      o.output + " (" + o.output_frame + ", " + std::to_string(run.estimates.size()) + " rows)");
  if (!o.truth.empty()) {
    const analysis::OrientationScores sc = estimate_truth_scores(o.truth, run.estimates);
    row("truth", o.truth);
    row("total_deg", sc.total_deg);
    row("heading_deg", sc.heading_deg);
    row("inclination_deg", sc.inclination_deg);
    row("scored_samples", static_cast<std::int64_t>(sc.scored));
    row("unmatched_samples", static_cast<std::int64_t>(sc.unmatched));
  }
  table.write(std::cout, format);
}

}  // namespace

void add_estimate_command(CLI::App& app) {
  auto options = std::make_shared<EstimateOptions>();
  CLI::App* cmd = app.add_subcommand("estimate", "Run one estimator on a recording (CSV)");
  cmd->add_option("--input", options->input, "Recording CSV: t_s,gx,gy,gz,ax,ay,az,mx,my,mz")
      ->required();
  cmd->add_option("--estimator", options->estimator, "dcf, pcf, eskf, eskf-adaptive, eskf-lever")
      ->required();
  cmd->add_option("--param", options->params, "Parameter override key=value (repeatable)");
  cmd->add_option("--b0", options->b0, "Reference field N,E,D in µT (default: from the rest phase)")
      ->check(finite_in(-1e4, 1e4))
      ->delimiter(',')
      ->expected(3);
  cmd->add_option("--output-frame", options->output_frame, "World frame of the output quaternions")
      ->check(CLI::IsMember({"ned", "enu"}))
      ->capture_default_str();
  cmd->add_option("--output", options->output, "Output CSV: t_s,qw,qx,qy,qz,bx,by,bz")->required();
  cmd->add_option("--init", options->init, "Initialisation mode")
      ->check(CLI::IsMember({"paper", "aligned"}))
      ->capture_default_str();
  cmd->add_option("--init-window", options->init_window_s, "Rest window for initialisation, s")
      ->check(finite_in(1e-3, 1e7))
      ->capture_default_str();
  cmd->add_option(
         "--gyro-range-dps", options->gyro_range_dps,
         "Gyro range, °/s: axes at or beyond it are clipped and flagged (default: unknown, "
         "nothing clipped). A --param gyro_range (rad/s) given as well wins")
      ->check(finite_in(1.0, 1e5));
  cmd->add_option("--gyro-timing", options->gyro_timing,
                  "A gyro sample is the rate over the interval ending at it (interval) or holds "
                  "from it to the next (hold)")
      ->check(CLI::IsMember({"interval", "hold"}))
      ->capture_default_str();
  cmd->add_option("--hard-iron", options->hard_iron,
                  "Remove the magnetometer hard iron (x-y circle, only for one-axis motion)")
      ->check(CLI::IsMember({"auto", "off"}))
      ->capture_default_str();
  cmd->add_option("--motion-threshold", options->motion_threshold_dps,
                  "Rotation rate that counts as motion, °/s")
      ->check(finite_in(0.0, 1e4))
      ->capture_default_str();
  cmd->add_option("--truth", options->truth,
                  "Truth CSV t_s,qw,qx,qy,qz[,moving] (NED): print BROAD's scores as rig evaluate");
  add_format_option(cmd, options->format, "Summary format");
  cmd->add_option("--noise", options->noise,
                  "Noise model (Kalibr imu.yaml or noise.json from `rig allan`) for the filter's "
                  "gyro_noise, gyro_bias_walk and acc_sigma; --param overrides it");
  cmd->callback([options] { run_estimate(*options); });
}

namespace {
const CommandRegistration kEstimateRegistration{20, add_estimate_command};
}  // namespace

}  // namespace imurig::cli
