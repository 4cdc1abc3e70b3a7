// `rig plan FILE [--rig rig.toml] [--format table|csv|json|jsonl]`: the dry run of a campaign.
// Parses and validates the sequence, prints the timeline (phases with their ramps, expected samples
// and storage per run), the ETA and every finding; touches no hardware. Exits non-zero when the
// sequence cannot be read or validation finds errors, so scripts can gate `rig run` on it.
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "rig/cli/commands.hpp"
#include "rig/cli/option_checks.hpp"
#include "rig/io/json_output.hpp"
#include "rig/io/result_table.hpp"
#include "sequences/rig_config.hpp"
#include "sequences/sequence_parser.hpp"
#include "sequences/sequence_validator.hpp"
#include "sequences/timeline.hpp"

namespace imurig::cli {
namespace {

struct PlanOptions {
  std::string file;
  std::string rig;
  std::string format = "table";
};

struct Plan {
  std::string file;
  std::optional<seq::Campaign> campaign;
  std::optional<seq::RigConfig> rig;
  seq::ValidationReport report;
  std::optional<seq::Timeline> timeline;
  std::string timeline_error;
};

seq::Finding parse_failure(const seq::ParseError& e) {
  seq::Finding f;
  f.severity = seq::Severity::kError;
  f.where = e.pos();
  f.place = seq::format_place(e.file(), e.pos());
  f.message = e.message();
  return f;
}

Plan make_plan(const PlanOptions& o) {
  Plan plan;
  const std::filesystem::path path = seq::resolve_campaign_path(o.file);
  plan.file = path.string();
  try {
    if (!o.rig.empty()) plan.rig = seq::parse_rig_config_file(o.rig);
    plan.campaign = seq::parse_campaign_file(path);
  } catch (const seq::ParseError& e) {
    plan.report.findings.push_back(parse_failure(e));
    return plan;
  }
  const seq::ValidationOptions options =
      plan.rig ? seq::offline_validation_options(*plan.rig) : seq::ValidationOptions{};
  plan.report = seq::validate(*plan.campaign, options);
  try {
    plan.timeline = seq::build_timeline(*plan.campaign);
  } catch (const std::invalid_argument& e) {
    plan.timeline_error = e.what();
  }
  return plan;
}

// The phase in ASCII for the aligned table (its column widths count bytes).
std::string phase_cell(const seq::Phase& p) {
  switch (p.kind) {
    case seq::Phase::Kind::kRest:
      return fmt::format("rest {:g} s", p.duration_s);
    case seq::Phase::Kind::kRotateFor:
      return fmt::format("rotate {:g} dps for {:g} s", p.rate_dps, p.duration_s);
    case seq::Phase::Kind::kRotateRevolutions:
      return fmt::format("rotate {:g} dps x {:g} rev", p.rate_dps, p.revolutions);
    case seq::Phase::Kind::kRestUntilEnd:
      return "rest until the end";
    case seq::Phase::Kind::kStatic:
      return fmt::format("static {:g} h", p.duration_s / 3600.0);
  }
  return "?";
}

std::string sensor_summary(const seq::SensorConfig& s) {
  return fmt::format(
      "sensor {}: gyro ±{:g} °/s {:g} Hz, accelerometer ±{:g} g {:g} Hz, read at {:g} Hz; "
      "magnetometer {:g} Hz (read at {:g} Hz); temperature {:g} Hz",
      seq::to_string(s.mode), s.gyro_range_dps, s.gyro_bandwidth_hz, s.acc_range_g,
      s.acc_bandwidth_hz, s.imu_rate_hz, s.mag_output_rate_hz, s.mag_read_rate_hz,
      s.temperature_rate_hz);
}

std::string policy_summary(const seq::FailurePolicy& p) {
  if (p.action != seq::FailureAction::kRetry) {
    return fmt::format("on failure: {}", seq::to_string(p.action));
  }
  return fmt::format("on failure: retry up to {} time{}, then {}", p.retries,
                     p.retries == 1 ? "" : "s", seq::to_string(p.when_exhausted));
}

// Errors go to stderr (the plan itself to stdout), so a script that pipes the plan still shows
// why the file was refused; warnings stay in the plan's checks.
void print_errors(const Plan& plan, std::ostream& err) {
  for (const seq::Finding& f : plan.report.findings) {
    if (f.severity == seq::Severity::kError) err << seq::to_string(f) << '\n';
  }
}

void print_table(const Plan& plan, std::ostream& out) {
  if (plan.campaign) {
    const seq::Campaign& c = *plan.campaign;
    const seq::Mounting m =
        seq::effective_mounting(c.rig, plan.rig ? plan.rig->mounting : seq::Mounting{});
    out << fmt::format("Campaign '{}' ({})\n", c.metadata.name, plan.file);
    if (!c.metadata.operator_name.empty())
      out << "  operator: " << c.metadata.operator_name << '\n';
    if (!c.metadata.notes.empty()) out << "  notes: " << c.metadata.notes << '\n';
    out << fmt::format(
        "  {} run{}, table acceleration {:g} °/s², mounting r = {:g} m (roll {:g}°, pitch {:g}°, "
        "yaw {:g}°)\n",
        c.runs.size(), c.runs.size() == 1 ? "" : "s", c.rig.table_accel_dps2, m.radius_m,
        m.orientation.roll_deg, m.orientation.pitch_deg, m.orientation.yaw_deg);
    out << "  " << sensor_summary(c.rig.sensor) << '\n';
    out << "  " << policy_summary(c.on_failure) << "\n\n";
  }
  if (plan.timeline) {
    const seq::Timeline& tl = *plan.timeline;
    out << fmt::format("Timeline: times from each record's start, ramps at {:g} °/s²\n",
                       plan.campaign->rig.table_accel_dps2);
    io::ResultTable phases({{"run", 0},
                            {"name", 0},
                            {"phase", 0},
                            {"what", 0},
                            {"start_s", 2},
                            {"end_s", 2},
                            {"peak_dps", 2},
                            {"ramp_s", 3},
                            {"angle_deg", 1}});
    for (const seq::RunTiming& rt : tl.runs) {
      const seq::Run& run = plan.campaign->runs[rt.index];
      for (const seq::PhaseTiming& pt : rt.phases) {
        phases.add_row({static_cast<std::int64_t>(rt.index + 1), rt.name,
                        static_cast<std::int64_t>(pt.index + 1), phase_cell(run.phases[pt.index]),
                        pt.start_s, pt.end_s, pt.peak_rate_dps, pt.ramp_s, pt.angle_deg});
      }
    }
    phases.write_table(out);
    out << "\nRuns: campaign clock, expected samples and recording size (estimate)\n";
    io::ResultTable runs({{"run", 0},
                          {"name", 0},
                          {"start", 0},
                          {"record_s", 1},
                          {"gyro", 0},
                          {"acc", 0},
                          {"mag", 0},
                          {"temp", 0},
                          {"MB", 2}});
    for (const seq::RunTiming& rt : tl.runs) {
      runs.add_row(
          {static_cast<std::int64_t>(rt.index + 1), rt.name, seq::format_duration(rt.start_s),
           rt.record_s, static_cast<std::int64_t>(rt.samples.gyro),
           static_cast<std::int64_t>(rt.samples.acc), static_cast<std::int64_t>(rt.samples.mag),
           static_cast<std::int64_t>(rt.samples.temperature), rt.bytes / 1e6});
    }
    runs.write_table(out);
    out << '\n';
  } else if (!plan.timeline_error.empty()) {
    out << "Timeline: not available (" << plan.timeline_error << ")\n\n";
  }
  out << "Checks:\n";
  if (plan.report.findings.empty()) out << "  none: every check passed\n";
  for (const seq::Finding& f : plan.report.findings) {
    if (f.severity != seq::Severity::kError) out << "  " << seq::to_string(f) << '\n';
  }
  if (plan.report.errors() > 0) out << "  errors: on stderr\n";
  if (plan.timeline) {
    out << fmt::format(
        "\nETA {} ({:.1f} s of recording, {} run{}, {:.1f} MB; setup, download and analysis "
        "between runs not included)\n",
        seq::format_duration(plan.timeline->total_s), plan.timeline->total_s,
        plan.timeline->runs.size(), plan.timeline->runs.size() == 1 ? "" : "s",
        plan.timeline->bytes / 1e6);
  }
  out << fmt::format("{} error{}, {} warning{}\n", plan.report.errors(),
                     plan.report.errors() == 1 ? "" : "s", plan.report.warnings(),
                     plan.report.warnings() == 1 ? "" : "s");
}

nlohmann::json samples_json(const seq::SampleCounts& s) {
  return {{"gyro", s.gyro}, {"acc", s.acc}, {"mag", s.mag}, {"temperature", s.temperature}};
}

nlohmann::json plan_json(const Plan& plan) {
  nlohmann::json j;
  j["file"] = plan.file;
  if (plan.campaign) {
    const seq::Campaign& c = *plan.campaign;
    j["campaign"] = {{"name", c.metadata.name},
                     {"operator", c.metadata.operator_name},
                     {"notes", c.metadata.notes},
                     {"format", c.format},
                     {"table_accel_dps2", c.rig.table_accel_dps2}};
  }
  if (plan.timeline) {
    nlohmann::json runs = nlohmann::json::array();
    for (const seq::RunTiming& rt : plan.timeline->runs) {
      const seq::Run& run = plan.campaign->runs[rt.index];
      nlohmann::json phases = nlohmann::json::array();
      for (const seq::PhaseTiming& pt : rt.phases) {
        phases.push_back({{"kind", seq::kind_name(pt.kind)},
                          {"what", seq::describe(run.phases[pt.index])},
                          {"start_s", pt.start_s},
                          {"end_s", pt.end_s},
                          {"ramp_s", pt.ramp_s},
                          {"cruise_s", pt.cruise_s},
                          {"peak_rate_dps", pt.peak_rate_dps},
                          {"angle_deg", pt.angle_deg}});
      }
      runs.push_back({{"name", rt.name},
                      {"start_s", rt.start_s},
                      {"end_s", rt.end_s()},
                      {"record_s", rt.record_s},
                      {"samples", samples_json(rt.samples)},
                      {"bytes", rt.bytes},
                      {"phases", phases}});
    }
    j["runs"] = runs;
    j["total_s"] = plan.timeline->total_s;
    j["eta"] = seq::format_duration(plan.timeline->total_s);
    j["samples"] = samples_json(plan.timeline->samples);
    j["bytes"] = plan.timeline->bytes;
  } else if (!plan.timeline_error.empty()) {
    j["timeline_error"] = plan.timeline_error;
  }
  nlohmann::json findings = nlohmann::json::array();
  for (const seq::Finding& f : plan.report.findings) {
    nlohmann::json fj = {{"severity", seq::to_string(f.severity)},
                         {"place", f.place},
                         {"context", f.context},
                         {"message", f.message}};
    if (f.where.known()) {
      fj["line"] = f.where.line;
      fj["column"] = f.where.column;
    }
    if (f.run) fj["run"] = *f.run;
    if (f.phase) fj["phase"] = *f.phase;
    findings.push_back(fj);
  }
  j["findings"] = findings;
  j["errors"] = plan.report.errors();
  j["warnings"] = plan.report.warnings();
  return j;
}

void run_plan(const PlanOptions& o) {
  const Plan plan = make_plan(o);
  const io::OutputFormat format = io::parse_output_format(o.format);
  if (format == io::OutputFormat::kTable) {
    print_table(plan, std::cout);
  } else if (format == io::OutputFormat::kJson) {
    std::cout << plan_json(plan).dump(2) << '\n';
  } else {
    // CSV and JSON lines: one record per run (its phases as JSON text in CSV).
    const nlohmann::json j = plan_json(plan);
    io::write_json_result(
        std::cout,
        nlohmann::ordered_json::parse(j.contains("runs") ? j["runs"].dump() : std::string("[]")),
        format);
  }
  std::cout.flush();
  print_errors(plan, std::cerr);
  // CLI11 turns a RuntimeError into the process's exit code without printing anything more.
  if (!plan.report.ok()) throw CLI::RuntimeError(1);
}

void add_plan_command(CLI::App& app) {
  auto options = std::make_shared<PlanOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plan",
      "Dry run of a campaign: parse and validate a sequence file, print its timeline, ETA and "
      "checks (touches no hardware; exit code 1 when there are errors)");
  cmd->add_option("file", options->file,
                  "Sequence file (TOML), or the name of a shipped campaign: table4, "
                  "simulation6, allan-static, smoke")
      ->required();
  cmd->add_option("--rig", options->rig,
                  "Rig configuration (rig.toml): stage limits, module storage and mounting for "
                  "the checks");
  add_format_option(cmd, options->format, "Output format");
  cmd->callback([options] { run_plan(*options); });
}

const CommandRegistration kPlanRegistration{70, add_plan_command};

}  // namespace
}  // namespace imurig::cli
