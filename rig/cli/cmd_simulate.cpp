// `rig simulate`: the paper's simulation study (Tables 4 and 5) on the simulated turntable and
// BNO055, every estimator in both initialisation modes; `rig simulate static` writes a simulated
// static record for the Allan analysis (`rig allan`). `--noise model.json|imu.yaml` replaces the
// simulated sensor noise by an identified model (rig/sim/noise_model_sim.hpp).
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "estimators/param_binder.hpp"
#include "estimators/registry.hpp"
#include "rig/analysis/study.hpp"
#include "rig/cli/commands.hpp"
#include "rig/cli/option_checks.hpp"
#include "rig/cli/samples_csv.hpp"
#include "rig/cli/study_tables.hpp"
#include "rig/io/noise_model_io.hpp"
#include "rig/io/recording_csv.hpp"
#include "rig/io/result_table.hpp"
#include "rig/sim/noise_model_sim.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/static_record.hpp"

namespace imurig::cli {
namespace {

struct SimulateOptions {
  std::vector<int> scenarios;
  std::string profile = "paper";
  std::vector<std::uint64_t> seeds{1};
  std::optional<double> mag_delay_ms;
  std::vector<std::string> estimators;
  std::string init = "both";
  std::vector<std::string> params;
  std::vector<std::string> sim;
  std::string reference = "profile";
  std::string format = "table";
  std::string layout = "all";
  std::string samples_csv;
  unsigned threads = 0;
  std::string noise;
};

struct StaticOptions {
  double hours = 7.0;
  std::uint64_t seed = 1;
  std::string profile = "paper";
  std::string out;
  std::string noise;
  std::vector<std::string> sim;
  bool mag = true;
};

est::ParamOverrides parse_overrides(const std::vector<std::string>& params) {
  est::ParamOverrides out;
  for (const std::string& p : params) {
    const std::size_t eq = p.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw UsageError("--param '" + p + "': expected key=value");
    }
    out.emplace_back(p.substr(0, eq), p.substr(eq + 1));
  }
  return out;
}

std::vector<est::InitMode> parse_init_modes(const std::string& text) {
  if (text == "both") return {est::InitMode::kPaper, est::InitMode::kAligned};
  return {analysis::parse_init_mode(text)};
}

// The noise model of --noise as simulator overrides, placed before the user's --sim so that an
// explicit --sim key still wins. Notes (terms the sensor model cannot represent) go to stderr.
est::ParamOverrides noise_overrides(const std::string& path, const sim::SimConfig& base) {
  const est::NoiseModel model = io::read_noise_model(path);
  std::vector<std::string> notes;
  est::ParamOverrides out = sim::noise_model_overrides(model, base.imu, &notes);
  for (const std::string& n : notes) std::cerr << "--noise " << path << ": " << n << "\n";
  return out;
}

void run_simulate(const SimulateOptions& o) {
  const io::OutputFormat format = io::parse_output_format(o.format);
  analysis::StudyConfig config;
  config.profile = sim::parse_sim_profile(o.profile);
  config.mag_delay_ms = o.mag_delay_ms;
  config.scenarios = o.scenarios;
  config.seeds = o.seeds;
  config.threads = o.threads;
  config.estimators.estimators = o.estimators;
  config.estimators.init_modes = parse_init_modes(o.init);
  config.estimators.setup.overrides = parse_overrides(o.params);
  if (!o.noise.empty()) {
    config.sim_overrides = noise_overrides(o.noise, sim::make_sim_config(config.profile));
  }
  for (auto& kv : parse_overrides(o.sim)) config.sim_overrides.push_back(std::move(kv));
  config.reference = o.reference == "known"  ? analysis::ReferenceField::kKnownEarthField
                     : o.reference == "rest" ? analysis::ReferenceField::kSensorAtRest
                                             : analysis::ReferenceField::kByProfile;
  for (const std::string& name : o.estimators) {
    if (!est::is_estimator_name(name)) est::make_estimator(name);  // throws naming the known set
  }
  // Validate every override once, before the study starts.
  for (std::string_view name : est::estimator_names()) {
    est::make_estimator(name, config.estimators.setup);
  }

  analysis::StudyObserver observer;
  if (!o.samples_csv.empty()) {
    const std::filesystem::path dir = o.samples_csv;
    observer = [dir](const analysis::StudyCase& c) { write_samples_csv(dir, c); };
  }
  const std::vector<analysis::StudyRow> rows = analysis::run_study(config, observer);

  if (format != io::OutputFormat::kTable) {
    full_table(rows).write(std::cout, format);
    return;
  }
  std::cout << "Simulation study: profile " << o.profile
            << (o.mag_delay_ms ? ", magnetometer delay " + std::to_string(*o.mag_delay_ms) + " ms"
                               : std::string())
            << "\n\n";
  if (o.layout == "all" || o.layout == "paper") {
    std::cout << "Paper Table 5 layout: 100 x RMSE of quaternion components (dimensionless) and "
                 "gyro bias (deg/s)\n";
    paper_table(rows).write_table(std::cout);
    std::cout << '\n';
  }
  if (o.layout == "all" || o.layout == "ours") {
    std::cout << "Attitude error RMS in degrees: whole record, motion only (_mot), t > 60 s "
                 "(_gt60); final error, settling time after the table stops, container-frame "
                 "acceleration RMSE\n";
    metrics_table(rows).write_table(std::cout);
  }
}

void run_static(const StaticOptions& o) {
  if (!(o.hours > 0.0 && o.hours <= 100.0)) {
    throw UsageError("--hours must be in (0, 100]");
  }
  sim::SimConfig config = sim::make_sim_config(sim::parse_sim_profile(o.profile));
  est::ParamOverrides overrides;
  if (!o.noise.empty()) overrides = noise_overrides(o.noise, config);
  for (auto& kv : parse_overrides(o.sim)) overrides.push_back(std::move(kv));
  est::ParamBinder binder;
  sim::bind_params(config, binder);
  for (const auto& [key, value] : overrides) binder.set(key, value);
  config.imu.mag.enabled = o.mag;
  const double duration_s = o.hours * 3600.0;
  const ImuRecording rec = sim::simulate_static_record(config, duration_s, o.seed);
  io::write_recording_csv(o.out, rec);
  std::cout << "Static record: profile " << o.profile << ", seed " << o.seed << ", " << duration_s
            << " s, " << rec.gyr.size() << " gyro, " << rec.acc.size() << " accelerometer, "
            << rec.mag.size() << " magnetometer samples"
            << (o.noise.empty() ? std::string() : ", noise from " + o.noise) << " -> " << o.out
            << "\n";
}

CLI::App* add_static_subcommand(CLI::App& simulate) {
  auto options = std::make_shared<StaticOptions>();
  CLI::App* cmd = simulate.add_subcommand(
      "static",
      "Write a simulated static record (sensor at rest; gyro, accelerometer, "
      "magnetometer) for `rig allan`");
  cmd->add_option("--hours", options->hours, "Record length, h (the paper's noise run: 7 h)")
      ->check(finite_in(1e-6, 1000.0))
      ->capture_default_str();
  cmd->add_option("--seed", options->seed, "Run seed")->check(seed_check())->capture_default_str();
  cmd->add_option("--profile", options->profile, "Simulation profile")
      ->check(CLI::IsMember({"paper", "realistic"}))
      ->capture_default_str();
  cmd->add_option("--out", options->out, "Output recording CSV")->required();
  cmd->add_option("--noise", options->noise,
                  "Sensor noise from a model: noise.json or Kalibr imu.yaml (from `rig allan`)");
  cmd->add_option("--sim", options->sim, "Simulator override key=value (repeatable)");
  cmd->add_flag("!--no-mag", options->mag, "Leave the magnetometer out of the record");
  cmd->callback([options] { run_static(*options); });
  return cmd;
}

}  // namespace

