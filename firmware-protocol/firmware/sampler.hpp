// The sampling schedule of the module (the sampling context: the Due's timer interrupt, or the
// main loop on boards without one). Every deadline lies on a grid from one origin tick:
//   gyro + accelerometer every imu_period (10 ms): one 18-byte burst acc ‖ mag ‖ gyr,
//   magnetometer every mag_period (25 ms = 40 Hz): from the burst when an IMU slot is due too,
//     else a 6-byte read; recorded only when the counts changed (the chip's 25 Hz output rate
//     is slower than the read rate), stamped at the read tick (docs/module-hardware.md, "Rates"),
//   temperature every temp_period (1 s).
// A record's tick is the clock read right before its transfer. A sampler that comes more than a
// period late takes the newest slot and reports the skipped ones (event record + Trace).
// Failed transfers are counted and reported in the recording as kSensorReadError events.
// Freestanding.
#pragma once

#include <atomic>
#include <cstdint>

#include "firmware-protocol/firmware/bno055_driver.hpp"
#include "firmware-protocol/firmware/hal.hpp"
#include "firmware-protocol/firmware/record_ring.hpp"
#include "firmware-protocol/recording_writer.hpp"
#include "firmware-protocol/sensor_config.hpp"

namespace imurig::fw {

inline constexpr std::size_t kStreamRingSize = 2048;
using StreamRing = RecordRing<kStreamRingSize>;

/// Consecutive failed transfers after which the sensor counts as not responding.
inline constexpr std::uint32_t kSensorFailureThreshold = 10;

/// Counters the sampling context writes and the main context reads (since boot).
struct SamplerCounters {
  std::atomic<std::uint32_t> imu_samples{0};
  std::atomic<std::uint32_t> mag_reads{0};
  std::atomic<std::uint32_t> missed_slots{0};      // IMU slots skipped (came too late)
  std::atomic<std::uint32_t> failed_imu_reads{0};  // IMU slots lost to failed transfers
  std::atomic<std::uint32_t> sensor_errors{0};     // failed transfers of any kind
  std::atomic<std::uint32_t> consecutive_failures{0};
};

class Sampler {
 public:
  Sampler(hal::Hal& hal, Bno055Driver& driver) : hal_(hal), driver_(driver) {}

  // ---- main context; the sample interrupt locked (or not yet armed) ----
  /// (Re)starts the grid at `origin` with `config`'s periods and arms the timer.
  void start(const SensorConfig& config, std::uint32_t origin);
  /// Stops sampling and disarms the timer.
  void stop();
  /// Records into `writer` until `end_tick` (exclusive; has_end false: until detached). The first
  /// magnetometer read of a recording is always recorded.
  void attach_recording(rec::RecordingWriter* writer, bool has_end, std::uint32_t end_tick);
  void detach_recording();
  /// Sets the end tick of the attached recording (for durations beyond 2^30 µs, set late).
  void set_end(std::uint32_t end_tick) {
    end_tick_ = end_tick;
    has_end_ = true;
  }
  /// Live stream: every decimation-th IMU sample, every changed mag sample, every temperature.
  void set_stream(bool on, std::uint16_t decimation);

  bool active() const { return active_.load(std::memory_order_acquire); }
  bool recording() const { return writer_ != nullptr; }
  /// The recording's end tick passed: the sampler stopped recording (main finishes the file).
  bool recording_ended() const { return ended_.load(std::memory_order_acquire); }
  bool streaming() const { return stream_on_; }
  /// Earliest pending deadline (valid while active).
  std::uint32_t next_deadline() const;
  std::uint32_t imu_period() const { return imu_period_; }

  // ---- sampling context ----
  /// Does every read that is due now, then re-arms the timer at the next deadline.
  void service();

  const SamplerCounters& counters() const { return counters_; }
  StreamRing& stream_ring() { return ring_; }
  bool sensor_responding() const {
    return counters_.consecutive_failures.load(std::memory_order_relaxed) < kSensorFailureThreshold;
  }

 private:
  void on_failure();
  void on_success(std::uint32_t tick);
  void record_imu(std::uint32_t tick, const rec::Triad& acc, const rec::Triad& gyr);
  void record_mag(std::uint32_t tick, const rec::Triad& mag);
  void record_temperature(std::uint32_t tick, std::int8_t counts);
  template <class R>
  void stream(const R& record);
  static void bump(std::atomic<std::uint32_t>& c, std::uint32_t n = 1) {
    c.store(c.load(std::memory_order_relaxed) + n, std::memory_order_relaxed);
  }

  hal::Hal& hal_;
  Bno055Driver& driver_;
  std::atomic<bool> active_{false};
  std::atomic<bool> ended_{false};
  std::uint32_t imu_period_ = 10'000;
  std::uint32_t mag_period_ = 25'000;
  std::uint32_t temp_period_ = 1'000'000;
  std::uint32_t imu_next_ = 0;
  std::uint32_t mag_next_ = 0;
  std::uint32_t temp_next_ = 0;
  rec::RecordingWriter* writer_ = nullptr;
  bool has_end_ = false;
  std::uint32_t end_tick_ = 0;
  rec::Triad last_mag_{};
  bool have_last_mag_ = false;
  std::uint32_t pending_read_errors_ = 0;  // not yet reported in the recording
  bool stream_on_ = false;
  std::uint16_t decimation_ = 1;
  std::uint16_t decimation_count_ = 0;
  SamplerCounters counters_{};
  StreamRing ring_{};
};

}  // namespace imurig::fw
