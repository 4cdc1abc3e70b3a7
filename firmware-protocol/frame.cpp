#include "firmware-protocol/frame.hpp"

#include <array>

#include "firmware-protocol/byte_io.hpp"
#include "firmware-protocol/crc32.hpp"

namespace imurig::fw {

std::size_t encode_frame(MessageType type, std::uint16_t request_id,
                         std::span<const std::uint8_t> payload, std::span<std::uint8_t> out) {
  FrameHeader header;
  header.type = type;
  header.request_id = request_id;
  return encode_frame(header, payload, {}, out);
}

std::size_t encode_frame(const FrameHeader& header, std::span<const std::uint8_t> payload_head,
                         std::span<const std::uint8_t> payload_tail, std::span<std::uint8_t> out) {
  const std::size_t payload_size = payload_head.size() + payload_tail.size();
  if (payload_size > kMaxPayloadSize) return 0;
  std::array<std::uint8_t, kFrameHeaderSize> head{};
  head[0] = header.version;
  head[1] = to_byte(header.type);
  store_u16(&head[2], header.request_id);
  store_u16(&head[4], static_cast<std::uint16_t>(payload_size));
  std::uint32_t crc = crc32(head);
  crc = crc32(payload_head, crc);
  crc = crc32(payload_tail, crc);
  std::array<std::uint8_t, kFrameCrcSize> trailer{};
  store_u32(trailer.data(), crc);

  if (out.empty()) return 0;
  CobsEncoder encoder(out.first(out.size() - 1));  // keep room for the delimiter
  encoder.push(head);
  encoder.push(payload_head);
  encoder.push(payload_tail);
  encoder.push(trailer);
  const std::size_t n = encoder.finish();
  if (n == 0) return 0;
  out[n] = kFrameDelimiter;
  return n + 1;
}

}  // namespace imurig::fw
