// `rig run`, `rig resume`, `rig status`: campaigns on the rig (docs/campaign.md). A rig is hardware
// named by a rig configuration (rig.toml: the turntable's and module's ports, the stage's degrees
// per microstep, the mounting) or the simulated rig (`--sim`: simulated stage and module behind the
// real drivers, on virtual time unless --time-scale asks for scaled wall time; `--sim --module
// qemu`: the simulated stage with the module firmware on QEMU's emulated Cortex-M3, on wall time).
//
// Ctrl+C once interrupts the run (the table ramps down, the recording is closed, downloaded and
// kept, the run is marked interrupted and redone by `rig resume`); twice is an emergency stop.
#include <unistd.h>

#include <csignal>
#include <filesystem>

#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "db/store.hpp"
#include "rig/campaign/campaign_engine.hpp"
#include "rig/campaign/campaign_results.hpp"
#include "rig/campaign/engine_subscribers.hpp"
#include "rig/campaign/qemu_session.hpp"
#include "rig/campaign/sim_session.hpp"
#include "rig/cli/commands.hpp"
#include "rig/cli/option_checks.hpp"
#include "rig/cli/query_options.hpp"
#include "rig/common/log.hpp"
#include "rig/devices/module/module_port_policy.hpp"
#include "rig/devices/turntable/zaber_driver.hpp"
#include "rig/transport/connection_string.hpp"
#include "rig/transport/port_discovery.hpp"
#include "rig/transport/serial_stream.hpp"
#include "sequences/rig_config.hpp"
#include "sequences/sequence_parser.hpp"
#include "sequences/timeline.hpp"
#include "sequences/toml_reader.hpp"

namespace imurig::cli {
namespace {

struct RigOptions {
  std::string rig_file;  // rig.toml
  bool sim = false;
  std::uint64_t seed = 1;
  std::string faults;
  double time_scale = 0.0;
  std::string profile = "paper";
  double clock_ppm = 0.0;
  bool jitter = false;
  std::string sd_dir;
  std::string module = "sim";  // with --sim: sim (simulated module) or qemu (the QEMU image)
  std::string qemu_image;
};

struct RunOptions {
  std::string file;
  std::string campaign;  // resume: uuid prefix or "last"
  RigOptions rig;
  std::string db = "rig.db";
  std::string log;  // JSON lines
  std::string format = "table";
  unsigned threads = 0;
  bool quiet = false;
};

campaign::InterruptRequest* g_interrupts = nullptr;

extern "C" void on_sigint(int) {
  if (g_interrupts != nullptr) g_interrupts->press();
}

// A rig to run on: the simulated one, or hardware from rig.toml. Owns loop, streams, drivers.
struct Rig {
  std::unique_ptr<campaign::SimSession> sim;
  std::unique_ptr<campaign::QemuSession> qemu;
  std::unique_ptr<rig::EventLoop> loop;
  std::unique_ptr<rig::ByteStream> table_stream;
  std::unique_ptr<rig::ByteStream> module_stream;
  std::unique_ptr<rig::zaber::ZaberDriver> table;
  std::unique_ptr<rig::module::ModuleClient> module;
  campaign::EngineConfig config;

