// `rig evaluate`: an estimate CSV against a truth CSV with BROAD's metric
// (rig/analysis/orientation_scores.hpp), one pair or a directory of NAME.csv / NAME_truth.csv.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "rig/analysis/orientation_scores.hpp"
#include "rig/cli/commands.hpp"
#include "rig/cli/option_checks.hpp"
#include "rig/io/result_table.hpp"

namespace imurig::cli {
namespace {

namespace fs = std::filesystem;

struct EvaluateOptions {
  std::string estimate;
  std::string truth;
  std::string dir;
  double tolerance_ms = 1.0;
  std::string samples = "moving";
  bool remove_heading_offset = false;
  std::string format = "table";
};

struct ScorePair {
  std::string name;
  fs::path estimate;
  fs::path truth;
};

// NAME.csv with NAME_truth.csv beside it, sorted by name.
std::vector<ScorePair> score_pairs_in(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw std::runtime_error(dir.string() + ": not a directory");
  std::vector<ScorePair> out;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    if (!f.ends_with(".csv") || f.ends_with("_truth.csv")) continue;
    const std::string name = f.substr(0, f.size() - 4);
    const fs::path truth = dir / (name + "_truth.csv");
    if (fs::exists(truth)) out.push_back({name, e.path(), truth});
  }
  std::sort(out.begin(), out.end(),
            [](const ScorePair& a, const ScorePair& b) { return a.name < b.name; });
  if (out.empty()) {
    throw std::runtime_error(dir.string() + ": no pair NAME.csv / NAME_truth.csv in the directory");
  }
  return out;
}

void run_evaluate(const EvaluateOptions& o) {
  const io::OutputFormat format = io::parse_output_format(o.format);
  std::vector<ScorePair> pairs;
  if (!o.dir.empty()) {
    if (!o.estimate.empty() || !o.truth.empty()) {
      throw UsageError(
          "--dir scores a directory of pairs; give it without "
          "--estimate/--truth");
    }
    pairs = score_pairs_in(o.dir);
  } else {
    if (o.estimate.empty() || o.truth.empty()) {
      throw UsageError("give --estimate and --truth, or --dir");
    }
    pairs.push_back({fs::path(o.estimate).stem().string(), o.estimate, o.truth});
  }
  analysis::ScoreOptions options;
  options.tolerance_s = o.tolerance_ms * 1e-3;
  options.moving_only = o.samples == "moving";
  options.remove_heading_offset = o.remove_heading_offset;

  io::ResultTable table({{"trial"},
                         {"total_deg", 2},
                         {"heading_deg", 2},
                         {"inclination_deg", 2},
                         {"heading_offset_deg", 2},
                         {"scored"},
                         {"unmatched"}});
  double sums[4] = {0.0, 0.0, 0.0, 0.0};
  for (const ScorePair& p : pairs) {
    const analysis::AttitudeSeries estimate = analysis::read_attitude_csv(p.estimate);
    const analysis::AttitudeSeries truth = analysis::read_attitude_csv(p.truth);
    if (options.moving_only && !truth.has_moving) {
      std::cerr << "note: " << p.truth.string() << ": no 'moving' column, every sample is scored\n";
    }
    analysis::OrientationScores s;
    try {
      s = analysis::score_orientation(estimate.samples, truth.samples, options);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(p.estimate.string() + " against " + p.truth.string() + ": " +
                               e.what());
    }
    table.add_row({p.name, s.total_deg, s.heading_deg, s.inclination_deg, s.heading_offset_deg,
                   static_cast<std::int64_t>(s.scored), static_cast<std::int64_t>(s.unmatched)});
    sums[0] += s.total_deg;
    sums[1] += s.heading_deg;
    sums[2] += s.inclination_deg;
    sums[3] += s.heading_offset_deg;
  }
  if (pairs.size() > 1) {
    const double n = static_cast<double>(pairs.size());
    table.add_row(
        {"mean", sums[0] / n, sums[1] / n, sums[2] / n, sums[3] / n, io::Cell{}, io::Cell{}});
  }
  table.write(std::cout, format);
}

}  // namespace

void add_evaluate_command(CLI::App& app) {
  auto options = std::make_shared<EvaluateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate",
      "Score estimates against a truth with BROAD's metric (total, heading, inclination)");
  cmd->add_option("--estimate", options->estimate, "Estimate CSV: t_s,qw,qx,qy,qz[,...]");
  cmd->add_option("--truth", options->truth, "Truth CSV: t_s,qw,qx,qy,qz[,moving]");
  cmd->add_option("--dir", options->dir,
                  "Directory of pairs NAME.csv (estimate) / NAME_truth.csv; adds the mean");
  cmd->add_option("--tolerance-ms", options->tolerance_ms,
                  "Nearest estimate within this of a truth time, ms")
      ->check(finite_in(0.0, 1e6))
      ->capture_default_str();
  cmd->add_option("--samples", options->samples,
                  "Score the truth's moving samples (BROAD) or all of them")
      ->check(CLI::IsMember({"moving", "all"}))
      ->capture_default_str();
  cmd->add_flag("--remove-heading-offset", options->remove_heading_offset,
                "Remove the constant (circular mean) heading error first; off as in BROAD");
  add_format_option(cmd, options->format, "Output format");
  cmd->callback([options] { run_evaluate(*options); });
}

namespace {
const CommandRegistration kEvaluateRegistration{22, add_evaluate_command};
}  // namespace

}  // namespace imurig::cli
