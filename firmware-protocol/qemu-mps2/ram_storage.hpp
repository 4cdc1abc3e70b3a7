// Recording storage in the board's RAM behind the core's Storage interface: a small FAT of
// 4 KiB clusters over a region the linker script reserves (the .ramdisk section in PSRAM,
// docs/firmware.md "The QEMU image"). A 10-minute recording at the paper's rates is ~1.3 MB; the
// default 8 MiB disk holds several. Everything is lost when QEMU exits (a power loss that
// loses the whole card): sync() has nothing to make durable. Freestanding, no heap.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "firmware-protocol/firmware/hal.hpp"

namespace imurig::mps2 {

class RamStorage final : public fw::hal::Storage {
 public:
  static constexpr std::size_t kClusterSize = 4096;
  static constexpr std::size_t kMaxClusters = 2048;  // 8 MiB at most
  static constexpr std::size_t kMaxFiles = 64;

  /// `disk` must outlive the storage; its size is rounded down to whole clusters.
  explicit RamStorage(std::span<std::uint8_t> disk);

  bool mounted() override { return true; }
  std::uint64_t capacity_bytes() override { return std::uint64_t{clusters_} * kClusterSize; }
  std::uint64_t free_bytes() override { return std::uint64_t{free_clusters_} * kClusterSize; }
  fw::hal::Status create(std::string_view name) override;
  fw::hal::Status append(std::span<const std::uint8_t> data) override;
  fw::hal::Status sync() override;
  fw::hal::Status close() override;
  fw::hal::Status read(std::string_view name, std::uint32_t offset, std::span<std::uint8_t> out,
                       std::size_t& got) override;
  fw::hal::Status file_size(std::string_view name, std::uint32_t& size) override;
  fw::hal::Status remove(std::string_view name) override;
  fw::hal::Status list(std::uint16_t index, fw::hal::FileName& name, std::uint32_t& size) override;

 private:
  static constexpr std::uint16_t kFree = 0xFFFF;
  static constexpr std::uint16_t kEnd = 0xFFFE;
  struct Entry {
    bool used = false;
    fw::hal::FileName name;
    std::uint32_t size = 0;
    std::uint16_t first = kEnd;
    std::uint16_t last = kEnd;
  };

  int find(std::string_view name) const;
  std::uint16_t allocate();
  std::uint8_t* cluster(std::uint16_t c) { return disk_.data() + std::size_t{c} * kClusterSize; }

  std::span<std::uint8_t> disk_;
  std::uint16_t clusters_ = 0;
  std::uint16_t free_clusters_ = 0;
  std::uint16_t alloc_hint_ = 0;
  std::array<std::uint16_t, kMaxClusters> next_{};
  std::array<Entry, kMaxFiles> files_{};
  int writing_ = -1;  // entry open for appending
};

}  // namespace imurig::mps2
