// Test-only host side for the simulated module: sends raw protocol frames through the host end
// of a MemoryPipe and collects the module's frames, running the EventLoop on virtual time. Not
// the module client (rig/devices/module/ is someone else's): just enough to drive the firmware.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "firmware-protocol/crc32.hpp"
#include "firmware-protocol/crc32c.hpp"
#include "firmware-protocol/frame_decoder.hpp"
#include "firmware-protocol/message_codec.hpp"
#include "firmware-protocol/recording_reader.hpp"
#include "rig/transport/byte_stream.hpp"
#include "rig/transport/event_loop.hpp"

namespace imurig::sim::test {

using namespace std::chrono_literals;

struct RxFrame {
  fw::FrameHeader header;
  std::vector<std::uint8_t> payload;
  fw::FrameView view() const { return fw::FrameView{header, payload}; }
};

class ModuleTestLink {
 public:
  ModuleTestLink(rig::EventLoop& loop, std::unique_ptr<rig::ByteStream> host)
      : loop_(loop), host_(std::move(host)) {
    read();
  }
  ~ModuleTestLink() {
    alive_.reset();
    host_->cancel();
  }

  std::uint16_t next_id() {
    if (++id_ == 0) id_ = 1;
    return id_;
  }

  void send_bytes(std::span<const std::uint8_t> bytes) {
    const rig::IoResult r = rig::write_all(loop_, *host_, bytes, 1s);
    ASSERT_FALSE(r.error) << r.error.message();
  }

  template <class M>
  std::vector<std::uint8_t> encode(const M& msg, std::uint16_t id) {
    std::vector<std::uint8_t> out(fw::max_encoded_frame_size(M::kMaxPayloadSize));
    out.resize(fw::encode_message(msg, id, out));
    return out;
  }

  template <class M>
  void send(const M& msg, std::uint16_t id) {
    send_bytes(encode(msg, id));
  }

  /// The first received frame with request id `id` that is not a stream frame (removed from
  /// the queue), or nullopt after `timeout` of rig time.
  std::optional<RxFrame> wait_frame(std::uint16_t id, rig::RigClock::duration timeout = 500ms) {
    std::optional<RxFrame> found;
    auto take = [&] {
      for (auto it = frames_.begin(); it != frames_.end(); ++it) {
        if (it->header.request_id == id && it->header.type != fw::MessageType::kStreamSamples) {
          found = std::move(*it);
          frames_.erase(it);
          return true;
        }
      }
      return false;
    };
    loop_.run_until(take, rig::RigClock::now() + timeout);
    return found;
  }

  /// Sends `req` with a new id and decodes the answer as Resp; nullopt (and last_error()) if
  /// the module answered an ErrorResponse or nothing.
  template <class Resp, class Req>
  std::optional<Resp> call(const Req& req, rig::RigClock::duration timeout = 500ms) {
    const std::uint16_t id = next_id();
    send(req, id);
    return receive<Resp>(id, timeout);
  }

  template <class Resp>
  std::optional<Resp> receive(std::uint16_t id, rig::RigClock::duration timeout = 500ms) {
    last_error_.reset();
    held_ = wait_frame(id, timeout);
    if (!held_) return std::nullopt;
    if (held_->header.type == fw::MessageType::kErrorResponse) {
      fw::ErrorResponse e;
      if (fw::decode_message(held_->view(), e) == fw::DecodeStatus::kOk) last_error_ = e;
      return std::nullopt;
    }
    Resp r;
    if (fw::decode_message(held_->view(), r) != fw::DecodeStatus::kOk) return std::nullopt;
    return r;
  }

  /// Sends `req` and expects an ErrorResponse; returns its code (kNone if none came).
  template <class Req>
  fw::ErrorCode error_of(const Req& req, rig::RigClock::duration timeout = 500ms) {
    const std::uint16_t id = next_id();
    send(req, id);
    const std::optional<RxFrame> f = wait_frame(id, timeout);
    if (!f || f->header.type != fw::MessageType::kErrorResponse) return fw::ErrorCode::kNone;
    fw::ErrorResponse e;
    if (fw::decode_message(f->view(), e) != fw::DecodeStatus::kOk) return fw::ErrorCode::kNone;
    return e.code;
  }

  const std::optional<fw::ErrorResponse>& last_error() const { return last_error_; }

  /// Every RecordingInfo of the listing (all pages).
  std::vector<fw::RecordingInfo> list() {
    std::vector<fw::RecordingInfo> all;
    fw::ListRecordingsRequest req;
    for (;;) {
      auto page = call<fw::ListRecordingsResponse>(req);
      if (!page) return {};
      for (const auto& e : page->page()) all.push_back(e);
      req.first_index = static_cast<std::uint16_t>(req.first_index + page->count);
      if (page->count == 0 || req.first_index >= page->total) return all;
    }
  }

  std::optional<fw::RecordingInfo> find(const std::string& name) {
    for (const auto& e : list()) {
      if (e.name.view() == name) return e;
    }
    return std::nullopt;
  }

