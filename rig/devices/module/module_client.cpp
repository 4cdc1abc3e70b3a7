#include "rig/devices/module/module_client.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>

#include <fmt/format.h>

#include "firmware-protocol/frame.hpp"
#include "rig/common/wire_trace.hpp"

namespace imurig::rig::module {

std::string_view to_string(ClientError::Kind kind) {
  switch (kind) {
    case ClientError::Kind::kTimeout:
      return "timeout";
    case ClientError::Kind::kModule:
      return "module error";
    case ClientError::Kind::kLink:
      return "link error";
    case ClientError::Kind::kProtocol:
      return "protocol error";
    case ClientError::Kind::kVerification:
      return "verification failed";
    case ClientError::Kind::kRefused:
      return "refused";
  }
  return "error";
}

ClockFit fit_clock(std::span<const TimeSyncExchange> exchanges, double keep_fraction) {
  ClockFit fit;
  if (exchanges.empty()) return fit;
  std::vector<TimeSyncExchange> sorted(exchanges.begin(), exchanges.end());
  auto rtt_us = [](const TimeSyncExchange& e) {
    const double host_us = static_cast<double>(e.host_receive_ns - e.host_send_ns) * 1e-3;
    const double module_us = static_cast<double>(e.module_tx_us - e.module_rx_us);
    return host_us - module_us;
  };
  std::sort(sorted.begin(), sorted.end(),
            [&](const auto& a, const auto& b) { return rtt_us(a) < rtt_us(b); });
  fit.min_round_trip_us = rtt_us(sorted.front());
  // Keep the fastest (at least two): their midpoints carry the least queueing delay.
  const auto wanted = static_cast<std::size_t>(
      std::ceil(static_cast<double>(sorted.size()) * std::clamp(keep_fraction, 0.0, 1.0)));
  const std::size_t keep = std::max<std::size_t>(std::min<std::size_t>(2, sorted.size()), wanted);
  sorted.resize(keep);
  std::vector<double> x, y;  // host µs at the midpoint, module µs at the midpoint
  for (const auto& e : sorted) {
    x.push_back(static_cast<double>(e.host_send_ns + e.host_receive_ns) * 0.5e-3);
    y.push_back((static_cast<double>(e.module_rx_us) + static_cast<double>(e.module_tx_us)) * 0.5);
  }
  const double n = static_cast<double>(x.size());
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / n;
  const double my = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  // A rate needs a time base: with exchanges close together, assume the clocks tick alike.
  fit.rate = sxx > 1e6 ? sxy / sxx : 1.0;
  fit.offset_us = my - fit.rate * mx;
  double ss = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = y[i] - (fit.offset_us + fit.rate * x[i]);
    ss += r * r;
  }
  fit.residual_rms_us = std::sqrt(ss / n);
  fit.exchanges_used = x.size();
  return fit;
}

ModuleClient::ModuleClient(EventLoop& loop, ByteStream& stream, ClientOptions options)
    : loop_(loop),
      stream_(stream),
      options_(options),
      read_buffer_(8192),
      alive_(std::make_shared<bool>(true)) {
  session_ = options_.session;
  if (session_ == 0) {
    // A new process must not pick the nonce of the one before it: the OS's entropy, not a seed.
    std::random_device entropy;
    while (session_ == 0) session_ = entropy();
  }
  start_read();
}

ModuleClient::~ModuleClient() {
  *alive_ = false;
  stream_.cancel();
  // Let the cancelled read complete while its buffer still exists.
  loop_.poll();
}

std::uint16_t ModuleClient::next_request_id() {
  last_request_id_ =
      static_cast<std::uint16_t>(last_request_id_ == 65535 ? 1 : last_request_id_ + 1);
  return last_request_id_;
}

namespace {

double rig_time_now_s() {
  return std::chrono::duration<double>(RigClock::now().time_since_epoch()).count();
}

void trace_module_frame(const ByteStream& stream, trace::Direction direction, std::string_view type,
                        std::span<const std::uint8_t> encoded) {
  const std::string port = stream.describe();
  trace::record({.device = "module",
                 .port = port,
                 .direction = direction,
                 .type = type,
                 .text = {},
                 .raw = encoded,
                 .t_rig_s = rig_time_now_s()});
}

// The message type of an encoded frame, for the trace (decoded only while a trace is open).
std::string encoded_frame_type(std::span<const std::uint8_t> encoded) {
  fw::StaticFrameDecoder<> decoder;
  const auto result = decoder->feed(encoded);
  if (result.status != fw::FrameStatus::kFrame) return "unreadable";
  return std::string(fw::to_string(decoder->frame().header.type));
}

// A received frame as it was on the link: COBS is deterministic, so re-encoding the decoded frame
// gives back its bytes (with the delimiter).
std::vector<std::uint8_t> reencoded(const fw::FrameView& frame) {
  std::vector<std::uint8_t> out(fw::max_encoded_frame_size(frame.payload.size()));
  out.resize(fw::encode_frame(frame.header.type, frame.header.request_id, frame.payload, out));
  return out;
}

}  // namespace

