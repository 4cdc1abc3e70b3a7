#include "rig/transport/byte_stream.hpp"

#include <memory>

namespace imurig::rig {
namespace {

class TransportCategory final : public std::error_category {
 public:
  const char* name() const noexcept override { return "transport"; }
  std::string message(int value) const override {
    switch (static_cast<TransportErrc>(value)) {
      case TransportErrc::kTimeout:
        return "timed out";
      case TransportErrc::kAborted:
        return "operation cancelled";
      case TransportErrc::kClosed:
        return "stream closed";
      case TransportErrc::kLinkDown:
        return "link down";
    }
    return "unknown transport error";
  }
};

// Runs one asynchronous operation to completion or timeout. The completion flag lives on the
// heap so a handler that runs after a timeout (the cancellation) never touches a dead frame.
template <typename Start>
IoResult run_with_timeout(EventLoop& loop, ByteStream& stream, RigClock::duration timeout,
                          Start start) {
  struct Outcome {
    bool done = false;
    IoResult result;
  };
  auto outcome = std::make_shared<Outcome>();
  start([outcome](const std::error_code& error, std::size_t bytes) {
    outcome->done = true;
    outcome->result = {error, bytes};
  });
  if (loop.run_until([&] { return outcome->done; }, RigClock::now() + timeout)) {
    return outcome->result;
  }
  // Timed out: cancel, and wait for the cancelled handler so the caller's buffer is released.
  stream.cancel();
  loop.run_until([&] { return outcome->done; }, RigClock::now() + std::chrono::seconds(1));
  if (outcome->done && outcome->result.bytes > 0 && !outcome->result.error) return outcome->result;
  return {make_error_code(TransportErrc::kTimeout), outcome->result.bytes};
}

}  // namespace

const std::error_category& transport_category() noexcept {
  static const TransportCategory category;
  return category;
}

std::error_code make_error_code(TransportErrc e) noexcept {
  return {static_cast<int>(e), transport_category()};
}

IoResult read_some(EventLoop& loop, ByteStream& stream, std::span<std::uint8_t> buffer,
                   RigClock::duration timeout) {
  return run_with_timeout(loop, stream, timeout, [&](IoHandler handler) {
    stream.async_read_some(buffer, std::move(handler));
  });
}

IoResult write_all(EventLoop& loop, ByteStream& stream, std::span<const std::uint8_t> data,
                   RigClock::duration timeout) {
  return run_with_timeout(loop, stream, timeout,
                          [&](IoHandler handler) { stream.async_write(data, std::move(handler)); });
}

}  // namespace imurig::rig
