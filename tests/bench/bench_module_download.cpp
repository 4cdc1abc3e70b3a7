// Download benchmarks: a 10-minute recording pulled by the real ModuleClient from the
// simulated module (the firmware core on simulated hardware) over an in-process MemoryPipe.
//  - BM_ModuleDownload10minUnpaced: the pipe delivers at once; the wall time per download is the
//    host + simulated-firmware CPU cost of the whole protocol exchange.
//  - BM_ModuleDownload10minPaced115200: the pipe is paced at 115200 baud (8N1, 10 bits a byte);
//    the counter line_rate_pct compares the download's rig (virtual) time with the line-rate
//    limit, file bytes × 10 / 115200 s: the target is ≥ 95 % of the limit.
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "firmware-protocol/crc32c.hpp"
#include "rig/devices/module/download.hpp"
#include "rig/devices/module/module_client.hpp"
#include "rig/sim/module/simulated_module.hpp"
#include "rig/transport/memory_pipe.hpp"

namespace {

using namespace std::chrono_literals;
namespace rig = imurig::rig;
namespace module = imurig::rig::module;
namespace fw = imurig::fw;

// A simulated module with a finished 600 s recording and a client on the host end.
struct RecordedModule {
  explicit RecordedModule(const std::string& tag, double baud) {
    rig::set_time_mode(rig::TimeMode::kVirtual);
    dir = std::filesystem::temp_directory_path() /
          ("imurig_bench_download_" + tag + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    loop = std::make_unique<rig::EventLoop>();
    rig::PipeConfig pipe_config;
    pipe_config.baud = baud;
    pipe = std::make_unique<rig::MemoryPipe>(*loop, pipe_config);
    imurig::sim::SimulatedModuleConfig config;
    config.storage_dir = dir;
    config.seed = 7;
    simulated = std::make_unique<imurig::sim::SimulatedModule>(*loop, pipe->device_end(), config);
    simulated->start();
    if (!loop->run_until([this] { return simulated->ready(); }, rig::RigClock::now() + 5s)) {
      throw std::runtime_error("bench: the simulated module did not boot");
    }
    host = pipe->host_end();
    client = std::make_unique<module::ModuleClient>(*loop, *host);
    const auto started = client->start_recording("ten-minutes", 600'000);
    if (!started) throw std::runtime_error("bench: start: " + started.error().message);
    loop->run_for(601s);
    const auto list = client->list_recordings();
    if (!list || list.value().empty()) throw std::runtime_error("bench: no recording listed");
    info = list.value().front();
  }
  ~RecordedModule() {
    client.reset();
    host.reset();
    simulated.reset();
    pipe.reset();
    std::filesystem::remove_all(dir);
  }

  // One whole download; throws unless it is complete and its CRC matches the listing.
  module::DownloadReport download() {
    module::DownloadState state;
    const auto report = module::fetch_recording(*client, info, state);
    if (!report) throw std::runtime_error("bench: download: " + report.error().message);
    if (fw::crc32c(state.data) != info.crc32c) throw std::runtime_error("bench: CRC mismatch");
    return report.value();
  }

  std::filesystem::path dir;
  std::unique_ptr<rig::EventLoop> loop;
  std::unique_ptr<rig::MemoryPipe> pipe;
  std::unique_ptr<imurig::sim::SimulatedModule> simulated;
  std::unique_ptr<rig::ByteStream> host;
  std::unique_ptr<module::ModuleClient> client;
  fw::RecordingInfo info{};
};

void report(benchmark::State& state, const RecordedModule& m, const module::DownloadReport& r,
            std::uint64_t wire_bytes_per_download) {
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * m.info.size_bytes);
  state.counters["file_bytes"] = static_cast<double>(m.info.size_bytes);
  state.counters["rig_s"] = r.seconds;
  state.counters["requests"] = static_cast<double>(r.requests);
  state.counters["wire_eff_pct"] =
      100.0 * static_cast<double>(m.info.size_bytes) / static_cast<double>(wire_bytes_per_download);
}

void BM_ModuleDownload10minUnpaced(benchmark::State& state) {
  RecordedModule m("unpaced", 0.0);
  module::DownloadReport last{};
  std::uint64_t wire = 0;
  for (auto _ : state) {
    const std::uint64_t before = m.pipe->bytes_host_to_device() + m.pipe->bytes_device_to_host();
    last = m.download();
    wire = m.pipe->bytes_host_to_device() + m.pipe->bytes_device_to_host() - before;
  }
  report(state, m, last, wire);
}
BENCHMARK(BM_ModuleDownload10minUnpaced)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_ModuleDownload10minPaced115200(benchmark::State& state) {
  constexpr double kBaud = 115200.0;
  RecordedModule m("paced", kBaud);
  module::DownloadReport last{};
  std::uint64_t wire = 0;
  for (auto _ : state) {
    const std::uint64_t before = m.pipe->bytes_host_to_device() + m.pipe->bytes_device_to_host();
    last = m.download();
    wire = m.pipe->bytes_host_to_device() + m.pipe->bytes_device_to_host() - before;
  }
  report(state, m, last, wire);
  const double limit_s = static_cast<double>(m.info.size_bytes) * 10.0 / kBaud;
  state.counters["line_limit_s"] = limit_s;
  state.counters["line_rate_pct"] = 100.0 * limit_s / last.seconds;
}
BENCHMARK(BM_ModuleDownload10minPaced115200)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
