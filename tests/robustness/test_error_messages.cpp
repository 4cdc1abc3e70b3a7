// Unclear errors (docs/robustness.md, cases 71–77): errors say what is wrong and where. A
// database in a read-only directory is read without writing; the initialisation's errors name the
// input file; a truncated key gets the key it truncates; `rig plan` prints its errors on stderr.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include "tests/robustness/robustness_support.hpp"

namespace imurig::robustness_test {
namespace {

// ARGS run with `dir` mounted read-only in a private mount namespace (root in a container, as
// CI runs: `unshare -m`); empty when the machine does not allow it.
std::optional<RigResult> run_rig_read_only(const fs::path& dir, const std::string& args) {
  if (std::system("unshare -m true > /dev/null 2>&1") != 0) return std::nullopt;
  const std::string d = dir.string();
  // The executable becomes the shell's $0 and the arguments its "$@".
  return run_rig(args, "unshare -m sh -c 'mount --bind " + d + " " + d +
                           " && mount -o remount,bind,ro " + d + " && exec \"$0\" \"$@\"'");
}

TEST(ErrorMessages, ADatabaseInAReadOnlyDirectoryCanBeQueried) {
  const fs::path dir = scratch_dir("ro_db");
  fs::copy_file(smoke_database(), dir / "rig.db");
  const std::string db = " --db " + (dir / "rig.db").string();
  for (const std::string cmd : {"query runs", "status", "db check"}) {
    const auto r = run_rig_read_only(dir, cmd + db);
    if (!r) GTEST_SKIP() << "no private mount namespace (unshare -m) on this machine";
    EXPECT_EQ(r->exit_code, 0) << cmd << ": " << r->out << r->err;
    EXPECT_FALSE(contains(r->err, "readonly")) << cmd << r->err;
  }
  EXPECT_EQ(tree_of(dir).size(), 1u);  // nothing written beside it, not even -wal or -shm
}

TEST(ErrorMessages, ReadOnlyCommandsDoNotWriteTheDatabase) {
  const fs::path dir = scratch_dir("ro_untouched");
  fs::copy_file(smoke_database(), dir / "rig.db");
  const std::string before = slurp(dir / "rig.db");
  const std::string db = " --db " + (dir / "rig.db").string();
  for (const std::string cmd : {"query runs", "query results", "status"}) {
    const RigResult r = run_rig(cmd + db);
    EXPECT_NE(r.exit_code, 139) << cmd;
  }
  EXPECT_EQ(run_rig("export run last --out " + (dir / "e").string() + db).exit_code, 0);
  EXPECT_EQ(slurp(dir / "rig.db"), before);
}

TEST(ErrorMessages, InitialisationErrorsNameTheInputFile) {
  const fs::path dir = scratch_dir("estimate_errors");
  for (const char* name : {"one_acc_sample.csv", "zero_acc.csv"}) {
    const RigResult r = run_rig("estimate --estimator eskf --input " + corpus(name).string() +
                                " --output " + (dir / "q.csv").string());
    EXPECT_EQ(r.exit_code, 3) << name << r.out << r.err;
    EXPECT_TRUE(contains(r.err, "rig: error: " + corpus(name).string() + ": ")) << name << r.err;
  }
}

TEST(ErrorMessages, ATruncatedKeySuggestsTheKeyItTruncates) {
  const RigResult r = run_rig("plan " + corpus("unknown_rate.toml").string());
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "unknown key 'rate'")) << r.err;
  EXPECT_TRUE(contains(r.err, "(did you mean 'rate_dps'?)")) << r.err;
  EXPECT_FALSE(contains(r.err, "'name'?")) << r.err;
}

TEST(ErrorMessages, PlanPrintsErrorsOnStderr) {
  const RigResult r = run_rig("plan " + corpus("unknown_rate.toml").string());
  EXPECT_TRUE(contains(r.err, corpus("unknown_rate.toml").string() + ":11:1: error: ")) << r.err;
  EXPECT_FALSE(contains(r.out, "error: ")) << r.out;
}

}  // namespace
}  // namespace imurig::robustness_test
