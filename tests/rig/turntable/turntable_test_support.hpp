// A driver and a simulated Zaber stage on one virtual-time EventLoop, joined by a MemoryPipe
// paced at the Zaber line's 115200 baud: the driver runs exactly as over a serial port.
#pragma once

#include <array>
#include <memory>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "rig/devices/turntable/zaber_codec.hpp"
#include "rig/devices/turntable/zaber_driver.hpp"
#include "rig/sim/zaber_stage_sim.hpp"
#include "rig/transport/memory_pipe.hpp"

namespace imurig::rig::test {

struct VirtualTime {
  VirtualTime() { set_time_mode(TimeMode::kVirtual); }
};

inline PipeConfig zaber_line(LineFaults host_to_device = {}, LineFaults device_to_host = {},
                             std::uint64_t seed = 1) {
  PipeConfig c;
  c.baud = 115200;
  c.host_to_device = host_to_device;
  c.device_to_host = device_to_host;
  c.seed = seed;
  c.name = "zaber";
  return c;
}

struct StageBench {
  explicit StageBench(sim::ZaberStageConfig stage_config = {},
                      zaber::DriverConfig driver_config = {}, PipeConfig pipe_config = zaber_line())
      : pipe(loop, pipe_config),
        host(pipe.host_end()),
        stage(loop, pipe.device_end(), stage_config),
        driver(loop, *host, driver_config) {}

  double now_s() const { return seconds_since_start(RigClock::now()); }

  VirtualTime time;  // first: the clock restarts before any timer exists
  EventLoop loop;
  MemoryPipe pipe;
  std::unique_ptr<ByteStream> host;
  sim::ZaberStageSim stage;
  zaber::ZaberDriver driver;
};

// Raw access to the stage for device-side tests: send one command line, collect what comes back
// within `wait` of rig time.
struct RawStage {
  explicit RawStage(sim::ZaberStageConfig config = {}, PipeConfig pipe_config = zaber_line())
      : pipe(loop, pipe_config), host(pipe.host_end()), stage(loop, pipe.device_end(), config) {}

  std::vector<std::string> exchange(const std::string& line,
                                    RigClock::duration wait = std::chrono::milliseconds(50)) {
    std::vector<std::string> lines;
    const auto* data = reinterpret_cast<const std::uint8_t*>(line.data());
    write_all(loop, *host, std::span<const std::uint8_t>(data, line.size()), wait);
    const auto end = RigClock::now() + wait;
    std::array<std::uint8_t, 256> buffer{};
    while (RigClock::now() < end) {
      const auto r = read_some(loop, *host, buffer, end - RigClock::now());
      if (r.error) break;
      splitter.feed(std::span<const std::uint8_t>(buffer.data(), r.bytes),
                    [&](std::string_view l) { lines.emplace_back(l); });
    }
    return lines;
  }

  // The reply to `command` (formatted without checksum), parsed.
  zaber::Reply ask(const std::string& command) {
    const auto lines = exchange(command + "\n");
    for (const std::string& l : lines) {
      const auto p = zaber::parse_device_line(l, zaber::ChecksumPolicy::kOptional);
      if (p.ok() && std::holds_alternative<zaber::Reply>(*p.value)) {
        return std::get<zaber::Reply>(*p.value);
      }
    }
    zaber::Reply none;
    none.data = "<no reply>";
    return none;
  }

  VirtualTime time;
  EventLoop loop;
  MemoryPipe pipe;
  std::unique_ptr<ByteStream> host;
  sim::ZaberStageSim stage;
  zaber::LineSplitter splitter{"@#!"};
};

}  // namespace imurig::rig::test
