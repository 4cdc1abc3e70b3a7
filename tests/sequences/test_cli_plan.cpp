// `rig plan` through the built binary: the paper's campaign, JSON output, and a failing file.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/sequences/sequence_test_support.hpp"
#include "tests/support/rig_cli.hpp"

namespace imurig::seq {
namespace {

using ::imurig::test::RigResult;
using ::imurig::test::run_rig;
using ::imurig::test::slurp;

namespace fs = std::filesystem;
using test::shipped;

TEST(CliPlan, Table4NamesEveryRunAndTheEta) {
  const RigResult r = run_rig("plan " + shipped("table4.toml").string());
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  for (const char* name :
       {"run1-18dps", "run2-36dps", "run3-90dps", "run4-180dps", "run5-270dps"}) {
    EXPECT_NE(r.out.find(name), std::string::npos) << name << "\n" << r.out;
  }
  EXPECT_NE(r.out.find("ETA 50 min 00 s (3000.0 s of recording, 5 runs"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("rotate 270 dps x 180 rev"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0 errors, 1 warning"), std::string::npos) << r.out;
}

TEST(CliPlan, JsonWithTheRigConfiguration) {
  const RigResult r =
      run_rig("plan smoke --format json --rig " + shipped("rig.example.toml").string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["campaign"]["name"], "smoke");
  ASSERT_EQ(j["runs"].size(), 1u);
  EXPECT_EQ(j["runs"][0]["name"], "smoke-90dps");
  EXPECT_DOUBLE_EQ(j["total_s"].get<double>(), 30.0);
  EXPECT_EQ(j["runs"][0]["samples"]["gyro"], 3000);
  ASSERT_EQ(j["runs"][0]["phases"].size(), 3u);
  EXPECT_DOUBLE_EQ(j["runs"][0]["phases"][1]["end_s"].get<double>(), 18.5);
  EXPECT_EQ(j["errors"], 0);
  EXPECT_EQ(j["warnings"], 1);  // the bias window; the stage limits come from rig.toml
}

TEST(CliPlan, ErrorsExitNonZeroAndNameThePlace) {
  const fs::path dir = fs::temp_directory_path() / ("rig_plan_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path bad = dir / "fast.toml";
  std::ofstream(bad) << "name = \"fast\"\n[defaults]\nrecord_length_s = 600\nrest_before_s = 100\n"
                        "[[runs]]\nname = \"too-fast\"\nrate_dps = 900\nrevolutions = 10\n";
  RigResult r = run_rig("plan " + bad.string() + " --rig " + shipped("rig.example.toml").string());
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  // Errors go to stderr; the plan (and its summary line) to stdout.
  EXPECT_NE(r.err.find(bad.string() + ":7:12: error: run 'too-fast' phase 2: rate_dps = 900 °/s "
                                      "exceeds the stage's maximum speed 720 °/s"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.out.find(":7:12: error:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("2 errors, 1 warning"), std::string::npos) << r.out;

  const fs::path broken = dir / "broken.toml";
  std::ofstream(broken) << "name = \"broken\"\n[[runs]]\nname = \"a\"\nrate_dps = = 3\n";
  r = run_rig("plan " + broken.string() + " --format json");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["errors"], 1);
  EXPECT_EQ(j["findings"][0]["line"], 4);
  EXPECT_NE(j["findings"][0]["message"].get<std::string>().find("invalid TOML"), std::string::npos);

  r = run_rig("plan " + (dir / "missing.toml").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("missing.toml: error: cannot open the file"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace imurig::seq
