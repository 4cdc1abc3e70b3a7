// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78): firmware-protocol/reflected_crc.hpp.
// PROTOCOL.md §3.10 says why the file check value is this CRC and not CRC-32.
#include "firmware-protocol/crc32c.hpp"

#include "firmware-protocol/reflected_crc.hpp"

namespace imurig::fw {
namespace {

constexpr detail::CrcTables kCastagnoliTables = detail::make_reflected_crc_tables(0x82F63B78u);

}  // namespace

std::uint32_t crc32c(std::span<const std::uint8_t> data, std::uint32_t previous) {
  return detail::reflected_crc(kCastagnoliTables, data, previous);
}

}  // namespace imurig::fw
