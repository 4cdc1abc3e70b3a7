// The motion feed: how the host tells the QEMU image's BNO055 register model what the sensor
// feels (docs/firmware.md, "The motion feed"). The host (rig/sim/qemu/) samples the simulated
// stage's trajectory through the turntable world and writes one step every feed period to the
// board's second UART; the image holds the newest step and rotates its field with the body rate
// until the next one arrives (bno055_register_model.hpp).
//
// One step on the wire: COBS( payload ‖ CRC-32 ) 0x00, the framing of PROTOCOL.md §2 without the
// protocol header. Payload, 46 bytes, little endian:
//   kind u8 (1: motion step), format u8 (1), sim_time_us u64 (the rig clock's time of the step),
//   omega_b f32[3] (body rate, rad/s), specific_force_b f32[3] (m/s²), field_b f32[3] (µT),
// all in the sensor frame (rig/sim/turntable_world.hpp). A step whose CRC, size, kind or format
// does not match is dropped and counted. Header-only and freestanding: the host and the image
// include the same definitions.
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "firmware-protocol/byte_io.hpp"
#include "firmware-protocol/cobs.hpp"
#include "firmware-protocol/crc32.hpp"

namespace imurig::mps2 {

inline constexpr std::uint8_t kFeedKindMotionStep = 1;
inline constexpr std::uint8_t kFeedFormat = 1;
inline constexpr std::size_t kFeedPayloadSize = 46;
inline constexpr std::size_t kFeedRawSize = kFeedPayloadSize + 4;  // + CRC-32
inline constexpr std::size_t kFeedEncodedSize = fw::cobs_max_encoded_size(kFeedRawSize) + 1;

struct MotionStep {
  std::uint64_t sim_time_us = 0;
  std::array<float, 3> omega_b_rps{};
  std::array<float, 3> specific_force_b_mps2{};
  std::array<float, 3> field_b_uT{};
};

namespace feed_detail {
inline void put_f32(std::uint8_t* p, float v) {
  fw::store_u32(p, std::bit_cast<std::uint32_t>(v));
}
inline float get_f32(const std::uint8_t* p) {
  return std::bit_cast<float>(fw::load_u32(p));
}
}  // namespace feed_detail

/// Encodes one step with its delimiter into `out`; returns the bytes written (0: `out` too small).
inline std::size_t encode_motion_step(const MotionStep& s, std::span<std::uint8_t> out) {
  std::array<std::uint8_t, kFeedRawSize> raw{};
  raw[0] = kFeedKindMotionStep;
  raw[1] = kFeedFormat;
  fw::store_u32(&raw[2], static_cast<std::uint32_t>(s.sim_time_us));
  fw::store_u32(&raw[6], static_cast<std::uint32_t>(s.sim_time_us >> 32));
  for (std::size_t i = 0; i < 3; ++i) {
    feed_detail::put_f32(&raw[10 + 4 * i], s.omega_b_rps[i]);
    feed_detail::put_f32(&raw[22 + 4 * i], s.specific_force_b_mps2[i]);
    feed_detail::put_f32(&raw[34 + 4 * i], s.field_b_uT[i]);
  }
  fw::store_u32(&raw[kFeedPayloadSize],
                fw::crc32(std::span<const std::uint8_t>(raw).first(kFeedPayloadSize)));
  if (out.size() < kFeedEncodedSize) return 0;
  const std::size_t n = fw::cobs_encode(raw, out);
  if (n == 0) return 0;
  out[n] = 0x00;
  return n + 1;
}

/// Byte-at-a-time decoder of the feed (the image's UART1 receive interrupt feeds it).
class MotionFeedDecoder {
 public:
  /// Returns the step a delimiter completed, if it was a valid one.
  std::optional<MotionStep> push(std::uint8_t byte) {
    if (byte != 0x00) {
      if (len_ < buf_.size()) {
        buf_[len_] = byte;
      }
      ++len_;
      return std::nullopt;
    }
    const std::size_t n = len_;
    len_ = 0;
    if (n == 0) return std::nullopt;  // a lone delimiter (resynchronisation)
    std::array<std::uint8_t, kFeedRawSize + 2> raw{};
    const auto got = n <= buf_.size() ? fw::cobs_decode(std::span(buf_).first(n), raw)
                                      : std::optional<std::size_t>{};
    if (!got || *got != kFeedRawSize || raw[0] != kFeedKindMotionStep || raw[1] != kFeedFormat ||
        fw::load_u32(&raw[kFeedPayloadSize]) !=
            fw::crc32(std::span<const std::uint8_t>(raw).first(kFeedPayloadSize))) {
      ++rejected_;
      return std::nullopt;
    }
    MotionStep s;
    s.sim_time_us =
        fw::load_u32(&raw[2]) | (static_cast<std::uint64_t>(fw::load_u32(&raw[6])) << 32);
    for (std::size_t i = 0; i < 3; ++i) {
      s.omega_b_rps[i] = feed_detail::get_f32(&raw[10 + 4 * i]);
      s.specific_force_b_mps2[i] = feed_detail::get_f32(&raw[22 + 4 * i]);
      s.field_b_uT[i] = feed_detail::get_f32(&raw[34 + 4 * i]);
    }
    return s;
  }
  std::uint32_t rejected() const { return rejected_; }

 private:
  std::array<std::uint8_t, kFeedEncodedSize> buf_{};
  std::size_t len_ = 0;
  std::uint32_t rejected_ = 0;
};

}  // namespace imurig::mps2