void ModuleClient::send_frame(std::vector<std::uint8_t> frame) {
  stats_.bytes_sent += frame.size();
  if (trace::active()) {
    trace_module_frame(stream_, trace::Direction::kTx, encoded_frame_type(frame), frame);
  }
  write_queue_.push_back(std::move(frame));
  if (writing_) return;
  writing_ = true;
  auto alive = alive_;
  // Writes one queued frame after the other (a frame is never interleaved with another).
  struct Pump {
    static void next(ModuleClient* self, std::shared_ptr<bool> alive) {
      if (self->write_queue_.empty()) {
        self->writing_ = false;
        return;
      }
      auto& front = self->write_queue_.front();
      self->stream_.async_write(front, [self, alive](const std::error_code& ec, std::size_t) {
        if (!*alive) return;
        self->write_queue_.pop_front();
        if (ec && ec != TransportErrc::kAborted) self->link_error_ = ec;
        next(self, alive);
      });
    }
  };
  Pump::next(this, alive);
}

void ModuleClient::start_read() {
  if (reading_) return;
  reading_ = true;
  auto alive = alive_;
  stream_.async_read_some(read_buffer_, [this, alive](const std::error_code& ec, std::size_t n) {
    if (!*alive) return;
    reading_ = false;
    if (ec) {
      if (ec == TransportErrc::kAborted) return;
      link_error_ = ec;
      // The link may come back (a USB hiccup, a simulated loss): try again a little later.
      auto timer = std::make_shared<Timer>(loop_);
      timer->expires_after(50ms);
      timer->async_wait([this, alive, timer](const boost::system::error_code& wait_ec) {
        if (!*alive || wait_ec || !stream_.is_open()) return;
        start_read();
      });
      return;
    }
    link_error_.reset();
    on_bytes(n);
    start_read();
  });
}

void ModuleClient::on_bytes(std::size_t n) {
  stats_.bytes_received += n;
  std::span<const std::uint8_t> bytes(read_buffer_.data(), n);
  while (!bytes.empty()) {
    const auto result = decoder_->feed(bytes);
    bytes = bytes.subspan(result.consumed);
    switch (result.status) {
      case fw::FrameStatus::kNeedMore:
        break;
      case fw::FrameStatus::kFrame:
        on_frame(decoder_->frame());
        break;
      case fw::FrameStatus::kUnsupportedVersion:
        // Only an ErrorResponse has a layout we can read in another version (PROTOCOL.md §6).
        if (decoder_->frame().header.type == fw::MessageType::kErrorResponse) {
          on_frame(decoder_->frame());
        } else {
          version_mismatch_ = decoder_->frame().header;
          answers_[decoder_->frame().header.request_id] = {decoder_->frame().header, {}};
        }
        break;
      default:
        if (trace::active()) {
          trace_module_frame(stream_, trace::Direction::kRx, "rejected (CRC, COBS or length)", {});
        }
        ++stats_.frames_rejected;
        break;
    }
  }
}

void ModuleClient::on_frame(const fw::FrameView& frame) {
  ++stats_.frames_received;
  if (trace::active()) {
    trace_module_frame(stream_, trace::Direction::kRx, fw::to_string(frame.header.type),
                       reencoded(frame));
  }
  const auto& header = frame.header;
  if (header.type == fw::MessageType::kReadBlockResponse) {
    fw::ReadBlockResponse block;
    if (fw::decode_payload(frame.payload, block) == fw::DecodeStatus::kOk && on_block_) {
      on_block_(header.request_id, block);
    } else {
      ++stats_.unexpected_frames;
    }
    return;
  }
  if (header.type == fw::MessageType::kStreamSamples) {
    fw::StreamSamples samples;
    if (header.request_id == stream_id_ && on_stream_ &&
        fw::decode_payload(frame.payload, samples) == fw::DecodeStatus::kOk) {
      ++stream_frames_;
      on_stream_(samples.records);
    } else {
      ++stats_.unexpected_frames;
    }
    return;
  }
  if (header.type == fw::MessageType::kErrorResponse && on_block_error_ && header.request_id != 0 &&
      header.request_id != awaited_id_) {
    fw::ErrorResponse error;
    if (fw::decode_payload(frame.payload, error) == fw::DecodeStatus::kOk &&
        error.request_type == fw::to_byte(fw::MessageType::kReadBlockRequest)) {
      on_block_error_(header.request_id, error);
      return;
    }
  }
  if (header.request_id == 0 || !fw::is_response(header.type)) {
    ++stats_.unexpected_frames;
    return;
  }
  answers_[header.request_id] = {header, {frame.payload.begin(), frame.payload.end()}};
}

