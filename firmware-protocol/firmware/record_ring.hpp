// A single-producer single-consumer ring of encoded recording records (tag, length, payload):
// the sampling context pushes the live-stream records, the main context packs them into
// StreamSamples frames. Records are pushed and popped whole; a full ring drops the new record
// (counted). Lock-free with two 32-bit atomics (plain loads/stores on Cortex-M3). Freestanding.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware-protocol/recording_format.hpp"

namespace imurig::fw {

template <std::size_t N>
class RecordRing {
  static_assert(N >= 2 * rec::kMaxRecordSize && (N & (N - 1)) == 0, "a power of two");

 public:
  /// Producer: appends one record; false (and counted) if it does not fit.
  bool push(std::span<const std::uint8_t> record) {
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    const std::uint32_t tail = tail_.load(std::memory_order_acquire);
    if (record.size() < rec::kRecordHeaderSize || record.size() > N - (head - tail)) {
      dropped_.store(dropped_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
      return false;
    }
    for (std::size_t i = 0; i < record.size(); ++i) buf_[(head + i) & (N - 1)] = record[i];
    head_.store(head + static_cast<std::uint32_t>(record.size()), std::memory_order_release);
    return true;
  }

  /// Consumer: moves as many whole records as fit into `out`; returns the bytes moved.
  std::size_t pop(std::span<std::uint8_t> out) {
    std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    const std::uint32_t head = head_.load(std::memory_order_acquire);
    std::size_t n = 0;
    while (head - tail >= rec::kRecordHeaderSize) {
      const std::size_t size = rec::kRecordHeaderSize + buf_[(tail + 1) & (N - 1)];
      if (n + size > out.size()) break;
      for (std::size_t i = 0; i < size; ++i) out[n + i] = buf_[(tail + i) & (N - 1)];
      n += size;
      tail += static_cast<std::uint32_t>(size);
    }
    tail_.store(tail, std::memory_order_release);
    return n;
  }

  std::size_t size() const {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  /// Consumer side, with the producer stopped.
  void clear() { tail_.store(head_.load(std::memory_order_acquire), std::memory_order_release); }
  std::uint32_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::array<std::uint8_t, N> buf_{};
  std::atomic<std::uint32_t> head_{0};
  std::atomic<std::uint32_t> tail_{0};
  std::atomic<std::uint32_t> dropped_{0};
};

}  // namespace imurig::fw
