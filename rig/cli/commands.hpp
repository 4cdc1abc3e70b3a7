// Sub-commands of `rig`. Each registers its options on the app and runs from its callback;
// errors are exceptions whose message names the option, file or line at fault.
//
// A command file registers itself with a static CommandRegistration, so adding a command is adding
// one rig/cli/cmd_<name>.cpp; `order` fixes where it appears in `rig --help`.
#pragma once

#include <stdexcept>

#include <CLI/CLI.hpp>

#include "rig/common/usage_error.hpp"

namespace imurig::cli {

using AddCommand = void (*)(CLI::App& app);

struct CommandRegistration {
  CommandRegistration(int order, AddCommand add);
};

// Adds every registered command to the app, in registration order.
void add_registered_commands(CLI::App& app);

/// Exit status of every command (docs/cli.md).
inline constexpr int kExitOk = 0;
inline constexpr int kExitCheckFailed = 1;  // the command ran; a check it makes failed
inline constexpr int kExitUsage = 2;        // the command line is wrong; nothing was done
inline constexpr int kExitFailed = 3;       // the command could not do its work (named on stderr)

/// A command line the command itself refuses (a value CLI11 cannot check: a `--param` without
/// '=', an option that needs another): exit status kExitUsage, like CLI11's own refusals. The
/// message names the option.
using UsageError = ::imurig::UsageError;

/// Thrown by a command that finished its work but must exit non-zero without an error message
/// (e.g. `rig compare --limits` when a limit fails: exit status 1). main() returns code().
class CommandExit {
 public:
  explicit CommandExit(int code) : code_(code) {}
  int code() const noexcept { return code_; }

 private:
  int code_;
};

}  // namespace imurig::cli
