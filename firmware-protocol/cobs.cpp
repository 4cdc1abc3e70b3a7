#include "firmware-protocol/cobs.hpp"

namespace imurig::fw {

CobsEncoder::CobsEncoder(std::span<std::uint8_t> out) : out_(out) {
  open_block();
}

void CobsEncoder::open_block() {
  if (write_pos_ >= out_.size()) {
    overflow_ = true;
    return;
  }
  code_pos_ = write_pos_++;
  code_ = 1;
  block_open_ = true;
}

void CobsEncoder::push(std::uint8_t byte) {
  if (overflow_) return;
  if (!block_open_) open_block();
  if (overflow_) return;
  if (byte == 0) {
    out_[code_pos_] = code_;
    open_block();
    return;
  }
  if (write_pos_ >= out_.size()) {
    overflow_ = true;
    return;
  }
  out_[write_pos_++] = byte;
  if (++code_ == 0xFF) {
    out_[code_pos_] = code_;
    block_open_ = false;  // the next byte (if any) opens a new block
  }
}

void CobsEncoder::push(std::span<const std::uint8_t> bytes) {
  for (std::uint8_t b : bytes) push(b);
}

std::size_t CobsEncoder::finish() {
  if (overflow_) return 0;
  if (block_open_) out_[code_pos_] = code_;
  block_open_ = false;
  return write_pos_;
}

std::size_t cobs_encode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) {
  CobsEncoder encoder(out);
  encoder.push(in);
  return encoder.finish();
}

std::optional<std::size_t> cobs_decode(std::span<const std::uint8_t> in,
                                       std::span<std::uint8_t> out) {
  std::size_t r = 0;
  std::size_t w = 0;
  while (r < in.size()) {
    const std::uint8_t code = in[r++];
    if (code == 0) return std::nullopt;
    const std::size_t n = code - 1u;
    if (n > in.size() - r) return std::nullopt;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint8_t b = in[r++];
      if (b == 0 || w >= out.size()) return std::nullopt;
      out[w++] = b;
    }
    if (code != 0xFF && r < in.size()) {  // the last block's zero is implied, not data
      if (w >= out.size()) return std::nullopt;
      out[w++] = 0;
    }
  }
  return w;
}

}  // namespace imurig::fw
