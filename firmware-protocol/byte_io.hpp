// Little-endian field-by-field serialisation over fixed buffers, shared by the frame, message and
// recording codecs. Never casts a byte buffer to a struct (the layout differs between host and
// target, and unaligned access faults on the Cortex-M3: docs/module-hardware.md,
// "Compiling for the Cortex-M3") and never throws: an overrun sets a sticky error flag and further
// writes are dropped / further reads return zero, so a codec checks ok() once at the end.
// Freestanding: no exceptions, no RTTI, no heap.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace imurig::fw {

/// Writes little-endian fields into `out` from the front.
class ByteWriter {
 public:
  constexpr explicit ByteWriter(std::span<std::uint8_t> out) : out_(out) {}

  constexpr void u8(std::uint8_t v) {
    if (pos_ >= out_.size()) {
      overflow_ = true;
      return;
    }
    out_[pos_++] = v;
  }
  constexpr void u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v));
    u8(static_cast<std::uint8_t>(v >> 8));
  }
  constexpr void u32(std::uint32_t v) {
    u16(static_cast<std::uint16_t>(v));
    u16(static_cast<std::uint16_t>(v >> 16));
  }
  constexpr void u64(std::uint64_t v) {
    u32(static_cast<std::uint32_t>(v));
    u32(static_cast<std::uint32_t>(v >> 32));
  }
  constexpr void i8(std::int8_t v) { u8(static_cast<std::uint8_t>(v)); }
  constexpr void i16(std::int16_t v) { u16(static_cast<std::uint16_t>(v)); }
  constexpr void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  constexpr void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  constexpr void bytes(std::span<const std::uint8_t> data) {
    if (data.size() > out_.size() - pos_) {
      overflow_ = true;
      return;
    }
    for (std::uint8_t b : data) out_[pos_++] = b;
  }

  /// False once any write did not fit.
  constexpr bool ok() const { return !overflow_; }
  /// Bytes written so far.
  constexpr std::size_t size() const { return pos_; }
  constexpr std::span<std::uint8_t> written() const { return out_.first(pos_); }

 private:
  std::span<std::uint8_t> out_;
  std::size_t pos_ = 0;
  bool overflow_ = false;
};

/// Reads little-endian fields from `in` from the front.
class ByteReader {
 public:
  constexpr explicit ByteReader(std::span<const std::uint8_t> in) : in_(in) {}

  constexpr std::uint8_t u8() {
    if (pos_ >= in_.size()) {
      underflow_ = true;
      return 0;
    }
    return in_[pos_++];
  }
  constexpr std::uint16_t u16() {
    const std::uint16_t lo = u8();
    return static_cast<std::uint16_t>(lo | (u8() << 8));
  }
  constexpr std::uint32_t u32() {
    const std::uint32_t lo = u16();
    return lo | (static_cast<std::uint32_t>(u16()) << 16);
  }
  constexpr std::uint64_t u64() {
    const std::uint64_t lo = u32();
    return lo | (static_cast<std::uint64_t>(u32()) << 32);
  }
  constexpr std::int8_t i8() { return static_cast<std::int8_t>(u8()); }
  constexpr std::int16_t i16() { return static_cast<std::int16_t>(u16()); }
  constexpr std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  constexpr std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
  /// The next n bytes as a view into the input (empty and error if fewer remain).
  constexpr std::span<const std::uint8_t> bytes(std::size_t n) {
    if (n > in_.size() - pos_) {
      underflow_ = true;
      pos_ = in_.size();
      return {};
    }
    const auto view = in_.subspan(pos_, n);
    pos_ += n;
    return view;
  }

  /// False once any read ran past the end.
  constexpr bool ok() const { return !underflow_; }
  constexpr std::size_t remaining() const { return in_.size() - pos_; }
  constexpr std::size_t position() const { return pos_; }

 private:
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
  bool underflow_ = false;
};

/// Single-field helpers for fixed offsets (block headers, frame headers).
constexpr std::uint16_t load_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
constexpr std::uint32_t load_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
constexpr void store_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
constexpr void store_u32(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
  p[2] = static_cast<std::uint8_t>(v >> 16);
  p[3] = static_cast<std::uint8_t>(v >> 24);
}

}  // namespace imurig::fw
