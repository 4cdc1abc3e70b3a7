// Consistent Overhead Byte Stuffing (Cheshire & Baker 1999): removes every 0x00 from a frame so
// 0x00 can delimit frames on the wire. Overhead ≤ 1 byte per 254 (+1), whatever the data; a
// receiver resynchronises at the next 0x00 after garbage, e.g. the noise a board sends while it
// resets (PROTOCOL.md §2.3).
//
// Encoding used here (PROTOCOL.md §2.2): the data is cut at every 0x00 and after every run of 254
// non-zero bytes; each block is sent as code = 1 + (its non-zero byte count) followed by those
// bytes; a block with code < 0xFF stands for its bytes plus one 0x00, and the last block's 0x00
// is implied. No empty block is emitted after a final 0xFF block (canonical form); decoders
// accept it anyway. The delimiter itself is not part of the COBS data. Freestanding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

namespace imurig::fw {

/// Upper bound of the COBS-encoded size of n bytes (without the 0x00 delimiter).
constexpr std::size_t cobs_max_encoded_size(std::size_t n) {
  return n + n / 254 + 1;
}

/// Incremental COBS encoder writing into a caller buffer (no copy of the input is kept), so a
/// frame can be encoded from several pieces (header, payload parts, CRC).
class CobsEncoder {
 public:
  explicit CobsEncoder(std::span<std::uint8_t> out);

  void push(std::uint8_t byte);
  void push(std::span<const std::uint8_t> bytes);
  /// Closes the last block. Returns the encoded size, or 0 if `out` was too small.
  std::size_t finish();

 private:
  void open_block();

  std::span<std::uint8_t> out_;
  std::size_t code_pos_ = 0;   // where the open block's code byte goes
  std::size_t write_pos_ = 0;  // next data byte position
  std::uint8_t code_ = 1;      // 1 + non-zero bytes in the open block
  bool block_open_ = false;    // false right after a 0xFF block closed (lazy open: canonical form)
  bool overflow_ = false;
};

/// COBS-encodes `in` into `out`. Returns the encoded size, or 0 if `out` is too small.
std::size_t cobs_encode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out);

/// Decodes one COBS frame (without its delimiter). nullopt if it contains 0x00, a code byte runs
/// past the end, or `out` is too small.
std::optional<std::size_t> cobs_decode(std::span<const std::uint8_t> in,
                                       std::span<std::uint8_t> out);

}  // namespace imurig::fw
