// The module firmware on an emulated Cortex-M3 (QEMU's mps2-an385, docs/firmware.md "The QEMU
// image"), reached through the host's real serial driver on QEMU's pty: a 30 s recording of a
// table turning at 90 °/s, downloaded and checked bit-exact; the input bursts of PROTOCOL.md §2.3
// robustness (many requests in one write, noise, an oversized frame, no delimiter) followed by a
// request that must be answered within the client's normal retries; and a whole campaign with
// `rig run --sim --module qemu`. QEMU runs on wall time: the timeouts below are generous
// liveness bounds, and the assertions are on content. Where QEMU is missing these tests fail
// with how to install it.
#include <gtest/gtest.h>

#include <fstream>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numeric>
#include <random>
#include <vector>

#include "firmware-protocol/crc32c.hpp"
#include "firmware-protocol/message_codec.hpp"
#include "rig/devices/module/download.hpp"
#include "rig/devices/module/module_client.hpp"
#include "rig/module/recording_decoder.hpp"
#include "rig/sim/qemu/qemu_module_host.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/table_profile.hpp"
#include "rig/transport/serial_stream.hpp"
#include "tests/support/rig_cli.hpp"

namespace imurig {
namespace {

using namespace std::chrono_literals;

constexpr double kTableRateRadS = 90.0 * kDegToRad;

/// QEMU with the image, the motion feed of `table`, and the real module client on UART0's pty.
struct QemuBench {
  explicit QemuBench(const sim::TableAngleSource& table,
                     rig::module::ClientOptions options = rig::module::ClientOptions{}) {
    rig::set_time_mode(rig::TimeMode::kScaledWall, 1.0);
    loop = std::make_unique<rig::EventLoop>();
    host = std::make_unique<sim::QemuModuleHost>(
        *loop, sim::make_sim_config(sim::SimProfile::kPaper).world, table, sim::QemuModuleConfig{});
    rig::SerialSettings s;
    s.path = host->qemu().link_pty();
    link = rig::open_serial(*loop, s);
    client = std::make_unique<rig::module::ModuleClient>(*loop, *link, options);
  }
  ~QemuBench() {
    client.reset();
    link->close();
    link.reset();
    host.reset();
  }

  /// Writes raw bytes to the module's link and waits until they are out.
  void write_raw(const std::vector<std::uint8_t>& bytes) {
    bool done = false;
    link->async_write(bytes, [&](const std::error_code&, std::size_t) { done = true; });
    ASSERT_TRUE(loop->run_until([&] { return done; }, rig::RigClock::now() + 30s))
        << "writing " << bytes.size() << " bytes to " << link->describe() << " did not finish";
  }

