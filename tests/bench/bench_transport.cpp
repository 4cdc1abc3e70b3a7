// Command-size round trips (16–64 bytes, a Zaber command or a protocol request) through the real
// serial path: SerialStream on a pty slave, an echo peer on the pty master, one EventLoop on wall
// time. Each iteration is timed by hand; median and p99 latency are reported as counters (µs).
// BM_MemoryPipeRoundTrip is the in-process baseline: the CPU cost of one round trip through the
// simulator pipe (zero in virtual time).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "rig/transport/memory_pipe.hpp"
#include "rig/transport/pty_pair.hpp"
#include "rig/transport/serial_stream.hpp"

namespace {

using namespace std::chrono_literals;
using imurig::rig::ByteStream;
using imurig::rig::EventLoop;

// Writes back whatever it reads, as a device answering at once.
class EchoPeer {
 public:
  explicit EchoPeer(ByteStream& stream) : stream_(stream) { read(); }

 private:
  void read() {
    stream_.async_read_some(buffer_, [this](const std::error_code& ec, std::size_t n) {
      if (ec) return;
      stream_.async_write(std::span<const std::uint8_t>(buffer_.data(), n),
                          [this](const std::error_code& write_ec, std::size_t) {
                            if (!write_ec) read();
                          });
    });
  }

  ByteStream& stream_;
  std::array<std::uint8_t, 256> buffer_{};
};

// One round trip: the command out, the same number of bytes back.
void round_trip(EventLoop& loop, ByteStream& client, const std::vector<std::uint8_t>& command) {
  if (imurig::rig::write_all(loop, client, command, 1s).error) {
    throw std::runtime_error("round trip: write failed");
  }
  std::array<std::uint8_t, 256> buffer{};
  std::size_t got = 0;
  while (got < command.size()) {
    const auto r = imurig::rig::read_some(loop, client, buffer, 1s);
    if (r.error) throw std::runtime_error("round trip: " + r.error.message());
    got += r.bytes;
  }
}

void report_latencies(benchmark::State& state, std::vector<double>& latencies_us) {
  if (latencies_us.empty()) return;
  std::sort(latencies_us.begin(), latencies_us.end());
  const auto at = [&](double q) {
    const auto i = static_cast<std::size_t>(q * static_cast<double>(latencies_us.size() - 1));
    return latencies_us[i];
  };
  state.counters["median_us"] = at(0.5);
  state.counters["p99_us"] = at(0.99);
  state.counters["max_us"] = latencies_us.back();
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 2 * state.range(0));
}

template <typename Stream>
void timed_loop(benchmark::State& state, EventLoop& loop, Stream& client) {
  const std::vector<std::uint8_t> command(static_cast<std::size_t>(state.range(0)), 'x');
  round_trip(loop, client, command);  // warm-up: first wake-ups are slower
  std::vector<double> latencies_us;
  latencies_us.reserve(static_cast<std::size_t>(state.max_iterations));
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    round_trip(loop, client, command);
    const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
    state.SetIterationTime(elapsed.count());
    latencies_us.push_back(elapsed.count() * 1e6);
  }
  report_latencies(state, latencies_us);
}

void BM_PtyRoundTrip(benchmark::State& state) {
  imurig::rig::set_time_mode(imurig::rig::TimeMode::kScaledWall, 1.0);
  {
    EventLoop loop;
    imurig::rig::PtyPair pty(loop);
    imurig::rig::SerialSettings settings;
    settings.path = pty.slave_path();
    const auto client = imurig::rig::open_serial(loop, settings);
    EchoPeer peer(pty.master());
    timed_loop(state, loop, *client);
    client->close();
    pty.master().cancel();
    loop.poll();
  }
  imurig::rig::set_time_mode(imurig::rig::TimeMode::kVirtual);
}
BENCHMARK(BM_PtyRoundTrip)
    ->Arg(16)
    ->Arg(32)
    ->Arg(64)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);

void BM_MemoryPipeRoundTrip(benchmark::State& state) {
  imurig::rig::set_time_mode(imurig::rig::TimeMode::kVirtual);
  EventLoop loop;
  imurig::rig::MemoryPipe pipe(loop, {});
  const auto host = pipe.host_end();
  const auto device = pipe.device_end();
  EchoPeer peer(*device);
  timed_loop(state, loop, *host);
  host->close();
  loop.poll();
}
BENCHMARK(BM_MemoryPipeRoundTrip)->Arg(16)->Arg(64)->UseManualTime()->Unit(benchmark::kMicrosecond);

}  // namespace
