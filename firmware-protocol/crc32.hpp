// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, init 0xFFFFFFFF, final complement): the
// zlib/PNG CRC, so Python's zlib.crc32 checks frames and files too (PROTOCOL.md, conventions).
// Check value: crc32("123456789") == 0xCBF43926. Freestanding; the 1 KiB table lives in flash.
#pragma once

#include <cstdint>
#include <span>

namespace imurig::fw {

/// CRC-32 of `data`, continuing from `previous` (the CRC of the bytes before, 0 for none), with
/// zlib semantics: crc32(b, crc32(a)) == crc32(a ‖ b).
std::uint32_t crc32(std::span<const std::uint8_t> data, std::uint32_t previous = 0);

}  // namespace imurig::fw
