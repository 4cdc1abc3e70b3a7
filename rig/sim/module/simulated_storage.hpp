// The module's SD card, simulated as one host file per card file in a directory, with a
// capacity. Durability follows FAT on an SD card: what a file held at its last sync (or close)
// survives a power loss; appends after it are lost (the file is cut back). Files already in the
// directory are the card's content (a module that powers up again finds its recordings); files
// the card does not name itself are never listed, overwritten or removed.
// Costs (ModuleCosts): a 512-byte block write ≈ 2 ms with seeded spikes (wear levelling) up to
// 150 ms, reads ≈ 0.5 ms per block, sync and create a few ms; charged to the simulated CPU.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "firmware-protocol/firmware/hal.hpp"
#include "rig/sim/module/sim_cpu.hpp"
#include "rig/sim/module/simulated_module.hpp"

namespace imurig::sim {

class SimulatedStorage final : public fw::hal::Storage {
 public:
  /// Claims `dir` as a card (sd_card_dir.hpp: created if missing, else empty, marked or holding
  /// only card files). Throws std::invalid_argument for an empty path, a path that is not a
  /// directory, or a directory holding anything else.
  SimulatedStorage(SimCpu& cpu, std::filesystem::path dir, std::uint64_t capacity_bytes,
                   const ModuleCosts& costs, std::uint64_t seed);

  bool mounted() override { return true; }
  std::uint64_t capacity_bytes() override { return capacity_; }
  std::uint64_t free_bytes() override;
  fw::hal::Status create(std::string_view name) override;
  fw::hal::Status append(std::span<const std::uint8_t> data) override;
  fw::hal::Status sync() override;
  fw::hal::Status close() override;
  fw::hal::Status read(std::string_view name, std::uint32_t offset, std::span<std::uint8_t> out,
                       std::size_t& got) override;
  fw::hal::Status file_size(std::string_view name, std::uint32_t& size) override;
  fw::hal::Status remove(std::string_view name) override;
  fw::hal::Status list(std::uint16_t index, fw::hal::FileName& name, std::uint32_t& size) override;

  /// Power loss: the file open for writing is cut back to its last sync and closed.
  void power_loss();
  void inject_spike(std::chrono::nanoseconds duration) { injected_spike_ = duration; }
  void set_full(bool full) { full_ = full; }
  StorageStats stats();
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::uint64_t used_bytes();
  std::filesystem::path path_of(std::string_view name) const;
  static bool valid_name(std::string_view name);

  SimCpu& cpu_;
  std::filesystem::path dir_;
  std::uint64_t capacity_;
  ModuleCosts costs_;
  std::mt19937_64 rng_;
  bool full_ = false;
  std::chrono::nanoseconds injected_spike_{0};
  std::string open_name_;  // file open for writing, empty if none
  std::ofstream open_file_;
  std::uint64_t open_size_ = 0;
  std::uint64_t durable_size_ = 0;
  std::uint64_t used_ = 0;  // cluster-rounded bytes of all files (cached)
  bool used_known_ = false;
  StorageStats stats_;
};

}  // namespace imurig::sim
