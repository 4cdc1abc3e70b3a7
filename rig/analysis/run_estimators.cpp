#include "rig/analysis/run_estimators.hpp"

#include <stdexcept>

namespace imurig::analysis {

std::string_view to_string(est::InitMode mode) {
  return mode == est::InitMode::kPaper ? "paper" : "aligned";
}

est::InitMode parse_init_mode(std::string_view text) {
  if (text == "paper") return est::InitMode::kPaper;
  if (text == "aligned") return est::InitMode::kAligned;
  throw std::invalid_argument("init mode '" + std::string(text) + "' is not paper or aligned");
}

EstimatorRun run_estimator(const ImuRecording& recording, std::string_view name, est::InitMode init,
                           const est::EstimatorSetup& setup, double init_window_s,
                           const RunStart& start) {
  EstimatorRun run;
  run.estimator = std::string(name);
  run.init = init;
  run.initial = est::initial_state(recording, init, setup.b0_world_uT, init_window_s);
  if (start.gyro_bias_rad_s) run.initial.gyro_bias_rad_s = *start.gyro_bias_rad_s;
  const auto estimator = est::make_estimator(name, setup);
  estimator->reset(run.initial.q_wb, run.initial.gyro_bias_rad_s);
  run.estimates = est::replay(recording, *estimator, start.replay, &run.replay);
  run.diagnostics = run.replay.diagnostics;
  return run;
}

std::vector<EstimatorRun> run_estimators(const ImuRecording& recording,
                                         const EstimatorRunConfig& config) {
  std::vector<std::string> names = config.estimators;
  if (names.empty()) {
    for (std::string_view n : est::estimator_names()) names.emplace_back(n);
  }
  std::vector<est::InitMode> modes = config.init_modes;
  if (modes.empty()) modes = {est::InitMode::kPaper, est::InitMode::kAligned};
  std::vector<EstimatorRun> runs;
  runs.reserve(names.size() * modes.size());
  for (const std::string& name : names) {
    for (est::InitMode mode : modes) {
      runs.push_back(run_estimator(recording, name, mode, config.setup, config.init_window_s));
    }
  }
  return runs;
}

}  // namespace imurig::analysis