ClientError ModuleClient::error_from(const Answer& answer, fw::MessageType request) const {
  if (answer.header.version != fw::kProtocolVersion &&
      answer.header.type != fw::MessageType::kErrorResponse) {
    return {ClientError::Kind::kProtocol, fw::ErrorCode::kNone,
            fmt::format("{}: module speaks protocol version {}, this program version {}", port(),
                        answer.header.version, fw::kProtocolVersion)};
  }
  fw::ErrorResponse error;
  if (fw::decode_payload(answer.payload, error) != fw::DecodeStatus::kOk) {
    return {ClientError::Kind::kProtocol, fw::ErrorCode::kNone,
            fmt::format("{}: malformed error response to {}", port(), fw::to_string(request))};
  }
  if (error.code == fw::ErrorCode::kUnsupportedVersion) {
    return {ClientError::Kind::kProtocol, error.code,
            fmt::format("{}: module supports protocol version {}, this program speaks {}", port(),
                        error.supported_version, fw::kProtocolVersion)};
  }
  return {ClientError::Kind::kModule, error.code,
          fmt::format("{}: {} refused: {} (detail {})", port(), fw::to_string(request),
                      fw::to_string(error.code), error.detail)};
}

ClientError ModuleClient::mismatch(fw::MessageType request, const std::string& what) const {
  return {ClientError::Kind::kProtocol, fw::ErrorCode::kNone,
          fmt::format("{}: the answer to {} does not answer what was asked: {} (an answer meant "
                      "for another host session?)",
                      port(), fw::to_string(request), what)};
}

std::optional<ClientError> ModuleClient::ensure_session() {
  if (session_open_) return std::nullopt;
  auto r = identify();
  if (!r) return r.error();
  return std::nullopt;
}

template <class Req, class Resp>
Result<Resp> ModuleClient::transact(const Req& request, int* attempts_used) {
  if constexpr (fw::is_state_changing(Req::kType)) {
    if (auto e = ensure_session()) return *e;
  }
  const std::uint16_t id = next_request_id();
  std::vector<std::uint8_t> frame(fw::max_encoded_frame_size(Req::kMaxPayloadSize));
  const std::size_t size = fw::encode_message(request, id, frame);
  if (size == 0) {
    throw std::invalid_argument(fmt::format("{}: {} request does not encode (invalid field)",
                                            port(), fw::to_string(Req::kType)));
  }
  frame.resize(size);
  awaited_id_ = id;
  for (int attempt = 0; attempt <= options_.max_retries; ++attempt) {
    if (attempts_used) *attempts_used = attempt + 1;
    if (attempt == 0) {
      ++stats_.requests_sent;
    } else {
      ++stats_.retries;
    }
    send_frame(frame);
    const bool answered = loop_.run_until([&] { return answers_.count(id) > 0; },
                                          RigClock::now() + options_.answer_timeout);
    if (!answered) continue;
    Answer answer = std::move(answers_[id]);
    answers_.erase(id);
    awaited_id_ = 0;
    if (answer.header.type == Resp::kType && answer.header.version == fw::kProtocolVersion) {
      Resp response;
      const auto status = fw::decode_payload(answer.payload, response);
      if (status == fw::DecodeStatus::kOk) return response;
      return ClientError{
          ClientError::Kind::kProtocol, fw::ErrorCode::kNone,
          fmt::format("{}: malformed {} response", port(), fw::to_string(Resp::kType))};
    }
    return error_from(answer, Req::kType);
  }
  awaited_id_ = 0;
  if (link_error_) {
    return ClientError{ClientError::Kind::kLink, fw::ErrorCode::kNone,
                       fmt::format("{}: link failed during {}: {}", port(),
                                   fw::to_string(Req::kType), link_error_->message())};
  }
  return ClientError{
      ClientError::Kind::kTimeout, fw::ErrorCode::kNone,
      fmt::format(
          "{}: no answer to {} after {} attempts of {} ms", port(), fw::to_string(Req::kType),
          options_.max_retries + 1,
          std::chrono::duration_cast<std::chrono::milliseconds>(options_.answer_timeout).count())};
}