  std::unique_ptr<campaign::CampaignEngine> engine(db::Store& store) {
    if (sim) return sim->make_engine(store, config);
    if (qemu) return qemu->make_engine(store, config);
    return std::make_unique<campaign::CampaignEngine>(*loop, *table, *module, store, config);
  }
};

// The simulated stage with the QEMU module: wall time, so the options of a fully simulated rig
// that QEMU cannot honour are refused rather than ignored.
std::unique_ptr<Rig> open_qemu_rig(const RigOptions& o) {
  if (o.time_scale != 0.0 && o.time_scale != 1.0) {
    throw UsageError(fmt::format(
        "--time-scale {}: --module qemu runs on wall time (QEMU's clock), so it implies 1",
        o.time_scale));
  }
  if (!o.faults.empty() || o.clock_ppm != 0.0 || o.jitter || !o.sd_dir.empty()) {
    throw UsageError(
        "--faults, --clock-ppm, --host-jitter and --sd-dir act on the simulated module: "
        "--module qemu runs the firmware image as it is (its recordings live in its RAM)");
  }
  auto r = std::make_unique<Rig>();
  campaign::QemuSessionConfig qc;
  qc.seed = o.seed;
  qc.profile = sim::parse_sim_profile(o.profile);
  qc.image = o.qemu_image;
  r->qemu = std::make_unique<campaign::QemuSession>(qc);
  r->config = r->qemu->engine_config();
  return r;
}

std::unique_ptr<Rig> open_rig(const RigOptions& o, const std::filesystem::path& db_path) {
  if (o.module == "qemu" && !o.sim) {
    throw UsageError("--module qemu needs --sim (the simulated stage beside it)");
  }
  if (o.sim && o.module == "qemu") return open_qemu_rig(o);
  auto r = std::make_unique<Rig>();
  if (o.sim) {
    campaign::SimSessionConfig sc;
    sc.seed = o.seed;
    sc.profile = sim::parse_sim_profile(o.profile);
    sc.module_clock_ppm = o.clock_ppm;
    sc.host_jitter = o.jitter;
    sc.faults = campaign::parse_sim_faults(o.faults);
    sc.time_scale = o.time_scale;
    sc.storage_dir = o.sd_dir.empty() ? std::filesystem::path(db_path.string() + ".sim-sd")
                                      : std::filesystem::path(o.sd_dir);
    sc.storage_option =
        o.sd_dir.empty() ? "the simulated SD card (--db path + .sim-sd)" : "--sd-dir";
    r->sim = std::make_unique<campaign::SimSession>(sc);
    r->config = r->sim->engine_config();
    return r;
  }
  if (o.rig_file.empty()) {
    throw std::runtime_error(
        "no hardware configured: give the rig configuration with --rig rig.toml (the ports of "
        "the turntable and the module, see sequences/rig.example.toml), or run on the simulated "
        "rig with --sim");
  }
  const seq::RigConfig cfg = seq::parse_rig_config_file(o.rig_file);
  if (!cfg.turntable.port || !cfg.module.port) {
    throw std::runtime_error(o.rig_file + ": both [turntable] port and [module] port are needed");
  }
  rig::set_time_mode(rig::TimeMode::kScaledWall, o.time_scale > 0 ? o.time_scale : 1.0);
  r->loop = std::make_unique<rig::EventLoop>();
  auto open = [&](const seq::PortUrl& url, bool is_module) -> std::unique_ptr<rig::ByteStream> {
    const auto target = rig::parse_connection_string(url.text);
    const rig::SerialSettings settings = rig::serial_settings(target);
    if (is_module) {
      if (auto refusal = rig::module::module_port_refusal(settings.path, rig::list_ports(), true)) {
        throw std::runtime_error(*refusal);
      }
    }
    return rig::open_serial(*r->loop, settings);
  };
  r->table_stream = open(*cfg.turntable.port, false);
  r->module_stream = open(*cfg.module.port, true);
  rig::zaber::DriverConfig dc;
  dc.device = cfg.turntable.device;
  dc.axis = cfg.turntable.axis;
  dc.degrees_per_microstep = cfg.turntable.degrees_per_microstep;
  if (cfg.turntable.checksums) dc.checksums = *cfg.turntable.checksums;
  if (cfg.turntable.alerts) dc.alerts = *cfg.turntable.alerts;
  r->table = std::make_unique<rig::zaber::ZaberDriver>(*r->loop, *r->table_stream, dc);
  r->module = std::make_unique<rig::module::ModuleClient>(*r->loop, *r->module_stream);
  r->config.rig_kind = o.time_scale > 0 ? db::RigKind::kSimulation : db::RigKind::kHardware;
  r->config.rig_config = {{"rig_file", o.rig_file},
                          {"turntable", cfg.turntable.port->text},
                          {"module", cfg.module.port->text},
                          {"degrees_per_microstep", cfg.turntable.degrees_per_microstep}};
  return r;
}

void print_results(db::Store& store, const campaign::CampaignOutcome& out,
                   const std::string& format) {
  const auto fmt_ = io::parse_output_format(format);
  if (fmt_ == io::OutputFormat::kTable) {
    std::cout << fmt::format("\ncampaign {} — {}{}\n", out.uuid, db::to_string(out.status),
                             out.reason.empty() ? "" : " (" + out.reason + ")");
    campaign::campaign_runs(store, out.campaign).write(std::cout, fmt_);
    std::cout << "\n";
  }
  campaign::campaign_results(store, out.campaign).write(std::cout, fmt_);
}

int exit_code(const campaign::CampaignOutcome& out) {
  return out.status == db::CampaignStatus::kComplete ? 0 : 3;
}

void attach(campaign::CampaignEngine& engine, const RunOptions& o,
            std::vector<std::unique_ptr<campaign::EngineSubscriber>>& keep) {
  if (!o.quiet) {
    keep.push_back(std::make_unique<campaign::ConsoleProgress>(std::cerr, isatty(2) != 0));
    engine.subscribe(*keep.back());
  }
  if (!o.log.empty()) {
    keep.push_back(std::make_unique<campaign::JsonLinesLog>(o.log));
    engine.subscribe(*keep.back());
  }
  g_interrupts = &engine.interrupts();
  std::signal(SIGINT, on_sigint);
}

// A fault names a campaign run number: one the campaign does not have would never fire.
void check_fault_runs(const RigOptions& r, std::size_t runs, const std::string& campaign_name) {
  for (const campaign::SimFault& f : campaign::parse_sim_faults(r.faults)) {
    if (static_cast<std::size_t>(f.run) > runs) {
      throw UsageError(
          fmt::format("--faults {}: names run {}, but campaign {} has {} run{} (1 to {})", r.faults,
                      f.run, campaign_name, runs, runs == 1 ? "" : "s", runs));
    }
  }
}

void run_campaign(const RunOptions& o) {
  refuse_non_database(o.db);
  const auto path = seq::resolve_campaign_path(o.file);
  // Read once (a regular file of bounded size, sequences/toml_limits.hpp), parse that text.
  const std::string text = seq::read_text_file(path);
  const seq::Campaign campaign = seq::parse_campaign_string(text, path.string());
  check_fault_runs(o.rig, campaign.runs.size(), path.string());
  auto rig = open_rig(o.rig, o.db);
  rig->config.analysis.pipeline.threads = o.threads;
  db::Store store(o.db);
  auto engine = rig->engine(store);
  std::vector<std::unique_ptr<campaign::EngineSubscriber>> subscribers;
  attach(*engine, o, subscribers);
  const auto out = engine->run(campaign, text, path.string());
  g_interrupts = nullptr;
  print_results(store, out, o.format);
  if (exit_code(out) != 0)
    throw std::runtime_error(fmt::format("campaign {}: {}", db::to_string(out.status), out.reason));
}

db::CampaignRecord find_campaign(db::Store& store, const std::string& spec) {
  // Import campaigns (rig import) have no sequence to run: never resumed (docs/robustness.md).
  if (spec.empty() || spec == "last") {
    for (const auto& c : store.campaigns()) {
      if (c.status != db::CampaignStatus::kComplete && c.rig_kind != db::RigKind::kImport) return c;
    }
    throw std::runtime_error(store.database().path().string() + ": no campaign left to resume");
  }
  const auto c = store.campaign_by_uuid_prefix(spec);
  if (!c) throw std::runtime_error("no campaign with a uuid starting '" + spec + "'");
  if (c->rig_kind == db::RigKind::kImport) {
    throw std::runtime_error("campaign " + c->uuid + " (" + c->name +
                             ") holds imported runs (rig import): there is nothing to resume; "
                             "analyse its runs with `rig analyze RUN`");
  }
  return *c;
}

void resume_campaign(const RunOptions& o) {
  if (!std::filesystem::exists(o.db)) throw std::runtime_error(o.db + ": no such database");
  refuse_non_database(o.db);
  db::Store store(o.db);
  const db::CampaignRecord c = find_campaign(store, o.campaign);
  std::int64_t slots = 0;
  for (const auto& r : store.runs_of_campaign(c.id)) slots = std::max(slots, r.campaign_run_number);
  check_fault_runs(o.rig, static_cast<std::size_t>(slots), c.name);
  auto rig = open_rig(o.rig, o.db);
  rig->config.analysis.pipeline.threads = o.threads;
  auto engine = rig->engine(store);
  std::vector<std::unique_ptr<campaign::EngineSubscriber>> subscribers;
  attach(*engine, o, subscribers);
  const auto out = engine->resume(c.id);
  g_interrupts = nullptr;
  print_results(store, out, o.format);
  if (exit_code(out) != 0)
    throw std::runtime_error(fmt::format("campaign {}: {}", db::to_string(out.status), out.reason));
}

void show_status(const RunOptions& o) {
  if (!std::filesystem::exists(o.db)) throw std::runtime_error(o.db + ": no such database");
  db::Store store = open_results_database(o.db);  // read-only: status never writes
  const auto format = io::parse_output_format(o.format);
  io::ResultTable table({{"campaign"},
                         {"name"},
                         {"status"},
                         {"runs_done", 0},
                         {"runs", 0},
                         {"next"},
                         {"left_s", 0},
                         {"created_at"}});
  for (const auto& c : store.campaigns()) {
    const auto runs = store.runs_of_campaign(c.id);
    std::int64_t slots = 0, done = 0;
    for (const auto& r : runs) {
      slots = std::max(slots, r.campaign_run_number);
      if (r.status == db::RunStatus::kComplete || r.status == db::RunStatus::kSkipped) ++done;
    }
    const auto next = store.first_incomplete_run(c.id);
    double left_s = 0.0;
    if (next) {
      try {
        const auto seqc = seq::parse_campaign_string(c.sequence_text, c.sequence_path);
        const auto timeline = seq::build_timeline(seqc);
        for (const auto& t : timeline.runs) {
          if (static_cast<std::int64_t>(t.index) + 1 >= next->campaign_run_number) {
            left_s += t.end_s() - t.start_s;
          }
        }
      } catch (const std::exception&) {
        left_s = 0.0;  // a sequence this program no longer reads: no ETA
      }
    }
    table.add_row({c.uuid.substr(0, 8), c.name, std::string(db::to_string(c.status)), done, slots,
                   next ? fmt::format("run {} {} ({})", next->campaign_run_number, next->name,
                                      db::to_string(next->status))
                        : std::string("-"),
                   left_s, c.created_at});
  }
  table.write(std::cout, format);
}

void add_rig_options(CLI::App* cmd, RigOptions& r) {
  cmd->add_option("--rig", r.rig_file,
                  "Rig configuration (rig.toml): ports of turntable and module");
  cmd->add_flag("--sim", r.sim, "Run on the simulated rig (virtual time unless --time-scale)");
  cmd->add_option("--seed", r.seed, "Simulation seed (ids, noise, faults)")
      ->check(seed_check())
      ->capture_default_str();
  cmd->add_option(
      "--faults", r.faults,
      "Simulated faults: stall:N, link-loss:N, module-reset:N, disconnect:N (comma-separated)");
  cmd->add_option("--time-scale", r.time_scale,
                  "Scaled wall time, 0.1 to 1000 (e.g. 10); 0: virtual time")
      ->check(time_scale_check(true))
      ->capture_default_str();
  cmd->add_option("--profile", r.profile, "Simulation profile")
      ->check(CLI::IsMember({"paper", "realistic"}))
      ->capture_default_str();
  cmd->add_option("--clock-ppm", r.clock_ppm, "Simulated module clock error, ppm (-10000 to 10000)")
      ->check(finite_in(-10000.0, 10000.0))
      ->capture_default_str();
  cmd->add_flag("--host-jitter", r.jitter, "Simulate host timing jitter on both serial lines");
  cmd->add_option("--sd-dir", r.sd_dir, "Directory of the simulated SD card (default: DB.sim-sd)");
  cmd->add_option("--module", r.module,
                  "With --sim: sim (the simulated module) or qemu (the firmware image on QEMU's "
                  "mps2-an385, wall time: implies --time-scale 1)")
      ->check(CLI::IsMember({"sim", "qemu"}))
      ->capture_default_str();
  cmd->add_option(
      "--qemu-image", r.qemu_image,
      "The QEMU firmware image (default: the one the build made, or $IMURIG_QEMU_IMAGE)");
}

void add_common(CLI::App* cmd, RunOptions& o) {
  cmd->add_option("--db", o.db, "Results database")->capture_default_str();
  cmd->add_option("--events", o.log,
                  "Also append every engine record to this JSON-lines file (docs/tracing.md)");
  // The old name of --events: one vocabulary (--log-level, --trace, --events), the old kept a
  // while.
  cmd->add_option_function<std::string>(
         "--log",
         [&o](const std::string& file) {
           log::warn("--log is deprecated: use --events {} (the same JSON-lines event log)", file);
           o.log = file;
         },
         "Deprecated name of --events")
      ->group("");
  add_format_option(cmd, o.format, "Output format of the results");
}

void add_run_commands(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* run = app.add_subcommand("run", "Run a campaign (sequence file) on the rig or --sim");
  run->add_option("FILE", o->file, "Sequence file, or the name of a shipped one (table4)")
      ->required();
  add_rig_options(run, o->rig);
  add_common(run, *o);
  run->add_option("--threads", o->threads, "Analysis threads (0: one per core)")
      ->check(count_in(0, 1024));
  run->add_flag("--quiet", o->quiet, "No progress lines on stderr");
  run->callback([o] { run_campaign(*o); });

  auto r = std::make_shared<RunOptions>();
  CLI::App* resume = app.add_subcommand(
      "resume", "Continue an interrupted or crashed campaign at its first run not complete");
  resume->add_option("CAMPAIGN", r->campaign, "Campaign uuid prefix, or 'last' (default)");
  add_rig_options(resume, r->rig);
  add_common(resume, *r);
  resume->add_option("--threads", r->threads, "Analysis threads (0: one per core)")
      ->check(count_in(0, 1024));
  resume->add_flag("--quiet", r->quiet, "No progress lines on stderr");
  resume->callback([r] { resume_campaign(*r); });

  auto s = std::make_shared<RunOptions>();
  CLI::App* status =
      app.add_subcommand("status", "Campaigns in the database: what ran, what is left");
  status->add_option("--db", s->db, "Results database")->capture_default_str();
  add_format_option(status, s->format, "Output format");
  status->callback([s] { show_status(*s); });
}

const CommandRegistration kRunRegistration{85, add_run_commands};

}  // namespace
}  // namespace imurig::cli
