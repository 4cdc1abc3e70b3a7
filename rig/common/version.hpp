// The program's identity: one version (CMake's project(VERSION)), the git commit it was built
// from and the compiler. `rig --version` prints it; program_version() is the string stored with
// every campaign, truth, calibration and analysis, so a result names the code that made it.
#pragma once

#include <string>
#include <string_view>

namespace imurig {

/// "0.1.0".
std::string_view version();

/// The short commit hash ("+dirty" when tracked files had changes), or "" when built from a
/// source tree that is not a git checkout.
std::string_view git_commit();

/// "GNU 12.2.0", "Clang 14.0.6".
std::string_view compiler();

/// "imurig 0.1.0 (3f2a9c1d07e2)", or "imurig 0.1.0" without a commit.
std::string program_version();

/// What `rig --version` prints: program_version(), then the compiler and build type.
std::string version_report();

}  // namespace imurig