Result<fw::IdentifyResponse> ModuleClient::identify() {
  fw::IdentifyRequest request;
  request.session = session_;
  auto r = transact<fw::IdentifyRequest, fw::IdentifyResponse>(request);
  if (!r) return r;
  if (r.value().session != session_) {
    return mismatch(fw::MessageType::kIdentifyRequest,
                    fmt::format("session {:#010x}, opened {:#010x}", r.value().session, session_));
  }
  session_open_ = true;
  return r;
}

Result<fw::SensorConfig> ModuleClient::configure(const fw::SensorConfig& config) {
  fw::ConfigureRequest request;
  request.config = config;
  auto r = transact<fw::ConfigureRequest, fw::ConfigureResponse>(request);
  if (!r) return r.error();
  // The module applies exactly the configuration asked for (PROTOCOL.md §3.5).
  if (!(r.value().config == config)) {
    return mismatch(fw::MessageType::kConfigureRequest, "another configuration is active");
  }
  return r.value().config;
}

Result<fw::SensorConfig> ModuleClient::read_config() {
  auto r = transact<fw::ReadConfigRequest, fw::ReadConfigResponse>({});
  if (!r) return r.error();
  return r.value().config;
}

Result<TimeSyncExchange> ModuleClient::time_sync(bool write_marker) {
  fw::TimeSyncRequest request;
  const auto sent = RigClock::now();
  request.host_time_ns = to_ns(sent);
  request.write_marker = write_marker;
  int attempts = 0;
  auto r = transact<fw::TimeSyncRequest, fw::TimeSyncResponse>(request, &attempts);
  if (!r) return r.error();
  if (r.value().host_time_ns != request.host_time_ns) {
    return mismatch(fw::MessageType::kTimeSyncRequest,
                    fmt::format("host time {} ns echoed, sent {} ns", r.value().host_time_ns,
                                request.host_time_ns));
  }
  if (attempts > 1) {
    // The answer may belong to an earlier transmission (§4.2): its stamps can't be trusted.
    return ClientError{ClientError::Kind::kTimeout, fw::ErrorCode::kNone,
                       fmt::format("{}: time sync answered only after a retry", port())};
  }
  TimeSyncExchange e;
  e.host_send_ns = to_ns(sent);
  e.host_receive_ns = to_ns(RigClock::now());
  e.module_rx_us = r.value().module_rx_us;
  e.module_tx_us = r.value().module_tx_us;
  return e;
}

Result<ClockFit> ModuleClient::sync_clock(int count, std::vector<TimeSyncExchange>* exchanges) {
  std::vector<TimeSyncExchange> got;
  ClientError last{ClientError::Kind::kTimeout, fw::ErrorCode::kNone, port() + ": no time sync"};
  for (int i = 0; i < count; ++i) {
    auto e = time_sync(false);
    if (e) {
      got.push_back(e.value());
    } else {
      last = e.error();
    }
  }
  if (got.empty()) return last;
  if (exchanges) *exchanges = got;
  return fit_clock(got);
}

Result<fw::StartRecordingResponse> ModuleClient::start_recording(const std::string& name,
                                                                 std::uint32_t duration_ms) {
  if (!fw::is_valid_recording_name(name)) {
    throw std::invalid_argument(
        fmt::format("recording name '{}' is invalid: 1–31 characters of A-Z a-z 0-9 . _ -, not "
                    "starting with '.'",
                    name));
  }
  fw::StartRecordingRequest request;
  request.name.assign(name);
  request.duration_ms = duration_ms;
  auto r = transact<fw::StartRecordingRequest, fw::StartRecordingResponse>(request);
  if (!r) return r;
  if (r.value().name != request.name || r.value().duration_ms != duration_ms) {
    return mismatch(fw::MessageType::kStartRecordingRequest,
                    fmt::format("recording '{}' for {} ms started, asked '{}' for {} ms",
                                r.value().name.view(), r.value().duration_ms, name, duration_ms));
  }
  return r;
}

Result<fw::StopRecordingResponse> ModuleClient::stop_recording() {
  auto r = transact<fw::StopRecordingRequest, fw::StopRecordingResponse>({});
  if (!r) return r;
  if (r.value().was_recording && (r.value().recording.flags & fw::kRecordingActive) != 0) {
    return mismatch(
        fw::MessageType::kStopRecordingRequest,
        fmt::format("recording '{}' reported still active", r.value().recording.name.view()));
  }
  return r;
}

