// `rig allan`: Allan analysis of a static record (the paper's 7 h run, its Tables 2–3 and
// Figs. 2–3): the five IEEE 952 noise terms per axis of the gyro and the accelerometer, and with
// --out the noise model (Kalibr imu.yaml, noise.json), the curves (CSV) and the plots.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "estimators/allan_identification.hpp"
#include "rig/analysis/allan_report.hpp"
#include "rig/cli/commands.hpp"
#include "rig/cli/option_checks.hpp"
#include "rig/io/gnuplot.hpp"
#include "rig/io/noise_model_io.hpp"
#include "rig/io/owned_dir.hpp"
#include "rig/io/recording_csv.hpp"
#include "rig/io/result_table.hpp"

namespace imurig::cli {
namespace {

namespace fs = std::filesystem;

struct AllanCliOptions {
  std::string input;
  std::vector<std::string> axes{"gyro", "acc"};
  std::string out;
  int points_per_decade = 10;
  bool octave = false;
  std::string format = "table";
  std::vector<std::string> windows;
  bool plots = true;
  unsigned threads = 0;
};

est::NoiseTerm parse_term(const std::string& text, const std::string& option) {
  for (est::NoiseTerm t : est::kNoiseTerms) {
    if (text == est::symbol(t) || text == est::to_string(t)) return t;
  }
  throw UsageError(option + ": unknown term '" + text +
                   "' (Q, N, B, K, R or quantization, random_walk, bias_instability, "
                   "rate_random_walk, rate_ramp)");
}

// --window K=10:1000 → the rate-random-walk window [10, 1000] s; --window B=off disables B.
void apply_window(const std::string& spec, est::IdentifyOptions& o) {
  const std::string option = "--window '" + spec + "'";
  const std::size_t eq = spec.find('=');
  if (eq == std::string::npos) throw UsageError(option + ": expected TERM=LO:HI or TERM=off");
  const est::NoiseTerm term = parse_term(spec.substr(0, eq), option);
  const std::string range = spec.substr(eq + 1);
  if (range == "off") {
    o.enabled[est::term_index(term)] = false;
    return;
  }
  const std::size_t colon = range.find(':');
  if (colon == std::string::npos) throw UsageError(option + ": expected LO:HI in seconds");
  try {
    std::size_t used = 0;
    const std::string lo_text = range.substr(0, colon);
    const std::string hi_text = range.substr(colon + 1);
    const double lo = std::stod(lo_text, &used);
    if (used != lo_text.size()) throw std::invalid_argument("");
    const double hi = std::stod(hi_text, &used);
    if (used != hi_text.size()) throw std::invalid_argument("");
    if (!(lo > 0.0 && hi >= lo)) throw std::invalid_argument("");
    o.windows[est::term_index(term)] = est::TauWindow{lo, hi};
  } catch (const std::logic_error&) {
    throw UsageError(option + ": LO:HI must be numbers with 0 < LO <= HI (seconds)");
  }
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
  out << text;
  out.close();
  if (!out) throw std::runtime_error(path.string() + ": write error");
}

void run_allan(const AllanCliOptions& o) {
  const io::OutputFormat format = io::parse_output_format(o.format);
  analysis::AllanAnalysisOptions options;
  options.gyro = false;
  options.acc = false;
  for (const std::string& a : o.axes) {
    if (a == "gyro") {
      options.gyro = true;
    } else if (a == "acc") {
      options.acc = true;
    } else {
      throw UsageError("--axes: unknown sensor '" + a + "' (gyro, acc)");
    }
  }
  options.allan.points_per_decade = o.points_per_decade;
  options.allan.octave = o.octave;
  options.threads = o.threads;
  for (const std::string& w : o.windows) apply_window(w, options.identify);

  const ImuRecording recording = io::read_recording_csv(o.input);
  analysis::AllanAnalysis result;
  try {
    result = analysis::analyse_static_record(recording, options);
  } catch (const std::exception& e) {
    throw std::runtime_error(o.input + ": " + e.what());
  }

  if (!o.out.empty()) {
    const fs::path dir = o.out;
    io::claim_output_dir(dir, "--out");  // new, empty, or rig's own output before
    io::write_kalibr_yaml(dir / "imu.yaml", result.model);
    io::write_noise_json(dir / "noise.json", result.model);
    for (const analysis::TriadAnalysis& t : result.triads) {
      const std::string name = std::string("allan_") + std::string(est::to_string(t.triad));
      write_file(dir / (name + ".csv"), analysis::curves_csv(t));
      if (o.plots) io::render_plot(analysis::allan_plot(t), dir / name);
    }
  }

  if (format != io::OutputFormat::kTable) {
    analysis::terms_table(result).write(std::cout, format);
    return;
  }
  std::cout << "Allan analysis of " << o.input << " (overlapping ADEV, "
            << (o.octave ? std::string("octave grid")
                         : std::to_string(o.points_per_decade) + " points per decade")
            << ", 95 % intervals)\n";
  for (const analysis::TriadAnalysis& t : result.triads) {
    const bool gyro = t.triad == est::ImuTriad::kGyro;
    std::cout << "\n"
              << (gyro ? "Gyroscope" : "Accelerometer") << ": " << t.samples << " samples at "
              << 1.0 / t.tau0_s << " Hz (" << static_cast<double>(t.samples) * t.tau0_s / 3600.0
              << " h); noise terms in IEEE 952 units (paper Table " << (gyro ? 2 : 3)
              << " layout; '<' upper bound)\n";
    analysis::conventional_table(t).write_table(std::cout);
    std::cout << "In SI units:\n";
    analysis::si_table(t).write_table(std::cout);
  }
  std::cout << "\nDetails (value, 95 % interval, fit window, free slope of the window):\n";
  io::ResultTable details({{"term"}, {"value_si"}, {"interval_si"}, {"window_s"}, {"slope"}});
  for (const analysis::TriadAnalysis& t : result.triads) {
    const std::array<std::string, 3> names = analysis::axis_columns(t.triad);
    for (std::size_t a = 0; a < 3; ++a) {
      for (est::NoiseTerm term : est::kNoiseTerms) {
        const est::TermEstimate& e = t.terms[a][term];
        if (e.status != est::TermStatus::kIdentified) continue;
        char buf[160];
        std::snprintf(buf, sizeof buf, "[%.3g, %.3g]", e.lower, e.upper);
        char win[96];
        std::snprintf(win, sizeof win, "%.3g .. %.3g", e.window.lower_s, e.window.upper_s);
        char val[48];
        std::snprintf(val, sizeof val, "%.4g", e.value);
        details.add_row({names[a] + " " + std::string(est::symbol(term)), std::string(val),
                         std::string(buf), std::string(win), e.slope});
      }
    }
  }
  details.write_table(std::cout);
  if (!o.out.empty()) {
    std::cout << "\nWrote " << (fs::path(o.out) / "imu.yaml").string() << ", noise.json, ";
    for (const analysis::TriadAnalysis& t : result.triads) {
      const std::string name = std::string("allan_") + std::string(est::to_string(t.triad));
      std::cout << name << ".csv" << (o.plots ? ", " + name + ".png, " + name + ".svg" : "")
                << ", ";
    }
    std::cout << "in " << o.out << "\n";
  }
}

void add_allan_command(CLI::App& app) {
  auto options = std::make_shared<AllanCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "allan",
      "Allan analysis of a static record: noise terms (paper Tables 2-3), Kalibr YAML, "
      "JSON, curves and plots");
  cmd->add_option("--input", options->input, "Static recording CSV: t_s,gx,gy,gz,ax,ay,az,mx,my,mz")
      ->required();
  cmd->add_option("--axes", options->axes, "Sensors to analyse: gyro, acc")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--out", options->out,
                  "Directory for imu.yaml (Kalibr), noise.json, allan_<sensor>.csv and plots");
  cmd->add_option("--points-per-decade", options->points_per_decade, "Log grid density of tau")
      ->check(count_in(1, 1000))
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_flag("--octave", options->octave, "Octave grid of tau (1, 2, 4, ... samples)");
  cmd->add_option("--window", options->windows,
                  "Fit window of a term, TERM=LO:HI in s (e.g. K=10:1000), or TERM=off "
                  "(repeatable; default: where the term dominates)");
  cmd->add_flag("!--no-plots", options->plots, "Do not render the PNG/SVG plots with gnuplot");
  cmd->add_option("--threads", options->threads, "Worker threads (0: one per core)")
      ->check(count_in(0, 1024))
      ->capture_default_str();
  add_format_option(cmd, options->format, "Output format");
  cmd->callback([options] { run_allan(*options); });
}

const CommandRegistration kAllanRegistration{30, add_allan_command};

}  // namespace
}  // namespace imurig::cli
