// Fuzz target for the streaming frame decoder and every message codec (docs/development.md,
// "Test policy": a fuzz target for every decoder). The input is a byte stream fed in splits chosen
// by the input's own first byte, to a full-size decoder and to a small-buffer one (as on the
// module). Findings: a crash, a sanitizer report, or a broken property:
//   - a kFrame result carries version 1 and a payload within kMaxPayloadSize and its header size;
//   - a payload that decodes as its type re-encodes to the very same bytes (payloads are exact
//     and canonical), and the re-encoded frame decodes again;
//   - the module's request check answers every non-request with an error, never a crash.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "firmware-protocol/frame_decoder.hpp"
#include "firmware-protocol/message_codec.hpp"

namespace {

using namespace imurig::fw;

void require(bool condition) {
  if (!condition) std::abort();  // a finding: libFuzzer reports the input
}

template <class M>
void check_payload(std::span<const std::uint8_t> payload) {
  M msg;
  if (decode_payload(payload, msg) != DecodeStatus::kOk) return;
  std::array<std::uint8_t, M::kMaxPayloadSize> again{};
  const auto n = encode_payload(msg, again);
  require(n.has_value());
  require(*n == payload.size());
  for (std::size_t i = 0; i < payload.size(); ++i) require(again[i] == payload[i]);
  // And the whole frame once more through a fresh decoder.
  std::vector<std::uint8_t> wire(max_encoded_frame_size(M::kMaxPayloadSize));
  const std::size_t w = encode_message(msg, 0x55AA, wire);
  require(w > 0);
  StaticFrameDecoder<> d;
  FrameStatus last = FrameStatus::kNeedMore;
  for (std::size_t i = 0; i < w; ++i) last = d->push(wire[i]);
  require(last == FrameStatus::kFrame);
  M back;
  require(decode_message(d->frame(), back) == DecodeStatus::kOk);
  require(back == msg);
}

void check_frame(const FrameView& f) {
  require(f.header.version == kProtocolVersion);
  require(f.payload.size() == f.header.payload_size);
  require(f.payload.size() <= kMaxPayloadSize);
  const auto error = check_request_header(f.header);
  require(error.has_value() == !is_request(f.header.type));
  switch (f.header.type) {
    case MessageType::kIdentifyRequest:
      return check_payload<IdentifyRequest>(f.payload);
    case MessageType::kConfigureRequest:
      return check_payload<ConfigureRequest>(f.payload);
    case MessageType::kReadConfigRequest:
      return check_payload<ReadConfigRequest>(f.payload);
    case MessageType::kTimeSyncRequest:
      return check_payload<TimeSyncRequest>(f.payload);
    case MessageType::kStartRecordingRequest:
      return check_payload<StartRecordingRequest>(f.payload);
    case MessageType::kStopRecordingRequest:
      return check_payload<StopRecordingRequest>(f.payload);
    case MessageType::kStatusRequest:
      return check_payload<StatusRequest>(f.payload);
    case MessageType::kListRecordingsRequest:
      return check_payload<ListRecordingsRequest>(f.payload);
    case MessageType::kReadBlockRequest:
      return check_payload<ReadBlockRequest>(f.payload);
    case MessageType::kDeleteRecordingRequest:
      return check_payload<DeleteRecordingRequest>(f.payload);
    case MessageType::kStreamStartRequest:
      return check_payload<StreamStartRequest>(f.payload);
    case MessageType::kStreamStopRequest:
      return check_payload<StreamStopRequest>(f.payload);
    case MessageType::kIdentifyResponse:
      return check_payload<IdentifyResponse>(f.payload);
    case MessageType::kConfigureResponse:
      return check_payload<ConfigureResponse>(f.payload);
    case MessageType::kReadConfigResponse:
      return check_payload<ReadConfigResponse>(f.payload);
    case MessageType::kTimeSyncResponse:
      return check_payload<TimeSyncResponse>(f.payload);
    case MessageType::kStartRecordingResponse:
      return check_payload<StartRecordingResponse>(f.payload);
    case MessageType::kStopRecordingResponse:
      return check_payload<StopRecordingResponse>(f.payload);
    case MessageType::kStatusResponse:
      return check_payload<StatusResponse>(f.payload);
    case MessageType::kListRecordingsResponse:
      return check_payload<ListRecordingsResponse>(f.payload);
    case MessageType::kReadBlockResponse:
      return check_payload<ReadBlockResponse>(f.payload);
    case MessageType::kDeleteRecordingResponse:
      return check_payload<DeleteRecordingResponse>(f.payload);
    case MessageType::kStreamStartResponse:
      return check_payload<StreamStartResponse>(f.payload);
    case MessageType::kStreamStopResponse:
      return check_payload<StreamStopResponse>(f.payload);
    case MessageType::kStreamSamples:
      return check_payload<StreamSamples>(f.payload);
    case MessageType::kErrorResponse:
      return check_payload<ErrorResponse>(f.payload);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> input(data, size);
  StaticFrameDecoder<> full;
  StaticFrameDecoder<64> small;  // a module-sized receive buffer
  // Split sizes from the first byte: 1 (byte by byte) … 256, so splits are fuzzed too.
  const std::size_t step = size > 0 ? static_cast<std::size_t>(data[0]) + 1 : 1;
  std::uint32_t frames = 0;
  for (std::size_t pos = 0; pos < size; pos += step) {
    std::span<const std::uint8_t> chunk = input.subspan(pos, std::min(step, size - pos));
    while (!chunk.empty()) {
      const auto r = full->feed(chunk);
      require(r.consumed >= 1 && r.consumed <= chunk.size());
      if (r.status == FrameStatus::kFrame) {
        ++frames;
        check_frame(full->frame());
      }
      chunk = chunk.subspan(r.consumed);
    }
  }
  require(full->stats().frames == frames);
  for (std::uint8_t b : input) {
    if (small->push(b) == FrameStatus::kFrame) {
      require(small->frame().payload.size() + kFrameOverhead <= 64);
    }
  }
  return 0;
}
