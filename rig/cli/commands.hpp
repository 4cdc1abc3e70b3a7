// Sub-commands of `rig`. Each registers its options on the app and runs from its callback;
// errors are exceptions whose message names the option, file or line at fault.
#pragma once

#include <CLI/CLI.hpp>

namespace imurig::cli {

void add_simulate_command(CLI::App& app);
void add_estimate_command(CLI::App& app);

}  // namespace imurig::cli
