// The module's hardware interface: everything the firmware core (module.hpp) needs from a board.
// The Arduino Due sketch implements it with Wire, SD and SerialUSB (firmware-protocol/arduino/);
// the simulated module implements it on virtual time (rig/sim/module/). Freestanding: no
// exceptions, RTTI or heap; interfaces have protected non-virtual destructors so no deleting
// destructor (and no operator delete) is ever referenced on the Due.
//
// Two execution contexts use the HAL (docs/firmware.md, "Scheduling"):
//  - the sampling context: Module::on_sample_timer(), the board's timer interrupt. It uses only
//    Clock::now_us(), RegisterBus and SampleTimer::arm().
//  - the main context: Module::poll(), called continuously by the board's loop(). Everything else.
// The main context never touches the RegisterBus while sampling is armed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "firmware-protocol/fixed_string.hpp"

namespace imurig::fw::hal {

enum class Status : std::uint8_t {
  kOk = 0,
  kNack,      // I2C: the device did not acknowledge (not responding)
  kIoError,   // bus or card error
  kNoSpace,   // storage full
  kNotFound,  // no such file
  kExists,    // create: the file exists
  kBusy,      // another file is open for writing
};

/// Free-running µs clock. 32-bit ticks wrap every 2^32 µs (71.6 min); the core extends them.
class Clock {
 public:
  virtual std::uint32_t now_us() = 0;
  /// Busy-waits (main context only; used while the BNO055 is reset, before sampling starts).
  virtual void delay_us(std::uint32_t us) = 0;

 protected:
  ~Clock() = default;
};

/// One-shot alarm that calls Module::on_sample_timer() in interrupt context at a tick.
class SampleTimer {
 public:
  /// Fires at `tick` (at once if `tick` is not in the future, i.e. within 2^31 µs before now).
  /// Re-arming replaces the previous alarm. Called from both contexts.
  virtual void arm(std::uint32_t tick) = 0;
  virtual void disarm() = 0;
  /// Masks / unmasks the sample interrupt (main context; short critical sections without HAL
  /// I/O inside). A sample that falls due while masked fires at unmask.
  virtual void lock() = 0;
  virtual void unlock() = 0;

 protected:
  ~SampleTimer() = default;
};

/// Register access to the IMU (I2C address fixed by the board).
class RegisterBus {
 public:
  /// Reads out.size() consecutive registers from `reg` (auto-increment burst).
  virtual Status read(std::uint8_t reg, std::span<std::uint8_t> out) = 0;
  /// Writes consecutive registers from `reg`.
  virtual Status write(std::uint8_t reg, std::span<const std::uint8_t> data) = 0;

 protected:
  ~RegisterBus() = default;
};

/// File names on the card: 8.3, upper case ("R0000012.IMR"), so a plain FAT library serves.
inline constexpr std::size_t kMaxFileNameLength = 12;
using FileName = FixedString<kMaxFileNameLength>;

/// Block storage on a FAT card. One file at a time is open for writing (the recording); any file
/// may be read at any offset meanwhile. Appended data is durable only after sync(): a power loss
/// keeps a file as it was at its last sync (or close).
class Storage {
 public:
  virtual bool mounted() = 0;
  virtual std::uint64_t capacity_bytes() = 0;
  virtual std::uint64_t free_bytes() = 0;

  /// Creates `name` (kExists if present) and opens it for appending.
  virtual Status create(std::string_view name) = 0;
  /// Appends to the file open for writing (the core appends whole 512-byte blocks).
  virtual Status append(std::span<const std::uint8_t> data) = 0;
  /// Makes everything appended so far durable (directory entry and FAT updated).
  virtual Status sync() = 0;
  /// Syncs and closes the file open for writing.
  virtual Status close() = 0;

  /// Reads up to out.size() bytes of `name` from `offset`; `got` < out.size() at end of file.
  virtual Status read(std::string_view name, std::uint32_t offset, std::span<std::uint8_t> out,
                      std::size_t& got) = 0;
  virtual Status file_size(std::string_view name, std::uint32_t& size) = 0;
  virtual Status remove(std::string_view name) = 0;
  /// The index-th file of the root directory (any order, stable while nothing is created or
  /// removed); kNotFound past the last one.
  virtual Status list(std::uint16_t index, FileName& name, std::uint32_t& size) = 0;

 protected:
  ~Storage() = default;
};

/// The host link (the Due's native USB port).
class SerialLink {
 public:
  /// Non-blocking: copies the bytes received so far (at most out.size()); 0 if none.
  virtual std::size_t read(std::span<std::uint8_t> out) = 0;
  /// Writes `data` in one transfer; returns the bytes accepted (fewer if the host is not
  /// draining; the core keeps the rest for later). Each call costs ~0.2 ms on the Due: the core
  /// batches frames into large writes.
  virtual std::size_t write(std::span<const std::uint8_t> data) = 0;

 protected:
  ~SerialLink() = default;
};

/// Optional observation hooks (tests and the simulator); no-ops by default. Called from the
/// sampling context.
class Trace {
 public:
  /// A gyro+accelerometer burst: its grid slot and the tick at which it was read.
  virtual void imu_sample(std::uint32_t /*slot_tick*/, std::uint32_t /*read_tick*/) {}
  /// `count` grid slots passed without a sample (the sampler came more than a period late).
  virtual void imu_slots_missed(std::uint32_t /*count*/) {}

 protected:
  ~Trace() = default;
};

/// The board, as the core sees it. All references must outlive the Module.
struct Hal {
  Clock& clock;
  SampleTimer& timer;
  RegisterBus& imu;
  Storage& storage;
  SerialLink& link;
  Trace* trace = nullptr;
};

}  // namespace imurig::fw::hal
