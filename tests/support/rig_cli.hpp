// Runs the built `rig` (IMURIG_RIG_EXE, set by tests/CMakeLists.txt) as a user would from a
// shell, for the command-line tests: exit status, stdout and stderr.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>

namespace imurig::test {

struct RigResult {
  int exit_code = -1;
  std::string out;     // stdout
  std::string err;     // stderr
  std::string output;  // stdout, then stderr
};

/// The whole file as text; empty when it cannot be read.
inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// A scratch directory of this test process, `<tmp>/<tag>_<pid>`, created if missing.
inline std::filesystem::path scratch_dir(std::string_view tag) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    (std::string(tag) + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

/// A new directory made for the caller, `<tmp>/<tag>_XXXXXX` by mkdtemp: it never existed before,
/// so a test that removes it removes only what it made itself.
inline std::filesystem::path fresh_scratch_dir(std::string_view tag) {
  std::string pattern =
      (std::filesystem::temp_directory_path() / (std::string(tag) + "_XXXXXX")).string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    throw std::filesystem::filesystem_error("mkdtemp", pattern,
                                            std::error_code(errno, std::generic_category()));
  }
  return pattern;
}

/// `rig ARGS` through the shell (ARGS may hold redirections and quotes), standard input closed;
/// `prefix` goes before the executable (e.g. "cd DIR &&" or "timeout 20").
inline RigResult run_rig(const std::string& args, const std::string& prefix = "") {
  static int call = 0;
  const std::filesystem::path base =
      std::filesystem::temp_directory_path() /
      ("rig_cli_" + std::to_string(::getpid()) + "_" + std::to_string(++call));
  const std::string out_path = base.string() + ".out";
  const std::string err_path = base.string() + ".err";
  const std::string command = prefix + " " + std::string(IMURIG_RIG_EXE) + " " + args +
                              " < /dev/null > " + out_path + " 2> " + err_path;
  const int status = std::system(command.c_str());
  RigResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(out_path);
  r.err = slurp(err_path);
  r.output = r.out + r.err;
  std::filesystem::remove(out_path);
  std::filesystem::remove(err_path);
  return r;
}

}  // namespace imurig::test
