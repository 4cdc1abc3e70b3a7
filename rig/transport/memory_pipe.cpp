#include "rig/transport/memory_pipe.hpp"
#include "rig/common/random.hpp"

#include <algorithm>
#include <deque>
#include <random>
#include <vector>

namespace imurig::rig {

// Not in an anonymous namespace: MemoryPipe::State (declared in the header) holds these.
namespace memory_pipe_detail {

struct Chunk {
  RigClock::time_point arrival;
  std::vector<std::uint8_t> bytes;
};

// One direction of the pipe: what the writer end sent, on its way to the reader end.
struct Direction {
  LineFaults faults;
  std::deque<Chunk> in_flight;
  RigClock::time_point line_free_at{};
  RigClock::time_point last_arrival{};
  std::uint64_t bytes_written = 0;

  // The reader's pending read, if any.
  std::span<std::uint8_t> read_buffer;
  IoHandler read_handler;
  std::unique_ptr<Timer> arrival_timer;
};

}  // namespace memory_pipe_detail

using memory_pipe_detail::Chunk;
using memory_pipe_detail::Direction;

struct MemoryPipe::State {
  EventLoop* loop;
  PipeConfig config;
  std::mt19937_64 rng;
  Direction to_device;
  Direction to_host;
  bool closed = false;
  bool link_down = false;
  LinkLossKind loss_kind = LinkLossKind::kSilent;
  std::unique_ptr<Timer> restore_timer;

  State(EventLoop& l, PipeConfig c) : loop(&l), config(std::move(c)), rng(config.seed) {
    to_device.faults = config.host_to_device;
    to_host.faults = config.device_to_host;
    to_device.arrival_timer = std::make_unique<Timer>(l);
    to_host.arrival_timer = std::make_unique<Timer>(l);
    restore_timer = std::make_unique<Timer>(l);
  }

  bool disconnected() const { return link_down && loss_kind == LinkLossKind::kDisconnect; }

  static void complete_later(EventLoop& loop, IoHandler handler, std::error_code error,
                             std::size_t bytes) {
    loop.post([handler = std::move(handler), error, bytes] { handler(error, bytes); });
  }

  void fail_read(Direction& d, std::error_code error) {
    if (!d.read_handler) return;
    d.arrival_timer->cancel();
    auto handler = std::move(d.read_handler);
    d.read_handler = nullptr;
    complete_later(*loop, std::move(handler), error, 0);
  }

  // Serves the pending read of direction d from the chunks that have arrived by now; otherwise
  // waits for the next arrival.
  void serve_read(const std::shared_ptr<State>& self, Direction& d) {
    if (!d.read_handler) return;
    const auto now = RigClock::now();
    std::size_t copied = 0;
    while (copied < d.read_buffer.size() && !d.in_flight.empty() &&
           d.in_flight.front().arrival <= now) {
      auto& chunk = d.in_flight.front().bytes;
      const std::size_t n = std::min(chunk.size(), d.read_buffer.size() - copied);
      std::copy_n(chunk.begin(), n, d.read_buffer.begin() + static_cast<std::ptrdiff_t>(copied));
      chunk.erase(chunk.begin(), chunk.begin() + static_cast<std::ptrdiff_t>(n));
      copied += n;
      if (chunk.empty()) d.in_flight.pop_front();
    }
    if (copied > 0) {
      auto handler = std::move(d.read_handler);
      d.read_handler = nullptr;
      complete_later(*loop, std::move(handler), {}, copied);
      return;
    }
    if (d.in_flight.empty()) return;  // a later write will serve it
    d.arrival_timer->expires_at(d.in_flight.front().arrival);
    std::weak_ptr<State> weak = self;
    Direction* dir = &d;
    d.arrival_timer->async_wait([weak, dir](const boost::system::error_code& ec) {
      if (ec) return;
      if (auto s = weak.lock()) s->serve_read(s, *dir);
    });
  }

  void write(const std::shared_ptr<State>& self, Direction& d, std::span<const std::uint8_t> data,
             IoHandler handler) {
    if (closed) return complete_later(*loop, std::move(handler), TransportErrc::kClosed, 0);
    if (disconnected()) {
      return complete_later(*loop, std::move(handler), TransportErrc::kLinkDown, 0);
    }
    const auto now = RigClock::now();
    auto done_at = now;
    if (config.baud > 0) {
      const auto start = std::max(now, d.line_free_at);
      const double seconds = static_cast<double>(data.size()) * 10.0 / config.baud;
      done_at = start + std::chrono::duration_cast<RigClock::duration>(
                            std::chrono::duration<double>(seconds));
      d.line_free_at = done_at;
    }
    d.bytes_written += data.size();
    if (!link_down) {
      auto arrival = done_at + config.latency;
      if (config.latency_jitter.count() > 0) {
        arrival += RigClock::duration(static_cast<RigClock::duration::rep>(
            uniform01(rng) * static_cast<double>(config.latency_jitter.count())));
      }
      arrival = std::max(arrival, d.last_arrival);
      d.last_arrival = arrival;
      Chunk chunk{arrival, {}};
      chunk.bytes.reserve(data.size());
      for (std::uint8_t byte : data) {
        if (d.faults.drop_rate > 0 && uniform01(rng) < d.faults.drop_rate) continue;
        if (d.faults.corrupt_rate > 0 && uniform01(rng) < d.faults.corrupt_rate) {
          byte ^= static_cast<std::uint8_t>(1 + rng() % 255);
        }
        chunk.bytes.push_back(byte);
      }
      if (!chunk.bytes.empty()) d.in_flight.push_back(std::move(chunk));
    }
    const std::size_t n = data.size();
    if (done_at > now) {
      auto timer = std::make_shared<Timer>(*loop);
      timer->expires_at(done_at);
      timer->async_wait([timer, handler = std::move(handler), n](const boost::system::error_code&) {
        handler({}, n);
      });
    } else {
      complete_later(*loop, std::move(handler), {}, n);
    }
    serve_read(self, d);
  }

