#include "rig/analysis/pipeline.hpp"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <exception>
#include <mutex>
#include <thread>

#include "estimators/noise_model.hpp"
#include "rig/analysis/analysis_util.hpp"
#include "rig/analysis/run_estimators.hpp"
#include "rig/io/noise_model_io.hpp"

namespace imurig::analysis {
namespace {

using Clock = std::chrono::steady_clock;

// Runs task(i) for i in [0, n) on `threads` workers (0: one per core). Each task writes only its
// own slot, so the results do not depend on the thread count or the schedule. The first
// exception is rethrown after every worker has stopped.
template <typename Task>
void parallel_for(std::size_t n, unsigned threads, const Task& task) {
  unsigned workers = threads != 0 ? threads : std::max(1u, std::thread::hardware_concurrency());
  workers = static_cast<unsigned>(std::min<std::size_t>(workers, std::max<std::size_t>(n, 1)));
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      try {
        task(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < workers; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

std::optional<double> parse_number(std::string_view text) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

nlohmann::json param_value_json(const std::string& text) {
  if (const auto v = parse_number(text)) return *v;
  if (text.find(',') != std::string::npos) {
    nlohmann::json array = nlohmann::json::array();
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = text.find(',', start);
      const auto v = parse_number(std::string_view(text).substr(
          start, comma == std::string::npos ? std::string::npos : comma - start));
      if (!v) return text;
      array.push_back(*v);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    return array;
  }
  return text;
}

std::vector<std::string> estimator_list(const PipelineOptions& options) {
  std::vector<std::string> names = options.estimators;
  if (names.empty()) {
    for (std::string_view n : est::estimator_names()) names.emplace_back(n);
  }
  return names;
}

std::vector<est::InitMode> init_list(const PipelineOptions& options) {
  return options.init_modes.empty()
             ? std::vector<est::InitMode>{est::InitMode::kPaper, est::InitMode::kAligned}
             : options.init_modes;
}

// Every metric compares samples at the same times: say where truth and recording part ways.
void check_truth(std::span<const est::TruthSample> truth, const ImuRecording& imu) {
  if (truth.size() != imu.gyr.size()) {
    throw PipelineError("the truth has " + std::to_string(truth.size()) +
                        " samples for a recording of " + std::to_string(imu.gyr.size()) +
                        " gyro samples; it needs one per gyro sample");
  }
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (truth[i].t_ns != imu.gyr[i].t_ns) {
      throw PipelineError("truth sample " + std::to_string(i) + " is at t_ns " +
                          std::to_string(truth[i].t_ns) + ", the gyro sample at " +
                          std::to_string(imu.gyr[i].t_ns));
    }
  }
}

nlohmann::json options_json(const PipelineOptions& options, const CalibrationResult& c) {
  nlohmann::json overrides = nlohmann::json::array();
  for (const auto& [key, value] : options.overrides) overrides.push_back({key, value});
  return {
      {"b0_source", std::string(to_string(c.b0_source))},
      {"b0_world_uT", vec_json(c.b0_world_uT)},
      {"init_window_s", options.init_window_s},
      {"rest_window_s", c.rest_window_s},
      {"motion_threshold_dps", options.motion_threshold_dps},
      {"min_motion_s", options.min_motion_s},
      {"rest_margin_s", options.rest_margin_s},
      {"hard_iron",
       {{"requested", options.hard_iron},
        {"applied", c.hard_iron.applied},
        {"offset_uT", vec_json(c.hard_iron.offset_uT)}}},
      {"metrics",
       {{"late_window_start_s", options.metrics.late_window_start_s},
        {"settling_threshold_deg", options.metrics.settling_threshold_deg},
        {"motion_rate_threshold_rad_s", options.metrics.motion_rate_threshold_rad_s}}},
      {"overrides", overrides},
  };
}

}  // namespace

nlohmann::json params_json(std::string_view estimator, const est::EstimatorSetup& setup) {
  nlohmann::json out = nlohmann::json::object();
  for (const est::ParamDescription& d : est::describe_params(estimator, setup)) {
    out[d.key] = param_value_json(d.value);
  }
  return out;
}

namespace {

// What analyse_recording and analyse_recording_against_attitude share: a calibrated copy of the
// recording and every estimator × init mode of `options` run on it, into `result.analyses` (all
// but the scores) and `runs` (the estimates, same order).
struct EstimatorPass {
  PipelineResult result;
  std::vector<EstimatorRun> runs;
};

// Bias start: the paper's pipeline starts a filter from the init window's mean bias and uses the
// calibrated (quietest-window) bias only when the recording starts in motion; `rig estimate`
// always starts from the calibrated bias (calibrated_bias_always).
EstimatorPass run_every_estimator(const ImuRecording& recording,
                                  const std::optional<Vec3>& truth_b0,
                                  const PipelineOptions& options, bool calibrated_bias_always) {
  const std::vector<std::string> names = estimator_list(options);
  const std::vector<est::InitMode> modes = init_list(options);
  {
    // Unknown names and parameters are refused before any work (make_estimator names them).
    est::EstimatorSetup probe;
    probe.overrides = options.overrides;
    for (const std::string& name : names) est::make_estimator(name, probe);
  }

  EstimatorPass pass;
  PipelineResult& result = pass.result;
  auto start = Clock::now();
  ImuRecording imu = recording;
  result.calibration = calibrate_recording(imu, truth_b0, options);
  result.options = options_json(options, result.calibration);
  est::EstimatorSetup setup;
  setup.b0_world_uT = result.calibration.b0_world_uT;
  setup.overrides = options.overrides;
  result.times.calibrate_s = seconds_since(start);

  start = Clock::now();
  result.analyses.resize(names.size() * modes.size());
  pass.runs.resize(result.analyses.size());
  RunStart run_start;
  if (calibrated_bias_always || result.calibration.starts_in_motion) {
    run_start.gyro_bias_rad_s = result.calibration.gyro_bias.gyro_bias_rad_s;
  }
  run_start.replay.gyro_timing = options.gyro_timing;
  parallel_for(pass.runs.size(), options.threads, [&](std::size_t i) {
    const std::string& name = names[i / modes.size()];
    EstimatorRun& run = pass.runs[i];
    run = run_estimator(imu, name, modes[i % modes.size()], setup, result.calibration.init_window_s,
                        run_start);
    EstimatorAnalysis& a = result.analyses[i];
    a.estimator = name;
    a.init = run.init;
    a.initial = run.initial;
    a.diagnostics = run.diagnostics;
    // Samples the screening removed never reached the estimator: counted with its rejections.
    a.diagnostics.rejected_acc += result.calibration.plausibility.acc.count;
    a.diagnostics.rejected_mag += result.calibration.plausibility.mag.count;
    if (result.calibration.plausibility.total() > 0) a.diagnostics.raise(est::kFlagImplausible);
    a.params = params_json(name, setup);
    a.params_fingerprint = est::params_fingerprint(name, setup);
  });
  result.times.estimators_s = seconds_since(start);
  return pass;
}

std::vector<TimedAttitude> attitude_series(std::span<const est::EstimateSample> estimates) {
  std::vector<TimedAttitude> out;
  out.reserve(estimates.size());
  for (const est::EstimateSample& e : estimates) out.push_back({ns_to_s(e.t_ns), e.q_wb, true});
  return out;
}

}  // namespace

PipelineResult analyse_recording(const module::DecodedRecording& decoded,
                                 std::span<const est::TruthSample> truth,
                                 const std::optional<Vec3>& truth_b0,
                                 const PipelineOptions& options) {
  check_truth(truth, decoded.imu);
  EstimatorPass pass = run_every_estimator(decoded.imu, truth_b0, options, false);
  PipelineResult& result = pass.result;
  const auto start = Clock::now();
  parallel_for(pass.runs.size(), options.threads, [&](std::size_t i) {
    EstimatorAnalysis& a = result.analyses[i];
    a.metrics = est::compute_run_metrics(truth, pass.runs[i].estimates, options.metrics);
    if (options.keep_estimates) a.estimates = std::move(pass.runs[i].estimates);
  });
  result.times.metrics_s = seconds_since(start);
  return std::move(pass.result);
}

PipelineResult analyse_recording_against_attitude(const module::DecodedRecording& decoded,
                                                  std::span<const est::TruthSample> truth,
                                                  const PipelineOptions& options,
                                                  const ScoreOptions& scoring) {
  std::vector<TimedAttitude> truth_series;
  truth_series.reserve(truth.size());
  for (const est::TruthSample& t : truth) {
    truth_series.push_back({ns_to_s(t.t_ns), t.q_wb, t.in_motion});
  }
  EstimatorPass pass = run_every_estimator(decoded.imu, std::nullopt, options, true);
  PipelineResult& result = pass.result;
  result.options["scoring"] = {{"metric", "BROAD"},
                               {"tolerance_s", scoring.tolerance_s},
                               {"moving_only", scoring.moving_only},
                               {"remove_heading_offset", scoring.remove_heading_offset}};
  result.options["gyro_timing"] =
      options.gyro_timing == est::GyroTiming::kIntervalEndingAtSample ? "interval" : "hold";
  const auto start = Clock::now();
  parallel_for(pass.runs.size(), options.threads, [&](std::size_t i) {
    EstimatorAnalysis& a = result.analyses[i];
    try {
      a.orientation =
          score_orientation(attitude_series(pass.runs[i].estimates), truth_series, scoring);
    } catch (const std::runtime_error& e) {
      throw PipelineError(std::string("attitude truth: ") + e.what());
    }
    if (options.keep_estimates) a.estimates = std::move(pass.runs[i].estimates);
  });
  result.times.metrics_s = seconds_since(start);
  return std::move(pass.result);
}

StaticResult analyse_static_recording(const module::DecodedRecording& decoded,
                                      const PipelineOptions& options) {
  StaticResult result;
  const auto start = Clock::now();
  AllanAnalysisOptions allan = options.allan;
  if (allan.threads == 0) allan.threads = options.threads;
  try {
    result.allan = analyse_static_record(decoded.imu, allan);
  } catch (const std::runtime_error& e) {
    throw PipelineError(std::string("Allan analysis: ") + e.what());
  }
  // The project's noise JSON (rig/io/noise_model_io.hpp) split per sensor: each row holds one
  // triad's terms with the format header, so it reads back with parse_noise_json after merging.
  const nlohmann::json full = nlohmann::json::parse(io::format_noise_json(result.allan.model));
  for (const TriadAnalysis& t : result.allan.triads) {
    const bool gyro = t.triad == est::ImuTriad::kGyro;
    const std::string key = gyro ? "gyro" : "acc";
    db::NewNoiseModel m;
    m.sensor = gyro ? "gyr" : "acc";
    m.method = "allan-overlapping";
    m.model = {{"format", full.at("format")},
               {"version", full.at("version")},
               {"update_rate_hz", full.at("update_rate_hz")},
               {"tau0_s", t.tau0_s},
               {"samples", t.samples},
               {key, full.at(key)}};
    m.program_version = options.program_version;
    result.noise_models.push_back(std::move(m));
  }
  result.times.calibrate_s = seconds_since(start);
  return result;
}

}  // namespace imurig::analysis
