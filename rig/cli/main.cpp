// `rig`: the IMU turntable test rig controller's command line.
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "rig/cli/commands.hpp"
#include "rig/common/log.hpp"
#include "rig/common/version.hpp"
#include "rig/common/wire_trace.hpp"

int main(int argc, char** argv) {
  // Nothing in rig writes through C stdio, so the iostreams need not stay synchronised with it:
  // unsynchronised std::cout prints a 4,000-row query several times faster.
  std::ios::sync_with_stdio(false);
  CLI::App app{"rig: IMU turntable test rig controller (HZDR sensor-particle qualification)"};
  app.set_version_flag("--version", imurig::version_report(),
                       "Print the version, git commit and compiler, then exit");
  app.require_subcommand(1);
  // Options of every command: given before or after the command's name (fallthrough).
  app.fallthrough();
  app.add_option_function<std::string>(
         "--log-level",
         [](const std::string& level) { imurig::log::set_level(imurig::log::parse_level(level)); },
         "Diagnostics on stderr: error, warn (default), info, debug, trace (also every wire "
         "record)")
      ->check(CLI::IsMember({"error", "warn", "info", "debug", "trace"}))
      ->trigger_on_parse();
  app.add_option_function<std::string>(
         "--trace", [](const std::string& file) { imurig::trace::open(file); },
         "Write every Zaber line and module frame to FILE as JSON lines (docs/tracing.md)")
      ->trigger_on_parse();
  imurig::cli::add_registered_commands(app);
  // Exit status (docs/cli.md): 0 done, 1 a check failed (limits, plan, db check), 2 the command
  // line is wrong (CLI11's own codes 105-114 are folded into it), 3 the command failed.
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command's own status (rig plan: 1 when the plan has errors)
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? imurig::cli::kExitOk : imurig::cli::kExitUsage;  // --help: 0
  } catch (const imurig::cli::CommandExit& e) {
    return e.code();
  } catch (const imurig::cli::UsageError& e) {
    std::cerr << "rig: error: " << e.what() << '\n';
    return imurig::cli::kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "rig: error: " << e.what() << '\n';
    return imurig::cli::kExitFailed;
  }
  return imurig::cli::kExitOk;
}
