// A simulated module on a MemoryPipe with a client on the host end, on virtual time.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "firmware-protocol/recording_format.hpp"
#include "rig/devices/module/module_client.hpp"
#include "rig/sim/module/simulated_module.hpp"
#include "rig/transport/memory_pipe.hpp"

namespace imurig::rig::module::testing {

inline std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / ("imurig_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::vector<std::uint8_t> read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

struct ModuleTestRig {
  explicit ModuleTestRig(const std::string& name, PipeConfig pipe_config = {},
                         sim::SimulatedModuleConfig module_config = {}) {
    set_time_mode(TimeMode::kVirtual);
    loop = std::make_unique<EventLoop>();
    pipe = std::make_unique<MemoryPipe>(*loop, pipe_config);
    storage = fresh_dir(name);
    module_config.storage_dir = storage / "sd";
    module = std::make_unique<sim::SimulatedModule>(*loop, pipe->device_end(), module_config);
    module->start();
    // The firmware boots first (BNO055 power-on reset, configuration, card scan): requests before
    // that are answered kBusy, as on the board.
    EXPECT_TRUE(loop->run_until([this] { return module->ready(); },
                                RigClock::now() + std::chrono::seconds(5)));
    host = pipe->host_end();
    client = std::make_unique<ModuleClient>(*loop, *host);
  }
  ~ModuleTestRig() {
    client.reset();
    module.reset();
  }

  // Records `seconds` of data under `name` and waits until the module closed the file.
  void record(const std::string& name, double seconds) {
    auto started = client->start_recording(name, static_cast<std::uint32_t>(seconds * 1000.0));
    ASSERT_TRUE(started) << started.error().message;
    loop->run_for(std::chrono::duration_cast<RigClock::duration>(
        std::chrono::duration<double>(seconds + 1.0)));
    auto status = client->status();
    ASSERT_TRUE(status) << status.error().message;
    ASSERT_EQ(status.value().state, fw::ModuleState::kIdle);
  }

  fw::RecordingInfo info(const std::string& name) {
    auto list = client->list_recordings();
    EXPECT_TRUE(list) << list.error().message;
    for (const auto& r : list.value()) {
      if (r.name.view() == name) return r;
    }
    ADD_FAILURE() << "no recording " << name;
    return {};
  }

  // The simulated card's file of recording `name`: the card holds 8.3 names (R0000001.IMR), so
  // the recording is found by the name in its header block.
  std::filesystem::path module_file(const std::string& name) const {
    for (const auto& entry : std::filesystem::directory_iterator(storage / "sd")) {
      if (entry.path().extension() != ".IMR") continue;
      const std::vector<std::uint8_t> bytes = read_bytes(entry.path());
      if (bytes.size() < fw::rec::kBlockSize) continue;
      fw::rec::BlockInfo block;
      const fw::rec::ConstBlockSpan first(bytes.data(), fw::rec::kBlockSize);
      if (fw::rec::parse_block(first, block) != fw::rec::BlockStatus::kOk) continue;
      fw::rec::RecordingHeader header;
      if (fw::rec::decode_header(fw::rec::block_data(first, block), header) !=
          fw::rec::HeaderStatus::kOk) {
        continue;
      }
      if (header.name.view() == name) return entry.path();
    }
    ADD_FAILURE() << "no file of recording " << name << " on the simulated card";
    return {};
  }

  std::unique_ptr<EventLoop> loop;
  std::unique_ptr<MemoryPipe> pipe;
  std::filesystem::path storage;
  std::unique_ptr<sim::SimulatedModule> module;
  std::unique_ptr<ByteStream> host;
  std::unique_ptr<ModuleClient> client;
};

}  // namespace imurig::rig::module::testing
