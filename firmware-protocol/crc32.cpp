// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320): firmware-protocol/reflected_crc.hpp.
#include "firmware-protocol/crc32.hpp"

#include "firmware-protocol/reflected_crc.hpp"

namespace imurig::fw {
namespace {

constexpr detail::CrcTables kIeeeTables = detail::make_reflected_crc_tables(0xEDB88320u);

}  // namespace

std::uint32_t crc32(std::span<const std::uint8_t> data, std::uint32_t previous) {
  return detail::reflected_crc(kIeeeTables, data, previous);
}

}  // namespace imurig::fw
