// Runs estimators on one (calibrated) recording in the requested initialisation modes: the step of
// the analysis pipeline that every command shares (simulate, estimate, later the campaign engine).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "estimators/diagnostics.hpp"
#include "estimators/initialisation.hpp"
#include "estimators/recording.hpp"
#include "estimators/registry.hpp"
#include "estimators/replay.hpp"

namespace imurig::analysis {

struct EstimatorRunConfig {
  std::vector<std::string> estimators;    // empty: every registered estimator
  std::vector<est::InitMode> init_modes;  // empty: paper and aligned
  est::EstimatorSetup setup;              // reference field and parameter overrides
  double init_window_s = 60.0;            // the paper's "first 60 s" at rest
};

struct EstimatorRun {
  std::string estimator;
  est::InitMode init = est::InitMode::kPaper;
  est::InitialState initial;
  std::vector<est::EstimateSample> estimates;  // one per gyro sample
  est::Diagnostics diagnostics;  // summed over re-initialisations, with the driver's rejections
  est::ReplayStatistics replay;  // implausible samples, gaps and re-initialisations
};

/// Every estimator × init mode of `config`, in registry order then paper before aligned.
std::vector<EstimatorRun> run_estimators(const ImuRecording& recording,
                                         const EstimatorRunConfig& config);

/// How run_estimator starts and replays, beyond the init window.
struct RunStart {
  /// The gyro bias to start from instead of the init window's mean (a calibrated bias, e.g. from
  /// the quietest still window when the recording starts in motion).
  std::optional<Vec3> gyro_bias_rad_s;
  est::ReplayOptions replay;
};

/// One estimator in one init mode.
EstimatorRun run_estimator(const ImuRecording& recording, std::string_view name, est::InitMode init,
                           const est::EstimatorSetup& setup, double init_window_s,
                           const RunStart& start = {});

std::string_view to_string(est::InitMode mode);
est::InitMode parse_init_mode(std::string_view text);

}  // namespace imurig::analysis
