#include "rig/sim/line_noise_stream.hpp"
#include "rig/common/random.hpp"

#include <random>
#include <stdexcept>
#include <vector>

namespace imurig::sim {
namespace {

void check_rates(const rig::LineFaults& f, const char* direction) {
  auto bad = [](double r) { return !(r >= 0.0 && r <= 1.0); };
  if (bad(f.corrupt_rate) || bad(f.drop_rate)) {
    throw std::invalid_argument(std::string("line noise ") + direction +
                                ": corrupt_rate and drop_rate must be in [0, 1]");
  }
}

}  // namespace

// Shared with the pending handlers: the inner stream may complete after this wrapper is gone.
struct LineNoiseStream::State {
  rig::ByteStream* inner = nullptr;
  rig::LineFaults out_faults;  // device → host
  rig::LineFaults in_faults;   // host → device
  std::mt19937_64 rng;
  std::vector<std::uint8_t> write_buffer;
  Counters counters;
  bool alive = true;

  // Applies `f` to bytes[0, n) in place; returns how many bytes are left.
  std::size_t apply(const rig::LineFaults& f, std::uint8_t* bytes, std::size_t n) {
    if (f.corrupt_rate <= 0.0 && f.drop_rate <= 0.0) return n;
    std::size_t kept = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (f.drop_rate > 0.0 && uniform01(rng) < f.drop_rate) {
        ++counters.dropped;
        continue;
      }
      std::uint8_t b = bytes[i];
      if (f.corrupt_rate > 0.0 && uniform01(rng) < f.corrupt_rate) {
        b = static_cast<std::uint8_t>(b ^ static_cast<std::uint8_t>(1 + rng() % 255));
        ++counters.corrupted;
      }
      bytes[kept++] = b;
    }
    return kept;
  }

  void read(std::span<std::uint8_t> buffer, rig::IoHandler handler,
            const std::shared_ptr<State>& self) {
    inner->async_read_some(buffer, [self, buffer, handler = std::move(handler)](
                                       const std::error_code& ec, std::size_t n) mutable {
      if (!self->alive) return handler(make_error_code(rig::TransportErrc::kAborted), 0);
      if (ec) return handler(ec, n);
      const std::size_t kept = self->apply(self->in_faults, buffer.data(), n);
      // Every byte of this read was lost on the line: the reader is still waiting for one.
      if (kept == 0) return self->read(buffer, std::move(handler), self);
      handler(ec, kept);
    });
  }
};

LineNoiseStream::LineNoiseStream(rig::ByteStream& inner, rig::LineFaults device_to_host,
                                 rig::LineFaults host_to_device, std::uint64_t seed)
    : state_(std::make_shared<State>()) {
  check_rates(device_to_host, "device to host");
  check_rates(host_to_device, "host to device");
  state_->inner = &inner;
  state_->out_faults = device_to_host;
  state_->in_faults = host_to_device;
  state_->rng.seed(seed);
}

LineNoiseStream::~LineNoiseStream() {
  state_->alive = false;
  state_->inner->cancel();
}

void LineNoiseStream::async_read_some(std::span<std::uint8_t> buffer, rig::IoHandler handler) {
  state_->read(buffer, std::move(handler), state_);
}

void LineNoiseStream::async_write(std::span<const std::uint8_t> data, rig::IoHandler handler) {
  State& s = *state_;
  s.write_buffer.assign(data.begin(), data.end());
  s.write_buffer.resize(s.apply(s.out_faults, s.write_buffer.data(), s.write_buffer.size()));
  const std::size_t asked = data.size();
  s.inner->async_write(s.write_buffer, [self = state_, asked, handler = std::move(handler)](
                                           const std::error_code& ec, std::size_t n) {
    // The caller handed `asked` bytes to the line; what the line lost is not its business.
    handler(ec, ec ? n : asked);
  });
}

void LineNoiseStream::cancel() {
  state_->inner->cancel();
}
void LineNoiseStream::close() {
  state_->inner->close();
}
bool LineNoiseStream::is_open() const {
  return state_->inner->is_open();
}
std::string LineNoiseStream::describe() const {
  return state_->inner->describe() + " (with line noise)";
}
LineNoiseStream::Counters LineNoiseStream::counters() const {
  return state_->counters;
}

}  // namespace imurig::sim
