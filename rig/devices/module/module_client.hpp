// Host end of the module protocol (firmware-protocol/PROTOCOL.md) over any ByteStream: a serial
// port at the bench, an in-process pipe to the simulated module in tests. Blocking calls for the
// engine thread; each runs the EventLoop until its answer arrives (so simulators keep running).
//
// Retries follow PROTOCOL.md §4: a retry reuses the request id and payload, so state-changing
// requests are answered from the module's response cache and never executed twice. Each client
// is one host session (§4.2): before its first state-changing request it sends Identify with a
// random session nonce, so the module forgets the answers cached for an earlier host process
// (which used the same request ids). Every answer is checked against what was asked (the echoed
// name, duration, host time, configuration, page): a mismatch is a protocol error, never taken
// for success.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "firmware-protocol/frame_decoder.hpp"
#include "firmware-protocol/message_codec.hpp"
#include "rig/devices/module/module_result.hpp"
#include "rig/transport/byte_stream.hpp"

namespace imurig::rig::module {

using namespace std::chrono_literals;

struct ClientOptions {
  RigClock::duration answer_timeout = 250ms;  // PROTOCOL.md §4.1 suggestion
  int max_retries = 5;
  std::uint32_t session = 0;  // host session nonce (PROTOCOL.md §4.2); 0: drawn at random
};

struct ClientStats {
  std::uint64_t requests_sent = 0;  // first transmissions
  std::uint64_t retries = 0;
  std::uint64_t frames_received = 0;
  std::uint64_t frames_rejected = 0;    // COBS / CRC / length errors on the link
  std::uint64_t unexpected_frames = 0;  // unknown type or no request waiting for it
  std::uint64_t bytes_sent = 0;
  std::uint64_t bytes_received = 0;
};

// One time-sync exchange on the host clock (RigClock) and the module clock (µs).
struct TimeSyncExchange {
  std::int64_t host_send_ns = 0;
  std::int64_t host_receive_ns = 0;
  std::uint64_t module_rx_us = 0;
  std::uint64_t module_tx_us = 0;
};

// module_us ≈ offset_us + rate · host_s · 1e6, fitted over the exchanges with the shortest round
// trips (their midpoints are the most precise), as NTP-style filters do.
struct ClockFit {
  double offset_us = 0.0;
  double rate = 1.0;  // module µs per host µs (1 + ppm·1e-6)
  double min_round_trip_us = 0.0;
  double residual_rms_us = 0.0;
  std::size_t exchanges_used = 0;
};
// `keep_fraction` of the exchanges (at least two), the fastest, enter the fit.
ClockFit fit_clock(std::span<const TimeSyncExchange> exchanges, double keep_fraction = 0.5);

class ModuleClient {
 public:
  ModuleClient(EventLoop& loop, ByteStream& stream, ClientOptions options = {});
  ~ModuleClient();
  ModuleClient(const ModuleClient&) = delete;
  ModuleClient& operator=(const ModuleClient&) = delete;

  Result<fw::IdentifyResponse> identify();
  Result<fw::SensorConfig> configure(const fw::SensorConfig& config);
  Result<fw::SensorConfig> read_config();
  Result<TimeSyncExchange> time_sync(bool write_marker);
  // `count` exchanges, fitted. Exchanges answered only after a retry are discarded (§4.2).
  Result<ClockFit> sync_clock(int count, std::vector<TimeSyncExchange>* exchanges = nullptr);
  Result<fw::StartRecordingResponse> start_recording(const std::string& name,
                                                     std::uint32_t duration_ms = 0);
  Result<fw::StopRecordingResponse> stop_recording();
  Result<fw::StatusResponse> status();
  Result<std::vector<fw::RecordingInfo>> list_recordings();
  Result<Done> delete_recording(const std::string& name);
  // Streams live samples for `duration`; on_records gets each frame's records (recording_format
  // records, iterate with fw::rec::RecordCursor). Returns the number of frames received.
  Result<std::uint32_t> stream(
      RigClock::duration duration, std::uint16_t decimation,
      const std::function<void(std::span<const std::uint8_t>)>& on_records);

  // ---- for the download engine -----------------------------------------------------------------
  // Sends a ReadBlock request without waiting; blocks answering it arrive through on_block.
  std::uint16_t send_read_block(const fw::ReadBlockRequest& request);
  using BlockHandler = std::function<void(std::uint16_t request_id, const fw::ReadBlockResponse&)>;
  using ErrorHandler = std::function<void(std::uint16_t request_id, const fw::ErrorResponse&)>;
  void set_block_handlers(BlockHandler on_block, ErrorHandler on_error);

  EventLoop& loop() { return loop_; }
  const ClientStats& stats() const { return stats_; }
  std::string port() const { return stream_.describe(); }
  bool link_failed() const { return link_error_.has_value(); }

 private:
  struct Answer {
    fw::FrameHeader header;
    std::vector<std::uint8_t> payload;
  };

  template <class Req, class Resp>
  Result<Resp> transact(const Req& request, int* attempts_used = nullptr);
  // Opens this client's session on the module once (Identify with the nonce).
  std::optional<ClientError> ensure_session();
  ClientError mismatch(fw::MessageType request, const std::string& what) const;
  std::uint16_t next_request_id();
  void send_frame(std::vector<std::uint8_t> frame);
  void start_read();
  void on_bytes(std::size_t n);
  void on_frame(const fw::FrameView& frame);
  ClientError error_from(const Answer& answer, fw::MessageType request) const;

  EventLoop& loop_;
  ByteStream& stream_;
  ClientOptions options_;
  ClientStats stats_;
  fw::StaticFrameDecoder<> decoder_;
  std::vector<std::uint8_t> read_buffer_;
  bool reading_ = false;
  std::shared_ptr<bool> alive_;
  std::optional<std::error_code> link_error_;
  std::uint16_t last_request_id_ = 0;
  std::uint32_t session_ = 0;
  bool session_open_ = false;
  std::map<std::uint16_t, Answer> answers_;  // by request id, for the waiting transact()
  std::uint16_t awaited_id_ = 0;
  std::uint16_t stream_id_ = 0;
  std::function<void(std::span<const std::uint8_t>)> on_stream_;
  std::uint32_t stream_frames_ = 0;
  BlockHandler on_block_;
  ErrorHandler on_block_error_;
  // Writes queue up so a frame is never interleaved with another.
  std::deque<std::vector<std::uint8_t>> write_queue_;
  bool writing_ = false;
  std::optional<fw::FrameHeader> version_mismatch_;
};

}  // namespace imurig::rig::module
