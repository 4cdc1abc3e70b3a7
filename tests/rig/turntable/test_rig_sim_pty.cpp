// The real driver over a real serial path: `rig sim` in a separate process serves the simulated
// stage on a pseudo-terminal, on scaled wall time, and the driver (and `rig table`) open the
// printed serial URL exactly as at the lab bench (docs/turntable.md, "`rig sim`": the integration
// test on scaled time).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "rig/devices/turntable/zaber_driver.hpp"
#include "rig/transport/connection_string.hpp"
#include "rig/transport/serial_stream.hpp"

extern char** environ;

namespace imurig::rig {
namespace {

using namespace std::chrono_literals;

constexpr double kTimeScale = 10.0;
constexpr std::int64_t kPtyMicrostepsPerTurn = 1536000;

// A child process whose stdout we read. The wall-clock limit only keeps a broken child from
// hanging the suite; nothing is asserted about how long anything takes.
class Child {
 public:
  explicit Child(const std::vector<std::string>& args) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe failed");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int rc = posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(fds[1]);
    out_ = fds[0];
    if (rc != 0) {
      pid_ = -1;
      throw std::runtime_error("posix_spawn " + args[0] + " failed");
    }
  }
  ~Child() {
    terminate();
    if (out_ >= 0) ::close(out_);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  // The next line of output, or "" at end of file / after `limit` of wall time.
  std::string read_line(std::chrono::milliseconds limit = 30s) {
    const auto give_up = std::chrono::steady_clock::now() + limit;
    for (;;) {
      if (const auto nl = buffer_.find('\n'); nl != std::string::npos) {
        std::string line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        return line;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          give_up - std::chrono::steady_clock::now());
      if (left <= 0ms) return "";
      pollfd p{out_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char chunk[256];
      const ssize_t n = ::read(out_, chunk, sizeof chunk);
      if (n <= 0) return "";
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }

  // SIGTERM and wait; returns the exit status.
  int terminate() {
    if (pid_ < 0) return status_;
    ::kill(pid_, SIGTERM);
    ::waitpid(pid_, &status_, 0);
    pid_ = -1;
    return status_;
  }

 private:
  pid_t pid_ = -1;
  int out_ = -1;
  int status_ = 0;
  std::string buffer_;
};

// Reads `rig sim`'s banner up to `ready` and returns the serial URL of `device` (turntable,
// module).
std::string banner_url(Child& sim, const std::string& device) {
  std::string url;
  for (std::string line = sim.read_line(); !line.empty(); line = sim.read_line()) {
    if (line.rfind(device + " serial:", 0) == 0) url = line.substr(device.size() + 1);
    if (line == "ready") break;
  }
  return url;
}

std::string run_rig_command(const std::string& command, const std::string& args) {
  const std::string log = "/tmp/rig_sim_pty_test_" + std::to_string(::getpid());
  const std::string cmd =
      std::string(IMURIG_RIG_EXE) + " " + command + " " + args + " > " + log + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::string text;
  if (FILE* f = std::fopen(log.c_str(), "r")) {
    char buf[512];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
    std::fclose(f);
  }
  std::remove(log.c_str());
  return "exit " + std::to_string(WEXITSTATUS(status)) + "\n" + text;
}

std::string run_rig_table(const std::string& args) {
  return run_rig_command("table", args);
}

TEST(RigSimOverPty, DriverTurnsExactlyStopsOnAStallAndRecoversOnlyWhenCleared) {
  Child sim({IMURIG_RIG_EXE, "sim", "--time-scale", "10", "--seed", "5", "--stall-at-deg", "540"});
  const std::string url = banner_url(sim, "turntable");
  ASSERT_EQ(url.rfind("serial:///dev/pts/", 0), 0u) << "banner: '" << url << "'";

  {
    // A second process, the CLI, over the same path: identify needs no motion.
    const std::string out = run_rig_table("--port '" + url + "' --time-scale 10 identify");
    EXPECT_EQ(out.rfind("exit 0", 0), 0u) << out;
    EXPECT_NE(out.find("device id      60001"), std::string::npos) << out;
    EXPECT_NE(out.find("homed          no"), std::string::npos) << out;
  }

  set_time_mode(TimeMode::kScaledWall, kTimeScale);
  {
    EventLoop loop;
    auto stream = open_serial(loop, serial_settings(parse_connection_string(url)));
    zaber::DriverConfig config;
    config.reply_timeout = 2s;  // rig time: 200 ms of wall time on a loaded CI machine
    zaber::ZaberDriver driver(loop, *stream, config);
    WaitOptions wait;
    wait.timeout = 120s;

    const auto id = driver.identify();
    ASSERT_TRUE(id.ok()) << id.error().message;
    EXPECT_FALSE(id->homed);
    EXPECT_EQ(id->microsteps_per_revolution, kPtyMicrostepsPerTurn);
    ASSERT_TRUE(driver.home(wait).ok());

    // A Table 4 phase in revolutions ends exactly on whole turns, over the real serial path.
    const auto start = driver.position();
    ASSERT_TRUE(start.ok()) << start.error().message;
    ASSERT_TRUE(driver.move_revolutions(1.0, 180.0).ok());
    std::size_t samples = 0;
    wait.on_sample = [&](const PositionReading&) { ++samples; };
    const auto end = driver.wait_until_idle(wait);
    ASSERT_TRUE(end.ok()) << end.error().message;
    EXPECT_EQ(end->microsteps, start->microsteps + kPtyMicrostepsPerTurn);
    EXPECT_GT(samples, 10u);

    // The next turn passes 540°: the stage stalls, the poll reports it, the run is stopped.
    ASSERT_TRUE(driver.move_revolutions(1.0, 180.0).ok());
    const auto stalled = driver.wait_until_idle(wait);
    ASSERT_FALSE(stalled.ok());
    EXPECT_EQ(stalled.code(), TurntableErrc::kStalled) << stalled.error().message;
    const auto refused = driver.move_velocity(10.0);
    ASSERT_FALSE(refused.ok());
    EXPECT_EQ(refused.code(), TurntableErrc::kStalled);
    const auto where = driver.position();
    ASSERT_TRUE(where.ok());
    // On scaled wall time the stall fires when the simulator's timer handler runs: a few ms of
    // wall time late on a loaded machine, i.e. some degrees past 540 at 180 °/s × scale 10.
    // (On virtual time it is exact: ZaberDriver.StallAtAnAngleStopsTheRun.)
    EXPECT_GE(where->degrees, 540.0);
    EXPECT_LT(where->degrees, 570.0);
    const auto still = driver.position();
    ASSERT_TRUE(still.ok());
    EXPECT_EQ(still->microsteps, where->microsteps);  // the axis stopped itself and stays put

    // Recovery only when told to.
    ASSERT_TRUE(driver.clear_warnings().ok());
    ASSERT_TRUE(driver.move_revolutions(1.0, -180.0).ok());
    const auto back = driver.wait_until_idle(wait);
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(back->microsteps, where->microsteps - kPtyMicrostepsPerTurn);
  }
  set_time_mode(TimeMode::kVirtual);

  EXPECT_EQ(sim.terminate(), 0);
}

// The module half of `rig sim`: the real module client in another process, over the module's
// pty, records while the stage stands, and the download arrives CRC-verified. Scaled wall time at
// scale 1 (the client has no --time-scale): the recording lasts 1 s of wall time.
TEST(RigSimOverPty, ModuleRecordsAndDownloadsOverItsOwnPty) {
  const std::string sd = "/tmp/rig_sim_pty_sd_" + std::to_string(::getpid());
  std::filesystem::remove_all(sd);
  Child sim({IMURIG_RIG_EXE, "sim", "--seed", "7", "--sd-dir", sd.c_str()});
  const std::string url = banner_url(sim, "module");
  ASSERT_EQ(url.rfind("serial:///dev/pts/", 0), 0u) << "banner: '" << url << "'";
  const std::string port = "--port '" + url + "' ";

  const std::string id = run_rig_command("module", port + "identify");
  EXPECT_EQ(id.rfind("exit 0", 0), 0u) << id;
  EXPECT_NE(id.find("protocol_version       2"), std::string::npos) << id;
  EXPECT_NE(id.find("bno055_chip_id         0xa0"), std::string::npos) << id;

  const std::string rec = run_rig_command("module", port + "record pty1 --duration 1");
  ASSERT_EQ(rec.rfind("exit 0", 0), 0u) << rec;
  std::string status;
  for (int i = 0; i < 100; ++i) {  // until the module says the recording is closed
    status = run_rig_command("module", port + "status");
    if (status.find("state                  idle") != std::string::npos) break;
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_NE(status.find("state                  idle"), std::string::npos) << status;

  const std::string out = sd + "/pty1.imr";
  const std::string pull = run_rig_command("module", port + "pull pty1 --out " + out);
  EXPECT_EQ(pull.rfind("exit 0", 0), 0u) << pull;
  EXPECT_NE(pull.find("verified"), std::string::npos) << pull;
  EXPECT_GT(std::filesystem::file_size(out), 512u);

  EXPECT_EQ(sim.terminate(), 0);
  std::filesystem::remove_all(sd);
}

// `rig run smoke.toml` over ptys against `rig sim` in a separate process, scaled time: the whole
// campaign through the real serial path (Asio serial ports on pty slaves), with the rig
// configuration naming the ports as at the bench.
TEST(RigSimOverPty, SmokeCampaignRunsOverRealSerialPorts) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / "imurig_pty_campaign";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  Child sim({IMURIG_RIG_EXE, "sim", "--time-scale", "20", "--seed", "3", "--sd-dir",
             (dir / "sd").string()});
  std::string table_url, module_url;
  for (std::string line = sim.read_line(); !line.empty(); line = sim.read_line()) {
    if (line.rfind("turntable serial:", 0) == 0) table_url = line.substr(10);
    if (line.rfind("module serial:", 0) == 0) module_url = line.substr(7);
    if (line == "ready") break;
  }
  ASSERT_FALSE(table_url.empty());
  ASSERT_FALSE(module_url.empty());
  {
    std::ofstream rig_toml(dir / "rig.toml");
    rig_toml << "[turntable]\nport = \"" << table_url << "\"\n[module]\nport = \"" << module_url
             << "\"\n";
  }
  const std::string out = run_rig_command("run", "smoke --rig " + (dir / "rig.toml").string() +
                                                     " --time-scale 20 --quiet --threads 1 --db " +
                                                     (dir / "rig.db").string());
  EXPECT_EQ(out.rfind("exit 0", 0), 0u) << out;
  EXPECT_NE(out.find("complete"), std::string::npos) << out;
  EXPECT_NE(out.find("eskf-lever"), std::string::npos) << out;
  const std::string status = run_rig_command("status", "--db " + (dir / "rig.db").string());
  EXPECT_NE(status.find("smoke"), std::string::npos) << status;
  EXPECT_NE(status.find("complete"), std::string::npos) << status;
}

}  // namespace
}  // namespace imurig::rig
