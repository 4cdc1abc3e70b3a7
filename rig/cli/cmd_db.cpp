// `rig db generate`: a synthetic lab-scale results database for query benchmarks and scale checks
// (rig/results/scale_database.hpp: drawn metrics, labelled synthetic); `rig db check`: the store's
// invariants and SQLite's integrity check of a results database; `rig db migrate`: upgrade a file
// to this rig's schema (queries open read-only and cannot).
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "db/store.hpp"
#include "rig/cli/commands.hpp"
#include "rig/cli/option_checks.hpp"
#include "rig/cli/query_options.hpp"
#include "rig/io/json_output.hpp"
#include "rig/results/scale_database.hpp"

namespace imurig::cli {

void add_db_command(CLI::App& app) {
  CLI::App* db_cmd = app.add_subcommand("db",
                                        "Results database tools: generate a synthetic "
                                        "scale-test database, check a database");
  db_cmd->require_subcommand(1);

  struct GenerateOptions {
    std::string out;
    results::ScaleDatabaseOptions scale;
    std::string format = "table";
  };
  auto g = std::make_shared<GenerateOptions>();
  CLI::App* generate = db_cmd->add_subcommand(
      "generate", "Write a NEW synthetic database (drawn metrics, not measurements) of N runs");
  generate->add_option("--out", g->out, "Database file to create (must not exist)")->required();
  generate->add_option("--runs", g->scale.runs, "Run attempts in all")->capture_default_str();
  generate->add_option("--runs-per-campaign", g->scale.runs_per_campaign, "Slots per campaign")
      ->capture_default_str();
  generate
      ->add_option("--raw-fraction", g->scale.raw_fraction,
                   "Fraction of runs that keep their raw recording bytes")
      ->capture_default_str();
  generate
      ->add_option("--failure-fraction", g->scale.failure_fraction,
                   "Fraction of attempts that fail (each retried)")
      ->capture_default_str();
  generate->add_option("--seed", g->scale.seed, "Seed of the drawn values")->capture_default_str();
  add_format_option(generate, g->format);
  generate->callback([g] {
    const results::ScaleDatabaseReport r = results::generate_scale_database(g->out, g->scale);
    if (g->format != "table") {
      io::write_json_result(std::cout,
                            {{"db", g->out},
                             {"campaigns", r.campaigns},
                             {"runs", r.runs},
                             {"failed_runs", r.failed_runs},
                             {"analyses", r.analyses},
                             {"metrics", r.metrics},
                             {"raw_recordings", r.raw_recordings},
                             {"file_bytes", r.file_bytes},
                             {"seconds", r.seconds}},
                            io::parse_output_format(g->format));
      return;
    }
    std::cout << fmt::format(
        "{}: {} campaigns, {} run attempts ({} failed and retried), {} analyses, {} metrics, "
        "{} raw recordings kept; {:.1f} MB in {:.1f} s\n",
        g->out, r.campaigns, r.runs, r.failed_runs, r.analyses, r.metrics, r.raw_recordings,
        static_cast<double>(r.file_bytes) / 1e6, r.seconds);
  });

  auto migrate_path = std::make_shared<std::string>("rig.db");
  auto migrate_format = std::make_shared<std::string>("table");
  CLI::App* migrate = db_cmd->add_subcommand(
      "migrate",
      "Bring a database to this rig's schema version (an older file is backed up first)");
  migrate->add_option("--db", *migrate_path, "Results database")->capture_default_str();
  add_format_option(migrate, *migrate_format);
  migrate->callback([migrate_path, migrate_format] {
    if (!std::filesystem::exists(*migrate_path)) {
      throw std::runtime_error("--db " + *migrate_path + ": no such database");
    }
    const db::Store store(*migrate_path);
    const db::MigrationReport& r = store.migration();
    if (*migrate_format != "table") {
      io::write_json_result(
          std::cout,
          {{"db", *migrate_path},
           {"from_version", r.from_version},
           {"to_version", r.to_version},
           {"backup", r.backup ? nlohmann::ordered_json(r.backup->string()) : nullptr}},
          io::parse_output_format(*migrate_format));
      return;
    }
    if (r.from_version == r.to_version) {
      std::cout << *migrate_path << ": schema version " << r.to_version << ", up to date\n";
    } else {
      std::cout << *migrate_path << ": schema version " << r.from_version << " -> " << r.to_version
                << (r.backup ? "; the old file is kept as " + r.backup->string() : "") << "\n";
    }
  });

  auto path = std::make_shared<std::string>("rig.db");
  auto check_format = std::make_shared<std::string>("table");
  CLI::App* check = db_cmd->add_subcommand(
      "check", "Check the store's invariants and SQLite's integrity (exit 1 when violated)");
  check->add_option("--db", *path, "Results database")->capture_default_str();
  add_format_option(check, *check_format);
  check->callback([path, check_format] {
    db::Store store = open_results_database(*path);
    std::vector<std::string> problems = store.check_invariants();
    for (const std::string& line : store.database().integrity_check()) {
      if (line != "ok") problems.push_back("integrity: " + line);
    }
    for (const std::string& line : store.database().foreign_key_check()) {
      problems.push_back("foreign key: " + line);
    }
    if (*check_format != "table") {
      io::write_json_result(
          std::cout, {{"db", *path}, {"consistent", problems.empty()}, {"problems", problems}},
          io::parse_output_format(*check_format));
      if (!problems.empty()) throw CommandExit(kExitCheckFailed);
      return;
    }
    for (const std::string& p : problems) std::cout << p << "\n";
    std::cout << *path << ": " << (problems.empty() ? "consistent" : "INCONSISTENT") << " ("
              << problems.size() << " problems)\n";
    if (!problems.empty()) throw CommandExit(kExitCheckFailed);
  });
}

namespace {
const CommandRegistration kDbRegistration{92, add_db_command};
}  // namespace

}  // namespace imurig::cli