Result<fw::StatusResponse> ModuleClient::status() {
  return transact<fw::StatusRequest, fw::StatusResponse>({});
}

Result<std::vector<fw::RecordingInfo>> ModuleClient::list_recordings() {
  // Pages must share one generation; if it changes mid-listing, start over (PROTOCOL.md §3).
  for (int restart = 0; restart < 5; ++restart) {
    std::vector<fw::RecordingInfo> all;
    std::optional<std::uint32_t> generation;
    bool consistent = true;
    for (;;) {
      fw::ListRecordingsRequest request;
      request.first_index = static_cast<std::uint16_t>(all.size());
      auto page = transact<fw::ListRecordingsRequest, fw::ListRecordingsResponse>(request);
      if (!page) return page.error();
      if (page.value().first_index != request.first_index) {
        return mismatch(fw::MessageType::kListRecordingsRequest,
                        fmt::format("page from {} answered, asked from {}",
                                    page.value().first_index, request.first_index));
      }
      if (generation && *generation != page.value().generation) {
        consistent = false;
        break;
      }
      generation = page.value().generation;
      for (const auto& info : page.value().page()) all.push_back(info);
      if (page.value().count == 0 || all.size() >= page.value().total) break;
    }
    if (consistent) return all;
  }
  return ClientError{ClientError::Kind::kProtocol, fw::ErrorCode::kNone,
                     port() + ": recording list kept changing while being read"};
}

Result<Done> ModuleClient::delete_recording(const std::string& name) {
  fw::DeleteRecordingRequest request;
  if (!request.name.assign(name)) {
    throw std::invalid_argument(
        fmt::format("recording name '{}' is longer than 31 characters", name));
  }
  auto r = transact<fw::DeleteRecordingRequest, fw::DeleteRecordingResponse>(request);
  if (!r) return r.error();
  if (r.value().name != request.name) {
    return mismatch(fw::MessageType::kDeleteRecordingRequest,
                    fmt::format("recording '{}' deleted, asked '{}'", r.value().name.view(), name));
  }
  return Done{};
}

Result<std::uint32_t> ModuleClient::stream(
    RigClock::duration duration, std::uint16_t decimation,
    const std::function<void(std::span<const std::uint8_t>)>& on_records) {
  fw::StreamStartRequest start;
  start.decimation = std::max<std::uint16_t>(1, decimation);
  start.duration_ms = static_cast<std::uint32_t>(
      std::chrono::duration_cast<std::chrono::milliseconds>(duration).count());
  // The session first: its Identify must not take the id the stream frames will carry.
  if (auto e = ensure_session()) return *e;
  stream_frames_ = 0;
  on_stream_ = on_records;
  stream_id_ = static_cast<std::uint16_t>(last_request_id_ == 65535 ? 1 : last_request_id_ + 1);
  auto r = transact<fw::StreamStartRequest, fw::StreamStartResponse>(start);
  if (!r) {
    on_stream_ = nullptr;
    return r.error();
  }
  if (r.value().decimation != start.decimation || r.value().duration_ms != start.duration_ms) {
    on_stream_ = nullptr;
    return mismatch(fw::MessageType::kStreamStartRequest,
                    fmt::format("stream of every {}. sample for {} ms started, asked {} for {} ms",
                                r.value().decimation, r.value().duration_ms, start.decimation,
                                start.duration_ms));
  }
  loop_.run_for(duration);
  auto stop = transact<fw::StreamStopRequest, fw::StreamStopResponse>({});
  on_stream_ = nullptr;
  stream_id_ = 0;
  if (!stop) return stop.error();
  return stream_frames_;
}

std::uint16_t ModuleClient::send_read_block(const fw::ReadBlockRequest& request) {
  const std::uint16_t id = next_request_id();
  std::vector<std::uint8_t> frame(
      fw::max_encoded_frame_size(fw::ReadBlockRequest::kMaxPayloadSize));
  const std::size_t size = fw::encode_message(request, id, frame);
  if (size == 0) throw std::invalid_argument(port() + ": ReadBlock request does not encode");
  frame.resize(size);
  ++stats_.requests_sent;
  send_frame(std::move(frame));
  return id;
}

void ModuleClient::set_block_handlers(BlockHandler on_block, ErrorHandler on_error) {
  on_block_ = std::move(on_block);
  on_block_error_ = std::move(on_error);
}

}  // namespace imurig::rig::module
