// A reflected 32-bit CRC (init and final XOR 0xFFFFFFFF), table-driven and sliced by 4: four table
// lookups per 4 bytes keep the host-side recording decoder above 100 MB/s. The tables (4 KiB per
// polynomial) are constexpr, so on the Due they sit in flash. crc32.cpp (IEEE 802.3) and
// crc32c.cpp (Castagnoli) instantiate it. Freestanding.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace imurig::fw::detail {

using CrcTables = std::array<std::array<std::uint32_t, 256>, 4>;

constexpr CrcTables make_reflected_crc_tables(std::uint32_t reflected_polynomial) {
  CrcTables t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ reflected_polynomial : c >> 1;
    t[0][i] = c;
  }
  for (std::size_t i = 0; i < 256; ++i) {
    for (std::size_t s = 1; s < 4; ++s) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xFFu];
  }
  return t;
}

/// crc(b, crc(a)) == crc(a ‖ b): `previous` continues a CRC over earlier data.
inline std::uint32_t reflected_crc(const CrcTables& t, std::span<const std::uint8_t> data,
                                   std::uint32_t previous) {
  std::uint32_t c = ~previous;
  const std::uint8_t* p = data.data();
  std::size_t n = data.size();
  while (n >= 4) {
    c ^= static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
    c = t[3][c & 0xFFu] ^ t[2][(c >> 8) & 0xFFu] ^ t[1][(c >> 16) & 0xFFu] ^ t[0][c >> 24];
    p += 4;
    n -= 4;
  }
  while (n-- > 0) c = (c >> 8) ^ t[0][(c ^ *p++) & 0xFFu];
  return ~c;
}

}  // namespace imurig::fw::detail
