// Helpers shared by the protocol tests: deterministic byte generators, a recording file built in
// memory through the real RecordingWriter, and a frame collector over the real FrameDecoder.
#pragma once

#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "firmware-protocol/frame_decoder.hpp"
#include "firmware-protocol/recording_writer.hpp"

namespace imurig::fw::test {

inline std::vector<std::uint8_t> random_bytes(std::mt19937_64& rng, std::size_t n) {
  std::vector<std::uint8_t> v(n);
  for (auto& b : v) b = static_cast<std::uint8_t>(rng() & 0xFFu);
  return v;
}

/// A decoded frame copied out of the decoder (its view is only valid until the next byte).
struct ReceivedFrame {
  FrameHeader header;
  std::vector<std::uint8_t> payload;
  FrameView view() const { return FrameView{header, payload}; }
};

/// Feeds bytes into a decoder and keeps every frame and error status.
struct FrameCollector {
  StaticFrameDecoder<> decoder;
  std::vector<ReceivedFrame> frames;
  std::vector<FrameStatus> errors;

  void feed(std::span<const std::uint8_t> bytes) {
    while (!bytes.empty()) {
      const auto r = decoder->feed(bytes);
      if (r.status == FrameStatus::kFrame) {
        const FrameView& f = decoder->frame();
        frames.push_back({f.header, {f.payload.begin(), f.payload.end()}});
      } else if (r.status != FrameStatus::kNeedMore) {
        errors.push_back(r.status);
      }
      bytes = bytes.subspan(r.consumed);
    }
  }
};

/// A RecordingWriter with a pool of `slots` blocks whose sealed blocks are appended to `file`
/// (drain() plays the storage task).
class MemoryRecording {
 public:
  explicit MemoryRecording(std::size_t slots = 4)
      : pool_(slots * rec::kBlockSize), writer_(pool_) {}

  rec::RecordingWriter& writer() { return writer_; }
  std::vector<std::uint8_t>& file() { return file_; }

  void drain() {
    for (auto b = writer_.front_block(); !b.empty(); b = writer_.front_block()) {
      file_.insert(file_.end(), b.begin(), b.end());
      writer_.pop_block();
    }
  }
  template <class R>
  bool add(const R& record) {
    const bool ok = writer_.add(record);
    drain();
    return ok;
  }
  void finish() {
    while (!writer_.finish()) drain();
    drain();
  }

 private:
  std::vector<std::uint8_t> pool_;
  rec::RecordingWriter writer_;
  std::vector<std::uint8_t> file_;
};

/// A valid header with every field set to something recognisable.
inline rec::RecordingHeader sample_header(std::uint64_t start_time_us = 5'000'000) {
  rec::RecordingHeader h;
  h.recording_id = 0x5EEDBEEF;
  for (std::size_t i = 0; i < h.module_id.size(); ++i) {
    h.module_id[i] = static_cast<std::uint8_t>(0xA0 + i);
  }
  h.firmware = {1, 2, 3};
  h.sensor = {0xA0, 0xFB, 0x32, 0x0F, 0x0311, 0x15};
  h.start_time_us = start_time_us;
  h.duration_ms = 600'000;
  h.name.assign("run-001");
  return h;
}

/// The IMU record of sample k on a 10 ms grid from start tick `t0` (ticks wrap naturally).
inline rec::ImuRecord sample_imu(std::uint32_t t0, std::uint32_t k) {
  rec::ImuRecord r;
  r.tick = t0 + k * 10'000u;
  const auto v = static_cast<std::int16_t>(static_cast<std::int32_t>(k % 2000) - 1000);
  r.gyr = {v, static_cast<std::int16_t>(-v), static_cast<std::int16_t>(k % 7)};
  r.acc = {static_cast<std::int16_t>(k % 100), 0, static_cast<std::int16_t>(981)};
  return r;
}

}  // namespace imurig::fw::test
