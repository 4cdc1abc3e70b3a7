// `--log-level` and `--trace FILE` on a short simulated campaign: the trace holds every Zaber line
// and module frame both ways as JSON lines whose hex is the bytes, and the log level filters
// stderr.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/support/rig_cli.hpp"

namespace imurig::test {
namespace {

namespace fs = std::filesystem;

std::string hex_text(const std::string& bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  for (unsigned char c : bytes) {
    out += kDigits[c >> 4];
    out += kDigits[c & 0xF];
  }
  return out;
}

class CliTrace : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = fresh_scratch_dir("imurig_cli_trace"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(CliTrace, SimulatedRunTracesEveryZaberLineAndModuleFrameBothWays) {
  const fs::path trace = dir_ / "wire.jsonl";
  const RigResult r = run_rig("run smoke --sim --seed 3 --db " + (dir_ / "r.db").string() +
                              " --trace " + trace.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;

  std::istringstream lines(slurp(trace));
  std::map<std::string, int> count;  // "device dir"
  double last_t = -1.0;
  std::string line;
  int records = 0;
  while (std::getline(lines, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);  // every line is one JSON object
    ++records;
    ASSERT_TRUE(j.contains("t_rig_s") && j.contains("wall") && j.contains("hex")) << line;
    const std::string device = j.at("device");
    const std::string dir = j.at("dir");
    ASSERT_TRUE(dir == "tx" || dir == "rx") << line;
    ++count[device + " " + dir];
    if (device == "module" && dir == "tx") {
      // A frame as sent: COBS bytes ending in the 0x00 delimiter.
      const std::string hex = j.at("hex");
      EXPECT_EQ(hex.substr(hex.size() - 2), "00") << line;
      EXPECT_NE(j.at("type"), "unreadable") << line;
    }
    if (device == "zaber") {
      const std::string text = j.at("text");
      // The raw bytes are the line as sent or received (with its terminator).
      EXPECT_EQ(j.at("hex").get<std::string>().substr(0, 2 * text.size()), hex_text(text)) << line;
      if (dir == "tx") {
        EXPECT_EQ(text.front(), '/') << line;
      } else if (j.at("type") != "noise") {
        EXPECT_NE(std::string("@#!").find(text.front()), std::string::npos) << line;
      }
    }
    const double t = j.at("t_rig_s");
    EXPECT_GE(t, last_t) << "rig time goes back at record " << records;
    last_t = t;
  }
  EXPECT_GT(count["zaber tx"], 5);
  // The module's requests and answers: identify, configure, record, stop, list, read blocks.
  EXPECT_GT(count["module tx"], 5);
  EXPECT_GE(count["module rx"], count["module tx"]);
  // Every command is answered: at least as many lines come back as went out.
  EXPECT_GE(count["zaber rx"], count["zaber tx"]);
}

TEST_F(CliTrace, LogLevelFiltersDiagnosticsAndRejectsUnknownLevels) {
  const std::string db = (dir_ / "r.db").string();
  const RigResult quiet = run_rig("run smoke --sim --seed 3 --db " + db + " --log-level error");
  ASSERT_EQ(quiet.exit_code, 0) << quiet.output;
  EXPECT_EQ(quiet.err.find("rig: trace:"), std::string::npos);

  const RigResult loud =
      run_rig("--log-level trace run smoke --sim --seed 4 --db " + (dir_ / "r2.db").string());
  ASSERT_EQ(loud.exit_code, 0) << loud.output;
  EXPECT_NE(loud.err.find("rig: trace: zaber tx"), std::string::npos) << loud.err.substr(0, 2000);

  const RigResult bad = run_rig("plan smoke --log-level chatty");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("--log-level"), std::string::npos) << bad.output;
}

TEST_F(CliTrace, UnwritableTraceFileIsAnErrorNamingIt) {
  const RigResult r = run_rig("plan smoke --trace " + (dir_ / "no" / "such" / "t.jsonl").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("t.jsonl"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace imurig::test
