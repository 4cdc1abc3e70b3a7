// Module tick arithmetic: 32-bit microsecond ticks that wrap every 71.6 minutes.
#pragma once

#include <cstdint>

namespace imurig::fw {

/// True once `now` has reached `tick` (wrap-safe within 2^31 µs).
constexpr bool tick_reached(std::uint32_t now, std::uint32_t tick) {
  return static_cast<std::int32_t>(now - tick) >= 0;
}

}  // namespace imurig::fw
