// The Zaber driver against the in-process simulated stage (docs/turntable.md, "Benchmarks"):
//  - BM_ZaberRoundTripVirtual: wall time per command round trip (`get pos`) on virtual time,
//    unpaced: the cost of the codec, driver and simulator themselves (median and p99 counters).
//  - BM_ZaberRoundTripPaced115200: the same round trip with the pipe paced at 115200 baud; the
//    counters are rig-time latency (request start to reply), what a serial line costs.
//  - BM_ZaberRoundTripPty: the same round trip over a real pseudo-terminal on scaled wall time
//    (scale 1): the driver opens the slave through SerialStream, the stage serves the master on
//    the same io_context; wall-time latency (median and p99), what the kernel's tty layer costs.
//  - BM_ZaberPolling50HzIdleFraction: a rotation on scaled wall time (scale 1) polled at 50 Hz
//    while another handler on the same io_context ticks at 1 kHz: the share of wall time the loop
//    spends waiting (1 − thread CPU time / wall time) and how late the other handler ran.
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <memory>
#include <stdexcept>
#include <vector>

#include "rig/devices/turntable/zaber_driver.hpp"
#include "rig/sim/line_noise_stream.hpp"
#include "rig/sim/zaber_stage_sim.hpp"
#include "rig/transport/memory_pipe.hpp"
#include "rig/transport/pty_pair.hpp"
#include "rig/transport/serial_stream.hpp"

namespace {

using namespace imurig;
using namespace std::chrono_literals;

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

struct Setup {
  explicit Setup(double baud) {
    rig::PipeConfig c;
    c.baud = baud;
    c.name = "zaber";
    pipe = std::make_unique<rig::MemoryPipe>(loop, c);
    host = pipe->host_end();
    stage = std::make_unique<sim::ZaberStageSim>(loop, pipe->device_end(), sim::ZaberStageConfig{});
    driver = std::make_unique<rig::zaber::ZaberDriver>(loop, *host);
    if (!driver->identify()) throw std::runtime_error("identify failed");
  }
  rig::EventLoop loop;
  std::unique_ptr<rig::MemoryPipe> pipe;
  std::unique_ptr<rig::ByteStream> host;
  std::unique_ptr<sim::ZaberStageSim> stage;
  std::unique_ptr<rig::zaber::ZaberDriver> driver;
};

void BM_ZaberRoundTripVirtual(benchmark::State& state) {
  rig::set_time_mode(rig::TimeMode::kVirtual);
  Setup s(0.0);
  std::vector<double> wall_us;
  wall_us.reserve(1 << 16);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto r = s.driver->position();
    const auto t1 = std::chrono::steady_clock::now();
    if (!r) state.SkipWithError(r.error().message.c_str());
    benchmark::DoNotOptimize(r);
    wall_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  state.counters["median_wall_us"] = quantile(wall_us, 0.5);
  state.counters["p99_wall_us"] = quantile(wall_us, 0.99);
}
BENCHMARK(BM_ZaberRoundTripVirtual)->Unit(benchmark::kMicrosecond);

void BM_ZaberRoundTripPaced115200(benchmark::State& state) {
  rig::set_time_mode(rig::TimeMode::kVirtual);
  Setup s(115200.0);
  // A rotation runs meanwhile, so the replies carry growing positions (longer lines).
  if (!s.driver->move_velocity(180.0)) state.SkipWithError("move vel failed");
  std::vector<double> rig_us;
  std::vector<double> wall_us;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto r = s.driver->position();
    const auto t1 = std::chrono::steady_clock::now();
    if (!r) state.SkipWithError(r.error().message.c_str());
    rig_us.push_back(2.0 * std::chrono::duration<double, std::micro>(r->uncertainty).count());
    wall_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  state.counters["median_rig_us"] = quantile(rig_us, 0.5);
  state.counters["p99_rig_us"] = quantile(rig_us, 0.99);
  state.counters["median_wall_us"] = quantile(wall_us, 0.5);
}
BENCHMARK(BM_ZaberRoundTripPaced115200)->Unit(benchmark::kMicrosecond);

void BM_ZaberRoundTripPty(benchmark::State& state) {
  rig::set_time_mode(rig::TimeMode::kScaledWall, 1.0);
  rig::EventLoop loop;
  rig::PtyPair pty(loop);
  sim::ZaberStageSim stage(
      loop,
      std::make_unique<sim::LineNoiseStream>(pty.master(), rig::LineFaults{}, rig::LineFaults{}, 1),
      sim::ZaberStageConfig{});
  rig::SerialSettings settings;
  settings.path = pty.slave_path();
  auto port = rig::open_serial(loop, settings);
  rig::zaber::ZaberDriver driver(loop, *port);
  if (!driver.identify()) state.SkipWithError("identify over the pty failed");
  std::vector<double> wall_us;
  wall_us.reserve(1 << 16);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto r = driver.position();
    const auto t1 = std::chrono::steady_clock::now();
    if (!r) state.SkipWithError(r.error().message.c_str());
    benchmark::DoNotOptimize(r);
    wall_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  state.counters["median_wall_us"] = quantile(wall_us, 0.5);
  state.counters["p99_wall_us"] = quantile(wall_us, 0.99);
  state.counters["timeouts"] = static_cast<double>(driver.stats().timeouts);
}
BENCHMARK(BM_ZaberRoundTripPty)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_ZaberPolling50HzIdleFraction(benchmark::State& state) {
  for (auto _ : state) {
    rig::set_time_mode(rig::TimeMode::kScaledWall, 1.0);
    Setup s(115200.0);
    if (!s.driver->set_acceleration(180.0)) state.SkipWithError("set accel failed");
    // Other work on the same io_context: a 1 kHz tick that notes how late it runs.
    rig::Timer tick(s.loop);
    std::vector<double> late_us;
    bool ticking = true;
    auto due = rig::RigClock::now() + 1ms;
    std::function<void(const boost::system::error_code&)> on_tick;
    on_tick = [&](const boost::system::error_code& ec) {
      if (ec || !ticking) return;
      late_us.push_back(
          std::chrono::duration<double, std::micro>(rig::RigClock::now() - due).count());
      due += 1ms;
      tick.expires_at(due);
      tick.async_wait(on_tick);
    };
    tick.expires_at(due);
    tick.async_wait(on_tick);
    std::size_t polls = 0;
    rig::WaitOptions wait;
    wait.on_sample = [&](const rig::PositionReading&) { ++polls; };
    const double cpu0 = thread_cpu_s();
    const auto wall0 = std::chrono::steady_clock::now();
    // Half a turn at 90 °/s: 2.5 s with the ramps.
    if (!s.driver->move_revolutions(0.5, 90.0)) state.SkipWithError("move failed");
    auto end = s.driver->wait_until_idle(wait);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    const double cpu = thread_cpu_s() - cpu0;
    ticking = false;
    tick.cancel();
    s.loop.poll();
    if (!end) state.SkipWithError(end.error().message.c_str());
    state.counters["idle_fraction"] = 1.0 - cpu / wall;
    state.counters["polls_per_s"] = static_cast<double>(polls) / wall;
    state.counters["tick_late_p50_us"] = quantile(late_us, 0.5);
    state.counters["tick_late_p99_us"] = quantile(late_us, 0.99);
    state.counters["tick_late_max_us"] = quantile(late_us, 1.0);
    state.counters["ticks_per_s"] = static_cast<double>(late_us.size()) / wall;
  }
}
BENCHMARK(BM_ZaberPolling50HzIdleFraction)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
