#include "rig/analysis/study.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include "estimators/param_binder.hpp"

namespace imurig::analysis {

sim::SimConfig study_sim_config(const StudyConfig& config) {
  sim::SimConfig sim_config = sim::make_sim_config(config.profile);
  est::ParamBinder binder;
  sim::bind_params(sim_config, binder);
  for (const auto& [key, value] : config.sim_overrides) {
    try {
      binder.set(key, value);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--sim: ") + e.what());
    }
  }
  if (config.mag_delay_ms) {
    if (!(*config.mag_delay_ms >= 0.0)) {
      throw std::invalid_argument("--mag-delay-ms must be ≥ 0");
    }
    sim_config.imu.mag.delay_s = *config.mag_delay_ms * 1e-3;
  }
  sim_config.imu.validate();
  return sim_config;
}

std::vector<est::TruthSample> metrics_truth(const sim::SimulatedRun& run) {
  std::vector<est::TruthSample> truth;
  truth.reserve(run.truth.size());
  for (const sim::TruthSample& s : run.truth) {
    est::TruthSample t;
    t.t_ns = s.t_ns;
    t.q_wb = s.q_wb;
    t.gyro_bias_rad_s = s.gyro_bias_b;
    t.table_rate_rad_s = std::abs(s.table_rate_rad_s);
    t.in_motion = s.in_motion;
    truth.push_back(t);
  }
  return truth;
}

namespace {

Vec3 reference_field(const StudyConfig& config, const sim::SimConfig& sim_config,
                     const sim::SimulatedRun& run, const ImuRecording& recording) {
  ReferenceField mode = config.reference;
  if (mode == ReferenceField::kByProfile) {
    mode = config.profile == sim::SimProfile::kPaper ? ReferenceField::kKnownEarthField
                                                     : ReferenceField::kSensorAtRest;
  }
  if (mode == ReferenceField::kKnownEarthField || recording.mag.empty()) {
    return sim_config.world.b0_world_uT;
  }
  // Mean field over the rest window, turned into world axes with the (constant) true rest
  // attitude: the reference a bench user gets from the rest phase, in the truth's frame.
  const std::int64_t t0 = recording.mag.front().t_ns;
  const std::int64_t end =
      std::min(run.motion_start_ns, t0 + s_to_ns(config.estimators.init_window_s));
  Vec3 sum = Vec3::Zero();
  std::size_t n = 0;
  for (const TriadSample& s : recording.mag) {
    if (s.t_ns >= end) break;
    sum += s.v;
    ++n;
  }
  if (n == 0) return sim_config.world.b0_world_uT;
  return run.truth_at_module(t0).q_wb * (sum / static_cast<double>(n));
}

}  // namespace

std::vector<StudyRow> run_study_case(const StudyConfig& config, const sim::Scenario& scenario,
                                     std::uint64_t seed, const StudyObserver& observer) {
  const sim::SimConfig sim_config = study_sim_config(config);
  const sim::ScriptedProfile profile = sim::scenario_profile(scenario, sim_config);
  sim::SimulatedRun run = sim::simulate_run(sim_config, profile, seed);

  // The estimators see what a bench would give them: the decoded registers with the hard and
  // soft iron removed by the in-plane fit on the motion phase (the table axis is the known
  // rotation axis, gravity the world's), and the known simulated Earth field.
  ImuRecording recording = run.recording;
  const Vec3 table_axis_s = sim_config.world.q_table_sensor.conjugate() * Vec3::UnitZ();
  const HardIronEstimate hard_iron = estimate_hard_iron_in_plane(
      recording, run.motion_start_ns, run.motion_end_ns, table_axis_s, std::nullopt);
  remove_hard_iron(recording, hard_iron);

  EstimatorRunConfig estimator_config = config.estimators;
  estimator_config.setup.b0_world_uT = reference_field(config, sim_config, run, recording);
  const std::vector<EstimatorRun> runs = run_estimators(recording, estimator_config);

  const std::vector<est::TruthSample> truth = metrics_truth(run);
  std::vector<Vec3> true_acc_world;
  true_acc_world.reserve(run.truth.size());
  for (const sim::TruthSample& s : run.truth) true_acc_world.push_back(s.accel_w);

  std::vector<StudyRow> rows;
  rows.reserve(runs.size());
  for (const EstimatorRun& r : runs) {
    StudyRow row;
    row.scenario = scenario;
    row.seed = seed;
    row.estimator = r.estimator;
    row.init = r.init;
    row.metrics =
        est::compute_run_metrics(truth, r.estimates, recording.acc, true_acc_world, config.metrics);
    row.diagnostics = r.diagnostics;
    row.hard_iron = hard_iron;
    rows.push_back(std::move(row));
  }
  if (observer) observer(StudyCase{scenario, seed, run, truth, runs});
  return rows;
}

std::vector<StudyRow> run_study(const StudyConfig& config, const StudyObserver& observer) {
  struct Case {
    sim::Scenario scenario;
    std::uint64_t seed;
  };
  std::vector<Case> cases;
  for (const sim::Scenario& s : sim::paper_scenarios()) {
    if (!config.scenarios.empty() && std::find(config.scenarios.begin(), config.scenarios.end(),
                                               s.id) == config.scenarios.end()) {
      continue;
    }
    for (std::uint64_t seed : config.seeds) cases.push_back({s, seed});
  }
  for (int id : config.scenarios) {
    if (id < 1 || id > static_cast<int>(sim::paper_scenarios().size())) {
      throw std::invalid_argument("--scenario " + std::to_string(id) + " is not one of 1…6");
    }
  }
  study_sim_config(config);  // validates overrides before any thread starts

  std::vector<std::vector<StudyRow>> results(cases.size());
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&] {
    for (std::size_t i = next++; i < cases.size(); i = next++) {
      try {
        results[i] = run_study_case(config, cases[i].scenario, cases[i].seed, observer);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
      }
    }
  };
  unsigned threads = config.threads != 0 ? config.threads : std::thread::hardware_concurrency();
  threads = std::clamp<unsigned>(threads, 1,
                                 static_cast<unsigned>(std::max<std::size_t>(1, cases.size())));
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);

  std::vector<StudyRow> rows;
  for (auto& r : results) {
    for (auto& row : r) rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace imurig::analysis
