// The paper's simulation study (its Tables 4 and 5): six constant-rate scenarios on the simulated
// turntable + BNO055, every estimator in both initialisation modes, scored against the exact truth.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "estimators/metrics.hpp"
#include "rig/analysis/hard_iron.hpp"
#include "rig/analysis/run_estimators.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/simulated_run.hpp"

namespace imurig::analysis {

/// Where the estimators' reference field comes from.
enum class ReferenceField {
  kKnownEarthField,  // the simulated world's B0, as a user would give a known field
  kSensorAtRest,     // the field this sensor measures at rest, in world axes: what a bench gets
                     // when the magnetometer's z offset is not calibrated (docs/calibration.md)
  kByProfile,        // paper: known Earth field; realistic: sensor at rest
};

struct StudyConfig {
  sim::SimProfile profile = sim::SimProfile::kPaper;
  std::optional<double> mag_delay_ms;  // overrides the profile's magnetometer delay
  std::vector<std::pair<std::string, std::string>> sim_overrides;  // key=value of SimConfig
  std::vector<int> scenarios;                                      // 1…6; empty: all six
  std::vector<std::uint64_t> seeds{1};  // one simulated run per scenario and seed
  EstimatorRunConfig estimators;        // b0 is set by `reference`
  ReferenceField reference = ReferenceField::kByProfile;
  est::MetricsOptions metrics;
  unsigned threads = 0;  // 0: one per core. Results do not depend on it.
};

struct StudyRow {
  sim::Scenario scenario;
  std::uint64_t seed = 0;
  std::string estimator;
  est::InitMode init = est::InitMode::kPaper;
  est::RunMetrics metrics;
  est::Diagnostics diagnostics;
  HardIronEstimate hard_iron;
};

/// Everything one simulated case produced, handed to an observer (per-sample CSV output) while it
/// is alive. Called from worker threads, one case at a time per thread.
struct StudyCase {
  const sim::Scenario& scenario;
  std::uint64_t seed;
  const sim::SimulatedRun& run;
  const std::vector<est::TruthSample>& truth;
  const std::vector<EstimatorRun>& estimator_runs;
};
using StudyObserver = std::function<void(const StudyCase&)>;

/// The simulator configuration of `config` (profile plus overrides).
sim::SimConfig study_sim_config(const StudyConfig& config);

/// Truth in the metrics' form: one sample per gyro sample, motion flag from the table.
std::vector<est::TruthSample> metrics_truth(const sim::SimulatedRun& run);

/// Runs one scenario and seed: simulate, remove the hard iron on the motion phase (paper Fig. 4),
/// run every estimator, score. Rows in estimator-then-init order.
std::vector<StudyRow> run_study_case(const StudyConfig& config, const sim::Scenario& scenario,
                                     std::uint64_t seed, const StudyObserver& observer = {});

/// Every scenario × seed of `config`, in scenario-then-seed order, spread over threads.
std::vector<StudyRow> run_study(const StudyConfig& config, const StudyObserver& observer = {});

}  // namespace imurig::analysis