  void read(const std::shared_ptr<State>& self, Direction& d, std::span<std::uint8_t> buffer,
            IoHandler handler) {
    if (closed) return complete_later(*loop, std::move(handler), TransportErrc::kClosed, 0);
    if (disconnected()) {
      return complete_later(*loop, std::move(handler), TransportErrc::kLinkDown, 0);
    }
    if (d.read_handler) {
      return complete_later(*loop, std::move(handler), TransportErrc::kAborted, 0);
    }
    d.read_buffer = buffer;
    d.read_handler = std::move(handler);
    serve_read(self, d);
  }
};

namespace {

class PipeEnd final : public ByteStream {
 public:
  PipeEnd(std::shared_ptr<MemoryPipe::State> state, bool device)
      : state_(std::move(state)), device_(device) {}
  ~PipeEnd() override { cancel(); }

  void async_read_some(std::span<std::uint8_t> buffer, IoHandler handler) override {
    state_->read(state_, incoming(), buffer, std::move(handler));
  }
  void async_write(std::span<const std::uint8_t> data, IoHandler handler) override {
    state_->write(state_, outgoing(), data, std::move(handler));
  }
  void cancel() override { state_->fail_read(incoming(), TransportErrc::kAborted); }
  void close() override {
    state_->closed = true;
    state_->fail_read(state_->to_device, TransportErrc::kClosed);
    state_->fail_read(state_->to_host, TransportErrc::kClosed);
  }
  bool is_open() const override { return !state_->closed; }
  std::string describe() const override {
    return "sim:" + state_->config.name + (device_ ? "/device" : "");
  }

 private:
  Direction& incoming() { return device_ ? state_->to_device : state_->to_host; }
  Direction& outgoing() { return device_ ? state_->to_host : state_->to_device; }

  std::shared_ptr<MemoryPipe::State> state_;
  bool device_;
};

}  // namespace

MemoryPipe::MemoryPipe(EventLoop& loop, PipeConfig config)
    : state_(std::make_shared<State>(loop, std::move(config))) {}

MemoryPipe::~MemoryPipe() {
  state_->restore_timer->cancel();
  state_->to_device.arrival_timer->cancel();
  state_->to_host.arrival_timer->cancel();
}

std::unique_ptr<ByteStream> MemoryPipe::host_end() {
  return std::make_unique<PipeEnd>(state_, false);
}
std::unique_ptr<ByteStream> MemoryPipe::device_end() {
  return std::make_unique<PipeEnd>(state_, true);
}

void MemoryPipe::set_faults(LineFaults host_to_device, LineFaults device_to_host) {
  state_->to_device.faults = host_to_device;
  state_->to_host.faults = device_to_host;
}

void MemoryPipe::lose_link(RigClock::duration duration, LinkLossKind kind) {
  state_->link_down = true;
  state_->loss_kind = kind;
  // What was on the wire is lost with the link.
  state_->to_device.in_flight.clear();
  state_->to_host.in_flight.clear();
  if (kind == LinkLossKind::kDisconnect) {
    state_->fail_read(state_->to_device, TransportErrc::kLinkDown);
    state_->fail_read(state_->to_host, TransportErrc::kLinkDown);
  }
  state_->restore_timer->expires_after(duration);
  std::weak_ptr<State> weak = state_;
  state_->restore_timer->async_wait([weak](const boost::system::error_code& ec) {
    if (ec) return;
    if (auto s = weak.lock()) s->link_down = false;
  });
}

void MemoryPipe::restore_link() {
  state_->restore_timer->cancel();
  state_->link_down = false;
}

bool MemoryPipe::link_up() const {
  return !state_->link_down;
}

std::uint64_t MemoryPipe::bytes_host_to_device() const {
  return state_->to_device.bytes_written;
}
std::uint64_t MemoryPipe::bytes_device_to_host() const {
  return state_->to_host.bytes_written;
}

}  // namespace imurig::rig
