// Helpers of the bad-input suite (docs/robustness.md): the built `rig` run in a shell with its
// exit code, stdout and stderr; a temporary directory per test; and snapshots of a directory tree
// to prove that nothing the user owned was removed or changed.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/rig_cli.hpp"

namespace imurig::robustness_test {

namespace fs = std::filesystem;

using ::imurig::test::RigResult;
using ::imurig::test::run_rig;
using ::imurig::test::slurp;

inline void write_all(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

/// The scratch directories of this process, removed when the tests end (kept when the variable
/// IMURIG_KEEP_TEST_DIRS is set, for a look after a failure).
inline std::vector<fs::path>& scratch_dirs() {
  static std::vector<fs::path> dirs;
  return dirs;
}

class ScratchDirCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    if (std::getenv("IMURIG_KEEP_TEST_DIRS") != nullptr) return;
    for (const fs::path& d : scratch_dirs()) {
      std::error_code ec;
      fs::remove_all(d, ec);
    }
  }
};

inline ::testing::Environment* const kScratchDirCleanup =
    ::testing::AddGlobalTestEnvironment(new ScratchDirCleanup);

/// A fresh, empty directory for one test, made by mkdtemp: only directories made here are removed
/// when the tests end.
inline fs::path scratch_dir(const std::string& tag) {
  const fs::path d = ::imurig::test::fresh_scratch_dir("imurig_robust_" + tag);
  scratch_dirs().push_back(d);
  return d;
}

/// Every regular file below `dir` (relative path → content): compare before and after.
inline std::map<std::string, std::string> tree_of(const fs::path& dir) {
  std::map<std::string, std::string> files;
  if (!fs::exists(dir)) return files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).generic_string()] = slurp(e);
  }
  return files;
}

/// Every file of `before` is still there with the same content.
inline void expect_all_survive(const std::map<std::string, std::string>& before,
                               const fs::path& dir) {
  const auto after = tree_of(dir);
  for (const auto& [name, content] : before) {
    const auto it = after.find(name);
    ASSERT_NE(it, after.end()) << name << " was removed from " << dir;
    EXPECT_EQ(it->second, content) << name << " was changed in " << dir;
  }
}

inline bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// The file of the committed corpus (tests/data/robustness/).
inline fs::path corpus(const std::string& name) {
  return fs::path(IMURIG_TEST_DATA_DIR) / "robustness" / name;
}

/// A database with the shipped smoke campaign run once on the simulated rig (one run, analysed),
/// made on first use and shared by the tests of this process. Tests must not write to it.
inline const fs::path& smoke_database() {
  static const fs::path db = [] {
    const fs::path dir = scratch_dir("smoke_db");
    const fs::path file = dir / "smoke.db";
    const RigResult r = run_rig("run smoke --sim --quiet --threads 1 --db " + file.string());
    if (r.exit_code != 0) ADD_FAILURE() << "rig run smoke failed: " << r.out << r.err;
    return file;
  }();
  return db;
}

}  // namespace imurig::robustness_test
