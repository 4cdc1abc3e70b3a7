// Line noise on a byte stream that the simulator does not own: a pty master, for `rig sim` (garbled
// or dropped bytes on a separate process's serial lines). In-process, MemoryPipe's LineFaults do
// the same job; this wrapper gives a simulator on a pseudo-terminal the same faults, seeded, so a
// separate process reached over a real serial path sees the same kind of noisy line as a bench
// cable.
//
// Faults apply per byte: in what the simulator writes (device → host) and in what it reads
// (host → device). A corrupted byte is XORed with a non-zero pattern; a dropped byte vanishes.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "rig/transport/byte_stream.hpp"
#include "rig/transport/memory_pipe.hpp"

namespace imurig::sim {

class LineNoiseStream final : public rig::ByteStream {
 public:
  // `inner` must outlive this stream. Throws std::invalid_argument for rates outside [0, 1].
  LineNoiseStream(rig::ByteStream& inner, rig::LineFaults device_to_host,
                  rig::LineFaults host_to_device, std::uint64_t seed);
  ~LineNoiseStream() override;
  LineNoiseStream(const LineNoiseStream&) = delete;
  LineNoiseStream& operator=(const LineNoiseStream&) = delete;

  void async_read_some(std::span<std::uint8_t> buffer, rig::IoHandler handler) override;
  void async_write(std::span<const std::uint8_t> data, rig::IoHandler handler) override;
  void cancel() override;
  void close() override;
  bool is_open() const override;
  std::string describe() const override;

  struct Counters {
    std::uint64_t corrupted = 0;
    std::uint64_t dropped = 0;
  };
  Counters counters() const;

  struct State;

 private:
  std::shared_ptr<State> state_;
};

}  // namespace imurig::sim
