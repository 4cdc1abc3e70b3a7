// Extends the module's 32-bit µs ticks (wrap every 2^32 µs = 71.6 min) to 64 bit, once, at decode
// (docs/conventions.md, "Units and time"). Each tick is placed nearest to the previous one, so
// records may be up to 2^31 µs (35.8 min) apart or slightly out of order. Freestanding.
#pragma once

#include <cstdint>

namespace imurig::fw {

class TickExtender {
 public:
  /// `start_us`: the 64-bit module time the first ticks are near (the recording header's start).
  constexpr explicit TickExtender(std::int64_t start_us = 0) : last_(start_us) {}

  /// The 64-bit time congruent to `tick` modulo 2^32 nearest to the previous result.
  constexpr std::int64_t extend(std::uint32_t tick) {
    const auto delta = static_cast<std::int32_t>(tick - static_cast<std::uint32_t>(last_));
    last_ += delta;
    return last_;
  }

  constexpr std::int64_t last() const { return last_; }

 private:
  std::int64_t last_;
};

}  // namespace imurig::fw
