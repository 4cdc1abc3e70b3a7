// `rig`: the IMU turntable test rig controller's command line.
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "rig/cli/commands.hpp"

int main(int argc, char** argv) {
  // Nothing in rig writes through C stdio, so the iostreams need not stay synchronised with it:
  // unsynchronised std::cout prints a 4,000-row query several times faster.
  std::ios::sync_with_stdio(false);
  CLI::App app{"rig: IMU turntable test rig controller (HZDR sensor-particle qualification)"};
  app.require_subcommand(1);
  imurig::cli::add_registered_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const imurig::cli::CommandExit& e) {
    return e.code();
  } catch (const std::exception& e) {
    std::cerr << "rig: error: " << e.what() << '\n';
    return 2;
  }
  return 0;
}