  std::unique_ptr<rig::EventLoop> loop;
  std::unique_ptr<sim::QemuModuleHost> host;
  std::unique_ptr<rig::ByteStream> link;
  std::unique_ptr<rig::module::ModuleClient> client;
};

/// Fails (never skips) where QEMU is missing, saying how to install it.
bool qemu_available() {
  if (sim::find_program("qemu-system-arm")) return true;
  ADD_FAILURE() << "qemu-system-arm not found: these tests run the firmware on QEMU's "
                << "mps2-an385; " << sim::kQemuInstallHint;
  return false;
}

double mean_of(const std::vector<TriadSample>& v, int axis) {
  double sum = 0.0;
  for (const auto& s : v) sum += s.v[axis];
  return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
}

TEST(QemuModule, RecordsThirtySecondsAndDownloadsThemBitExact) {
  if (!qemu_available()) return;
  const sim::ScriptedProfile table({sim::ProfilePhase::rotate_for(kTableRateRadS, 600.0)});
  QemuBench bench(table);
  auto& client = *bench.client;
  const auto identify = client.identify();
  ASSERT_TRUE(identify.ok()) << identify.error().message;
  EXPECT_EQ(identify->sensor.chip_id, 0xA0);

  const auto start = client.start_recording("qemu30", 30'000);
  ASSERT_TRUE(start.ok()) << start.error().message;
  // Liveness bound only: the recording ends on the module's clock after 30 s.
  bool idle = false;
  const auto deadline = rig::RigClock::now() + 90s;
  while (!idle && rig::RigClock::now() < deadline) {
    bench.loop->run_for(1s);
    const auto status = client.status();
    ASSERT_TRUE(status.ok()) << status.error().message;
    idle = status->state == fw::ModuleState::kIdle;
  }
  ASSERT_TRUE(idle) << "the 30 s recording did not end within 90 s of wall time";

  const auto list = client.list_recordings();
  ASSERT_TRUE(list.ok()) << list.error().message;
  ASSERT_EQ(list->size(), 1u);
  const fw::RecordingInfo info = list->front();
  const auto dir = test::fresh_scratch_dir("qemu_record");
  const auto out = dir / "qemu30.imr";
  const auto wall0 = std::chrono::steady_clock::now();
  const auto report = rig::module::download_recording(client, "qemu30", out);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  ASSERT_TRUE(report.ok()) << report.error().message;

  // Bit-exact: the whole file's CRC-32C computed here equals the module's listing.
  const std::string bytes = test::slurp(out);
  ASSERT_EQ(bytes.size(), info.size_bytes);
  const auto* data = reinterpret_cast<const std::uint8_t*>(bytes.data());
  EXPECT_EQ(fw::crc32c(std::span<const std::uint8_t>(data, bytes.size())), info.crc32c);

  const module::DecodedRecording rec =
      module::decode_recording(std::span<const std::uint8_t>(data, bytes.size()));
  ASSERT_TRUE(rec.has_header()) << module::describe(rec.report);
  EXPECT_EQ(rec.imu.gyr.size(), info.imu_samples);
  EXPECT_EQ(rec.imu.acc.size(), info.imu_samples);
  EXPECT_EQ(rec.imu.mag.size(), info.mag_samples);
  // Timing: strictly increasing stamps over 30 s, and every 10 ms slot either sampled or
  // reported dropped by the firmware (its own accounting, whatever the host's load did).
  ASSERT_GT(rec.imu.gyr.size(), 100u);
  for (std::size_t i = 1; i < rec.imu.gyr.size(); ++i) {
    ASSERT_GT(rec.imu.gyr[i].t_ns, rec.imu.gyr[i - 1].t_ns) << "sample " << i;
  }
  const double span_s = ns_to_s(rec.imu.gyr.back().t_ns - rec.imu.gyr.front().t_ns);
  EXPECT_GT(span_s, 29.9);
  EXPECT_LT(span_s, 30.0);
  std::uint64_t dropped = 0;
  for (const auto& e : rec.events) {
    if (e.kind == fw::rec::EventKind::kImuSamplesDropped) dropped += e.count;
  }
  EXPECT_NEAR(static_cast<double>(rec.imu.gyr.size() + dropped), 3000.0, 1.0);
  // The readings follow the fed motion: chip up on a table turning at +90 °/s reads −90 °/s on
  // gyro z (rig/sim/turntable_world.hpp), +g on accelerometer z, and the paper's field.
  EXPECT_NEAR(mean_of(rec.imu.gyr, 2), -kTableRateRadS, 0.01);
  EXPECT_NEAR(mean_of(rec.imu.acc, 2), kStandardGravity, 0.02);
  double field = 0.0;
  for (const auto& m : rec.imu.mag) field += m.v.norm();
  EXPECT_NEAR(field / static_cast<double>(rec.imu.mag.size()),
              sim::make_sim_config(sim::SimProfile::kPaper).world.b0_world_uT.norm(), 0.5);

  // Measurements, printed for docs/firmware.md (not asserted: wall-clock figures).
  bench.loop->run_for(1200ms);  // one more console stats line
  const auto& q = bench.host->qemu();
  const auto hwm = q.console_stat("stack_hwm_bytes");
  const auto stack = q.console_stat("stack_bytes");
  ASSERT_TRUE(hwm && stack) << "no stats line on the console: " << q.console();
  EXPECT_LT(*hwm, *stack) << "the stack overflowed its painted region";
  std::cout << "qemu download: " << bytes.size() << " B in " << wall_s
            << " s of wall time = " << static_cast<double>(bytes.size()) / wall_s << " B/s\n"
            << "qemu sampler: worst lateness during the record "
            << q.console_stat("rec_max_late_us").value_or(0) << " µs, " << dropped
            << " slots dropped, stack high-water " << *hwm << " of " << *stack << " B\n";
  std::filesystem::remove_all(dir);
}

/// One burst, then a Status request (§4.1's 250 ms timeout, retried). The burst is handed to the
/// pty at once, but QEMU's UART takes it a byte at a time (docs/firmware.md, "Measurements": about
/// 13–20 kB/s), so the retry budget is a generous liveness bound — 20 × 250 ms — and the assertion
/// is that the request is answered, with the right content, after the module drained the burst.
void expect_answer_after(QemuBench& bench, const std::vector<std::uint8_t>& burst,
                         const char* what) {
  bench.write_raw(burst);
  const auto t0 = std::chrono::steady_clock::now();
  const auto status = bench.client->status();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(status.ok()) << what << ": the next good request was not answered: "
                           << status.error().message;
  EXPECT_EQ(status->state, fw::ModuleState::kIdle) << what;
  EXPECT_EQ(status->sensor_errors, 0u) << what;
  std::cout << "qemu burst " << what << ": next answer after " << s * 1000.0 << " ms\n";
}

// A work directory the caller gives is used, not owned: QEMU's log and console file are written
// there and the directory, with everything else in it, outlives the module.
TEST(QemuModule, LeavesAGivenWorkDirectoryAndItsFilesInPlace) {
  if (!qemu_available()) return;
  const std::filesystem::path dir = test::fresh_scratch_dir("imurig_qemu_work");
  { std::ofstream(dir / "notes.txt") << "the user's\n"; }
  {
    sim::QemuModuleConfig config;
    config.work_dir = dir;
    const sim::QemuModule module(config);
    EXPECT_FALSE(module.link_pty().empty());
  }
  EXPECT_EQ(test::slurp(dir / "notes.txt"), "the user's\n");
  EXPECT_TRUE(std::filesystem::exists(dir / "qemu.log"));
  std::filesystem::remove(dir / "notes.txt");
  std::filesystem::remove(dir / "qemu.log");
  std::filesystem::remove(dir / "console.log");
  std::filesystem::remove(dir);
}

TEST(QemuModule, AnswersTheNextGoodRequestAfterInputBursts) {
  if (!qemu_available()) return;
  const sim::ScriptedProfile table({sim::ProfilePhase::rest(600.0)});
  rig::module::ClientOptions options;
  options.answer_timeout = 250ms;
  options.max_retries = 20;
  QemuBench bench(table, options);
  ASSERT_TRUE(bench.client->identify().ok());

  std::vector<std::uint8_t> statuses;  // 24 Status requests in one write
  for (std::uint16_t id = 40000; id < 40024; ++id) {
    std::array<std::uint8_t, 64> frame{};
    const std::size_t n = fw::encode_message(fw::StatusRequest{}, id, frame);
    statuses.insert(statuses.end(), frame.begin(), frame.begin() + static_cast<long>(n));
  }
  const std::uint64_t frames_before = bench.client->stats().frames_received;
  expect_answer_after(bench, statuses, "24 Status requests in one write");
  // Every one of the 24 was answered (in order, so before the client's own request).
  EXPECT_GE(bench.client->stats().frames_received - frames_before, 25u);

  std::mt19937 rng(1);
  std::vector<std::uint8_t> noise(4096);
  for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
  expect_answer_after(bench, noise, "4 kB of noise");

  std::vector<std::uint8_t> oversized(5000);
  for (std::size_t i = 0; i < oversized.size(); ++i) {
    oversized[i] = static_cast<std::uint8_t>(1 + i % 255);
  }
  oversized.push_back(0x00);
  expect_answer_after(bench, oversized, "a 5 kB oversized frame");

  std::vector<std::uint8_t> endless(9000);
  for (auto& b : endless) b = static_cast<std::uint8_t>(1 + rng() % 255);
  expect_answer_after(bench, endless, "9 kB without a delimiter");
}

TEST(QemuModule, RunsTheSmokeCampaignWithTheSimulatedStage) {
  if (!qemu_available()) return;
  const auto dir = test::fresh_scratch_dir("qemu_campaign");
  const auto db = dir / "rig.db";
  const test::RigResult r =
      test::run_rig("run smoke --sim --module qemu --quiet --db " + db.string(), "timeout 300");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.out.find("complete"), std::string::npos) << r.output;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace imurig
