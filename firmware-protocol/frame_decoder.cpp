#include "firmware-protocol/frame_decoder.hpp"

#include "firmware-protocol/byte_io.hpp"
#include "firmware-protocol/crc32.hpp"

namespace imurig::fw {

FrameDecoder::FrameDecoder(std::span<std::uint8_t> buffer) : buffer_(buffer) {}

void FrameDecoder::reset() {
  size_ = 0;
  limit_ = 0;
  raw_bytes_ = 0;
  remaining_ = 0;
  zero_pending_ = false;
  skipping_ = false;
}

FrameStatus FrameDecoder::fail(FrameStatus status, std::uint32_t wire_bytes) {
  switch (status) {
    case FrameStatus::kCobsError:
      ++stats_.cobs_errors;
      break;
    case FrameStatus::kTooShort:
      ++stats_.too_short;
      break;
    case FrameStatus::kTooLong:
      ++stats_.too_long;
      break;
    case FrameStatus::kLengthMismatch:
      ++stats_.length_mismatches;
      break;
    case FrameStatus::kCrcMismatch:
      ++stats_.crc_errors;
      break;
    case FrameStatus::kUnsupportedVersion:
      ++stats_.version_errors;
      break;
    case FrameStatus::kNeedMore:
    case FrameStatus::kFrame:
      break;
  }
  stats_.discarded_bytes += wire_bytes;
  return status;
}

FrameStatus FrameDecoder::append(std::uint8_t byte) {
  if (size_ >= buffer_.size()) return FrameStatus::kTooLong;
  buffer_[size_++] = byte;
  if (size_ == kFrameHeaderSize) {
    // The header is known: reject an over-long frame now rather than buffering it.
    const std::size_t payload = load_u16(&buffer_[4]);
    limit_ = payload + kFrameOverhead;
    if (payload > kMaxPayloadSize || limit_ > buffer_.size()) return FrameStatus::kTooLong;
  } else if (limit_ != 0 && size_ > limit_) {
    return FrameStatus::kLengthMismatch;
  }
  return FrameStatus::kNeedMore;
}

FrameStatus FrameDecoder::push(std::uint8_t byte) {
  if (byte == kFrameDelimiter) {
    if (skipping_) {
      stats_.discarded_bytes += 1;  // the rest was counted when the error was reported
      reset();
      return FrameStatus::kNeedMore;
    }
    return end_of_frame();
  }
  if (skipping_) {
    ++stats_.discarded_bytes;
    return FrameStatus::kNeedMore;
  }
  ++raw_bytes_;
  FrameStatus s = FrameStatus::kNeedMore;
  if (remaining_ == 0) {  // a code byte: starts a block
    if (zero_pending_) s = append(0);
    remaining_ = static_cast<std::uint8_t>(byte - 1u);
    zero_pending_ = byte != 0xFF;
  } else {
    s = append(byte);
    --remaining_;
  }
  if (s != FrameStatus::kNeedMore) {
    const std::uint32_t wire = raw_bytes_;
    reset();
    skipping_ = true;  // drop the rest of this frame up to its delimiter
    return fail(s, wire);
  }
  return FrameStatus::kNeedMore;
}

FrameStatus FrameDecoder::end_of_frame() {
  const std::uint32_t wire = raw_bytes_ + 1;  // with the delimiter
  const bool truncated_block = remaining_ != 0;
  const std::size_t n = size_;
  reset();
  if (wire == 1) return FrameStatus::kNeedMore;  // back-to-back delimiters: empty frame, ignored
  if (truncated_block) return fail(FrameStatus::kCobsError, wire);
  if (n < kFrameOverhead) return fail(FrameStatus::kTooShort, wire);
  const std::size_t payload = load_u16(&buffer_[4]);
  if (payload + kFrameOverhead != n) return fail(FrameStatus::kLengthMismatch, wire);
  const std::size_t body = n - kFrameCrcSize;
  if (crc32(buffer_.first(body)) != load_u32(&buffer_[body])) {
    return fail(FrameStatus::kCrcMismatch, wire);
  }
  frame_.header.version = buffer_[0];
  frame_.header.type = static_cast<MessageType>(buffer_[1]);
  frame_.header.request_id = load_u16(&buffer_[2]);
  frame_.header.payload_size = static_cast<std::uint16_t>(payload);
  frame_.payload = buffer_.subspan(kFrameHeaderSize, payload);
  if (frame_.header.version != kProtocolVersion) {
    return fail(FrameStatus::kUnsupportedVersion, wire);
  }
  ++stats_.frames;
  return FrameStatus::kFrame;
}

FrameDecoder::FeedResult FrameDecoder::feed(std::span<const std::uint8_t> bytes) {
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    const FrameStatus s = push(bytes[i]);
    if (s != FrameStatus::kNeedMore) return {s, i + 1};
  }
  return {FrameStatus::kNeedMore, bytes.size()};
}

}  // namespace imurig::fw