  /// Downloads a whole file with ReadBlock ranges of `blocks_per_request` blocks, re-requesting
  /// what did not arrive; empty if it could not. `requests` counts the ReadBlock requests sent.
  std::vector<std::uint8_t> download(const std::string& name, std::uint32_t size,
                                     std::uint16_t block_size = 4096,
                                     std::uint32_t blocks_per_request = 16,
                                     int* requests = nullptr) {
    std::vector<std::uint8_t> file(size);
    std::map<std::uint32_t, std::uint32_t> have;  // offset → length
    auto missing = [&]() -> std::optional<std::uint32_t> {
      std::uint32_t pos = 0;
      for (const auto& [off, len] : have) {
        if (off > pos) return pos;
        pos = std::max(pos, off + len);
      }
      if (pos < size) return pos;
      return std::nullopt;
    };
    for (int attempt = 0; attempt < 10'000; ++attempt) {
      const std::optional<std::uint32_t> hole = missing();
      if (!hole) return file;
      fw::ReadBlockRequest req;
      req.name.assign(name);
      req.offset = *hole;
      req.length = block_size * blocks_per_request;
      req.block_size = block_size;
      const std::uint16_t id = next_id();
      send(req, id);
      if (requests != nullptr) ++*requests;
      for (;;) {
        const std::optional<RxFrame> f = wait_frame(id, 500ms);
        if (!f) break;
        if (f->header.type != fw::MessageType::kReadBlockResponse) break;
        fw::ReadBlockResponse b;
        if (fw::decode_message(f->view(), b) != fw::DecodeStatus::kOk) break;
        if (b.file_size != size) return {};
        std::copy(b.data.begin(), b.data.end(), file.begin() + b.offset);
        if (!b.data.empty()) have[b.offset] = static_cast<std::uint32_t>(b.data.size());
        if (b.data.size() < block_size || b.offset + b.data.size() >= req.offset + req.length) {
          break;  // the request's last block
        }
      }
    }
    return {};
  }

  /// Stream frames received so far (removed from the queue).
  std::vector<RxFrame> take_stream_frames() {
    std::vector<RxFrame> out;
    for (auto it = frames_.begin(); it != frames_.end();) {
      if (it->header.type == fw::MessageType::kStreamSamples) {
        out.push_back(std::move(*it));
        it = frames_.erase(it);
      } else {
        ++it;
      }
    }
    return out;
  }

  std::size_t pending_frames() const { return frames_.size(); }
  const fw::FrameDecoderStats& decoder_stats() const { return decoder_->stats(); }
  /// Raw bytes of the last frame received for `receive`/`call` (for byte-exact comparisons).
  const std::optional<RxFrame>& held() const { return held_; }

 private:
  void read() {
    host_->async_read_some(
        buf_, [this, weak = std::weak_ptr<int>(alive_)](const std::error_code& ec, std::size_t n) {
          if (weak.expired()) return;
          if (ec) {
            if (!host_->is_open()) return;
            retry_ = std::make_unique<rig::Timer>(loop_);
            retry_->expires_after(5ms);
            retry_->async_wait([this, weak](const boost::system::error_code& e) {
              if (!e && !weak.expired()) read();
            });
            return;
          }
          std::span<const std::uint8_t> bytes(buf_.data(), n);
          while (!bytes.empty()) {
            const auto r = decoder_->feed(bytes);
            bytes = bytes.subspan(r.consumed);
            if (r.status == fw::FrameStatus::kFrame) {
              const fw::FrameView& v = decoder_->frame();
              frames_.push_back(RxFrame{v.header, {v.payload.begin(), v.payload.end()}});
            }
          }
          read();
        });
  }

  rig::EventLoop& loop_;
  std::unique_ptr<rig::ByteStream> host_;
  std::shared_ptr<int> alive_ = std::make_shared<int>(0);
  std::array<std::uint8_t, 8192> buf_{};
  fw::StaticFrameDecoder<> decoder_;
  std::deque<RxFrame> frames_;
  std::unique_ptr<rig::Timer> retry_;
  std::uint16_t id_ = 0;
  std::optional<fw::ErrorResponse> last_error_;
  std::optional<RxFrame> held_;
};

/// What a recording decodes to, for assertions.
struct DecodedFile final : fw::rec::RecordVisitor {
  fw::rec::RecordingHeader header;
  std::vector<std::int64_t> imu_us;
  std::vector<fw::rec::ImuRecord> imu;
  std::vector<std::int64_t> mag_us;
  std::vector<std::int64_t> temp_us;
  std::vector<fw::rec::MarkerRecord> markers;
  std::vector<fw::rec::EventRecord> events;
  fw::rec::ReadReport report;

  void on_header(const fw::rec::RecordingHeader& h) override { header = h; }
  void on_imu(const fw::rec::ImuRecord& r, std::int64_t t) override {
    imu_us.push_back(t);
    imu.push_back(r);
  }
  void on_mag(const fw::rec::MagRecord&, std::int64_t t) override { mag_us.push_back(t); }
  void on_temperature(const fw::rec::TemperatureRecord&, std::int64_t t) override {
    temp_us.push_back(t);
  }
  void on_marker(const fw::rec::MarkerRecord& r, std::int64_t) override { markers.push_back(r); }
  void on_event(const fw::rec::EventRecord& r, std::int64_t) override { events.push_back(r); }
};

inline DecodedFile decode_file(std::span<const std::uint8_t> bytes) {
  DecodedFile d;
  d.report = fw::rec::read_recording(bytes, d);
  return d;
}

// The file check value a listing reports (PROTOCOL.md §3.10).
inline std::uint32_t crc_of(std::span<const std::uint8_t> bytes) {
  return fw::crc32c(bytes);
}

}  // namespace imurig::sim::test
