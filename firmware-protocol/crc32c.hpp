// CRC-32C (Castagnoli: reflected polynomial 0x82F63B78, init 0xFFFFFFFF, final complement), the
// CRC of iSCSI (RFC 3720) and ext4. The file check value of a recording (PROTOCOL.md §3.10): a
// polynomial other than the per-block CRC-32's, so blocks ending in their own CRC-32 do not
// cancel out of it. Check value: crc32c("123456789") == 0xE3069283. Freestanding; the 4 KiB
// table lives in flash.
#pragma once

#include <cstdint>
#include <span>

namespace imurig::fw {

/// CRC-32C of `data`, continuing from `previous` (the CRC-32C of the bytes before, 0 for none):
/// crc32c(b, crc32c(a)) == crc32c(a ‖ b).
std::uint32_t crc32c(std::span<const std::uint8_t> data, std::uint32_t previous = 0);

}  // namespace imurig::fw
