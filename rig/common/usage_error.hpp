// A command line that names something wrong (an option value no command can use, a metric that
// does not exist): `rig` exits with status 2 (docs/cli.md) and prints the message, which names the
// option. Thrown by the CLI itself and by the layers below it when the value came from the
// command line (rig/results: an unknown metric name in --metric or --where). Errors in files
// (a limits file, a recording) are not usage errors: they exit 3.
#pragma once

#include <stdexcept>

namespace imurig {

class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

}  // namespace imurig
