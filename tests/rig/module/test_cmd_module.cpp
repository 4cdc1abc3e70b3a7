// `rig module --port sim: …` end to end through the built executable: the simulated module's card
// (--sim-dir) persists between invocations, so record, list, pull and delete run as separate
// commands, as at the bench.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "firmware-protocol/crc32c.hpp"

namespace {

namespace fs = std::filesystem;

struct CommandResult {
  int exit_code;
  std::string out;
};

class RigModuleCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("imurig_cmd_module_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  CommandResult rig(const std::string& args) const {
    const fs::path log = dir_ / "log.txt";
    const std::string command = std::string(IMURIG_RIG_EXE) + " module --port sim: --sim-dir " +
                                (dir_ / "sd").string() + " " + args + " > " + log.string() +
                                " 2>&1";
    const int status = std::system(command.c_str());
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    return {WEXITSTATUS(status), text.str()};
  }

  fs::path dir_;
};

TEST_F(RigModuleCli, IdentifyStatusAndConfigOfTheBootedModule) {
  const CommandResult id = rig("--format json identify");
  ASSERT_EQ(id.exit_code, 0) << id.out;
  const auto j = nlohmann::json::parse(id.out);
  EXPECT_EQ(j["protocol_version"], 2);
  EXPECT_EQ(j["bno055_chip_id"], "0xa0");  // the simulated module has booted before it answers
  EXPECT_GT(j["storage_free_bytes"].get<std::uint64_t>(), 0u);

  const CommandResult st = rig("--format json status");
  ASSERT_EQ(st.exit_code, 0) << st.out;
  const auto s = nlohmann::json::parse(st.out);
  EXPECT_EQ(s["state"], "idle");
  EXPECT_EQ(s["sensor_ok"], true);
  EXPECT_EQ(s["storage_errors"], 0);

  const CommandResult cfg = rig("--format json config");
  ASSERT_EQ(cfg.exit_code, 0) << cfg.out;
  const auto c = nlohmann::json::parse(cfg.out);
  EXPECT_EQ(c["imu_period_us"], 10'000);  // the paper's Table 1: 100 Hz, mag read at 40 Hz
  EXPECT_EQ(c["mag_period_us"], 25'000);
}

TEST_F(RigModuleCli, RecordListPullDeleteAcrossInvocations) {
  const CommandResult rec = rig("record run1 --duration 3");
  ASSERT_EQ(rec.exit_code, 0) << rec.out;
  EXPECT_NE(rec.out.find("recording 'run1' started"), std::string::npos) << rec.out;
  EXPECT_NE(rec.out.find("300 IMU samples"), std::string::npos) << rec.out;

  const CommandResult list = rig("--format json list");
  ASSERT_EQ(list.exit_code, 0) << list.out;
  const auto l = nlohmann::json::parse(list.out);
  ASSERT_EQ(l.size(), 1u);
  EXPECT_EQ(l[0]["name"], "run1");
  EXPECT_EQ(l[0]["imu_samples"], 300);
  EXPECT_EQ(l[0]["active"], false);

  const fs::path out = dir_ / "run1.imr";
  const CommandResult pull = rig("pull run1 --out " + out.string());
  ASSERT_EQ(pull.exit_code, 0) << pull.out;
  std::ifstream in(out, std::ios::binary);
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), {}};
  EXPECT_EQ(bytes.size(), l[0]["size_bytes"].get<std::size_t>());
  char crc[16];
  std::snprintf(crc, sizeof crc, "%08x", imurig::fw::crc32c(bytes));
  EXPECT_EQ(l[0]["crc32c"], std::string(crc));
  EXPECT_FALSE(fs::exists(out.string() + ".part"));

  const CommandResult missing = rig("pull nothing --out " + (dir_ / "x").string());
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.out.find("no recording named 'nothing'"), std::string::npos) << missing.out;

  const CommandResult del = rig("delete run1");
  ASSERT_EQ(del.exit_code, 0) << del.out;
  const CommandResult empty = rig("list");
  ASSERT_EQ(empty.exit_code, 0) << empty.out;
  EXPECT_NE(empty.out.find("no recordings"), std::string::npos) << empty.out;
}

TEST_F(RigModuleCli, StreamSaysTheSensorIsAliveAndStopWithoutRecordingSaysSo) {
  const CommandResult stream = rig("stream --seconds 1");
  ASSERT_EQ(stream.exit_code, 0) << stream.out;
  EXPECT_NE(stream.out.find("the sensor is alive"), std::string::npos) << stream.out;
  const CommandResult stop = rig("stop");
  ASSERT_EQ(stop.exit_code, 0) << stop.out;
  EXPECT_NE(stop.out.find("no recording was running"), std::string::npos) << stop.out;
}

TEST_F(RigModuleCli, TwelveHundredBaudIsRefusedWithTheReason) {
  const std::string command = std::string(IMURIG_RIG_EXE) +
                              " module --port 'serial:///dev/ttyACM0?baud=1200' identify > " +
                              (dir_ / "log.txt").string() + " 2>&1";
  const int status = std::system(command.c_str());
  EXPECT_NE(WEXITSTATUS(status), 0);
  std::ifstream in(dir_ / "log.txt");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("erases"), std::string::npos) << text.str();
}

}  // namespace