void add_simulate_command(CLI::App& app) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Reproduce the paper's simulation study: six turntable scenarios, every estimator");
  cmd->add_option("--scenario", options->scenarios, "Scenario 1-6 (repeatable; default all six)")
      ->check(CLI::Range(1, 6));
  cmd->add_option("--profile", options->profile, "Simulation profile")
      ->check(CLI::IsMember({"paper", "realistic"}))
      ->capture_default_str();
  cmd->add_option("--seed", options->seeds, "Run seed (repeatable)")
      ->check(seed_check())
      ->capture_default_str();
  cmd->add_option("--mag-delay-ms", options->mag_delay_ms,
                  "Magnetometer internal delay in ms (overrides the profile)")
      ->check(finite_in(0.0, 1e4));
  cmd->add_option(
      "--estimator", options->estimators,
      "Estimator to run (repeatable; default all: dcf pcf eskf eskf-adaptive eskf-lever)");
  cmd->add_option("--init", options->init, "Initialisation mode")
      ->check(CLI::IsMember({"paper", "aligned", "both"}))
      ->capture_default_str();
  cmd->add_option("--param", options->params,
                  "Estimator parameter override key=value or estimator.key=value (repeatable)");
  cmd->add_option("--sim", options->sim,
                  "Simulator override key=value, e.g. world.radius_m=0 or mag.delay_s=0.01 "
                  "(repeatable; unknown keys list the known ones)");
  cmd->add_option("--reference", options->reference,
                  "Estimators' reference field: known (the world's B0), rest (as the sensor "
                  "measures it at rest), profile (paper: known, realistic: rest)")
      ->check(CLI::IsMember({"known", "rest", "profile"}))
      ->capture_default_str();
  add_format_option(cmd, options->format, "Output format");
  cmd->add_option("--tables", options->layout, "Which tables to print in table format")
      ->check(CLI::IsMember({"all", "paper", "ours"}))
      ->capture_default_str();
  cmd->add_option("--samples-csv", options->samples_csv,
                  "Directory for per-sample CSV files (truth, estimate, errors)");
  cmd->add_option("--threads", options->threads, "Worker threads (0: one per core)")
      ->check(count_in(0, 1024))
      ->capture_default_str();
  cmd->add_option("--noise", options->noise,
                  "Sensor noise from a model: noise.json or Kalibr imu.yaml (from `rig allan`); "
                  "--sim keys still override it");
  CLI::App* static_cmd = add_static_subcommand(*cmd);
  cmd->require_subcommand(0, 1);
  cmd->callback([options, static_cmd] {
    if (static_cmd->parsed()) return;  // `rig simulate static` ran instead of the study
    run_simulate(*options);
  });
}

namespace {
const CommandRegistration kSimulateRegistration{10, add_simulate_command};
}  // namespace

}  // namespace imurig::cli
