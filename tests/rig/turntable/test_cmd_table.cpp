// `rig table` end to end through the built binary, on the in-process simulated stage (sim:).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace imurig {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int exit_code;
  std::string output;  // stdout and stderr
};

CliRun rig_table(const std::string& args) {
  const fs::path log = fs::temp_directory_path() / ("rig_table_test_" + std::to_string(::getpid()));
  const std::string command =
      std::string(IMURIG_RIG_EXE) + " table " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  fs::remove(log);
  return {WEXITSTATUS(status), text.str()};
}

TEST(CmdTable, IdentifiesTheSimulatedStage) {
  const CliRun r = rig_table("--port sim: identify");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("device id      60001"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1536000 microsteps/turn"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("max rate       360.000 °/s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("WR (no reference position"), std::string::npos) << r.output;
}

TEST(CmdTable, PrintsRecordsInEveryOutputFormat) {
  // The simulated stage prints nothing on stderr, so the output is the records alone.
  const CliRun json = rig_table("--port sim: --format json identify");
  ASSERT_EQ(json.exit_code, 0) << json.output;
  EXPECT_NE(json.output.find("\"device_id\": \"60001\""), std::string::npos) << json.output;
  EXPECT_NE(json.output.find("\"microsteps_per_revolution\": 1536000"), std::string::npos)
      << json.output;
  const CliRun turn = rig_table("--port sim: --format jsonl turn 1 --rate 90");
  ASSERT_EQ(turn.exit_code, 0) << turn.output;
  EXPECT_EQ(std::count(turn.output.begin(), turn.output.end(), '\n'), 1) << turn.output;
  EXPECT_NE(turn.output.find("\"on_target\":true"), std::string::npos) << turn.output;
  const CliRun csv = rig_table("--port sim: --format csv pos");
  ASSERT_EQ(csv.exit_code, 0) << csv.output;
  EXPECT_EQ(csv.output.substr(0, csv.output.find('\n')),
            "degrees,microsteps,t_s,uncertainty_ms,busy,warning")
      << csv.output;
}

TEST(CmdTable, TurnsExactRevolutionsAndHomes) {
  CliRun r = rig_table("--port 'sim:zaber?power_up_deg=30' turn 3 --rate -180");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("-4608000 microsteps, exactly on target"), std::string::npos) << r.output;
  r = rig_table("--port 'sim:zaber?power_up_deg=30' home");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("homed: 0.000000° (0 microsteps)"), std::string::npos) << r.output;
  r = rig_table("--port sim: rate 45 --duration 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("ran 2.000 s at 45.000 °/s"), std::string::npos) << r.output;
}

TEST(CmdTable, ReportsLimitsFaultsAndBadOptions) {
  CliRun r = rig_table("--port 'sim:zaber?maxspeed_dps=270' rate 300");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.output.find("exceeds the stage's maxspeed 270.000 °/s"), std::string::npos)
      << r.output;
  r = rig_table("--port 'sim:zaber?stall_at_s=1' turn 2 --rate 90");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.output.find("stall detected"), std::string::npos) << r.output;
  // A wrong --port is a wrong command line: exit 2, as CLI11's own refusals (docs/cli.md).
  r = rig_table("--port 'sim:zaber?bogus=1' pos");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("option 'bogus' unknown"), std::string::npos) << r.output;
  r = rig_table("--port sim:module pos");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("not a turntable simulator"), std::string::npos) << r.output;
}

TEST(CmdTable, TakesTheStageFromTheRigConfigurationFile) {
  const fs::path config =
      fs::temp_directory_path() / ("rig_table_config_" + std::to_string(::getpid()) + ".yaml");
  {
    std::ofstream out(config);
    out << "turntable:\n  port: sim:zaber\n  degrees_per_microstep: 0.00046875\n";
  }
  CliRun r = rig_table("--config " + config.string() + " identify");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("768000 microsteps/turn"), std::string::npos) << r.output;
  // An option on the command line overrides the file.
  r = rig_table("--config " + config.string() + " --deg-per-microstep 0.000234375 identify");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("1536000 microsteps/turn"), std::string::npos) << r.output;
  fs::remove(config);
  r = rig_table("--config /nonexistent/rig.yaml pos");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.output.find("/nonexistent/rig.yaml: cannot open"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace imurig
