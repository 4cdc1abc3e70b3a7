#include "firmware-protocol/firmware/sampler.hpp"
#include "firmware-protocol/firmware/ticks.hpp"

#include <array>

namespace imurig::fw {
namespace {

/// Advances a due deadline past `now` by whole periods: the newest slot not after `now` is
/// taken, the ones before it are skipped. Returns that slot; `skipped` counts the others.
std::uint32_t take_slot(std::uint32_t& next, std::uint32_t period, std::uint32_t now,
                        std::uint32_t& skipped) {
  const std::uint32_t late = now - next;
  skipped = late / period;
  const std::uint32_t slot = next + skipped * period;
  next = slot + period;
  return slot;
}

}  // namespace

void Sampler::start(const SensorConfig& config, std::uint32_t origin) {
  imu_period_ = config.imu_period_us;
  mag_period_ = config.mag_period_us;
  temp_period_ = config.temp_period_us;
  imu_next_ = origin;
  mag_next_ = origin;
  temp_next_ = origin;
  decimation_count_ = 0;
  active_.store(true, std::memory_order_release);
  hal_.timer.arm(origin);
}

void Sampler::stop() {
  active_.store(false, std::memory_order_release);
  hal_.timer.disarm();
}

void Sampler::attach_recording(rec::RecordingWriter* writer, bool has_end, std::uint32_t end_tick) {
  writer_ = writer;
  has_end_ = has_end;
  end_tick_ = end_tick;
  have_last_mag_ = false;
  pending_read_errors_ = 0;
  ended_.store(false, std::memory_order_release);
}

void Sampler::detach_recording() {
  writer_ = nullptr;
  has_end_ = false;
}

void Sampler::set_stream(bool on, std::uint16_t decimation) {
  stream_on_ = on;
  decimation_ = decimation == 0 ? 1 : decimation;
  decimation_count_ = 0;
}

std::uint32_t Sampler::next_deadline() const {
  std::uint32_t next = imu_next_;
  // The earliest of the deadlines, compared relative to the IMU one (all lie within 2^31 µs).
  auto earlier = [&next](std::uint32_t t) {
    if (static_cast<std::int32_t>(t - next) < 0) next = t;
  };
  if (mag_period_ != 0) earlier(mag_next_);
  if (temp_period_ != 0) earlier(temp_next_);
  return next;
}

template <class R>
void Sampler::stream(const R& record) {
  std::array<std::uint8_t, rec::kMaxRecordSize> bytes{};
  const std::size_t n = rec::encode_record(record, bytes);
  if (n != 0) ring_.push(std::span<const std::uint8_t>(bytes).first(n));
}

void Sampler::on_failure() {
  bump(counters_.sensor_errors);
  bump(counters_.consecutive_failures);
  if (writer_ != nullptr) ++pending_read_errors_;
}

void Sampler::on_success(std::uint32_t tick) {
  counters_.consecutive_failures.store(0, std::memory_order_relaxed);
  if (pending_read_errors_ > 0 && writer_ != nullptr) {
    if (writer_->add(
            rec::EventRecord{tick, rec::EventKind::kSensorReadError, pending_read_errors_})) {
      pending_read_errors_ = 0;
    }
  }
}

void Sampler::record_imu(std::uint32_t tick, const rec::Triad& acc, const rec::Triad& gyr) {
  const rec::ImuRecord r{tick, gyr, acc};
  if (writer_ != nullptr) writer_->add(r);
  if (stream_on_) {
    if (decimation_count_ == 0) stream(r);
    if (++decimation_count_ >= decimation_) decimation_count_ = 0;
  }
}

void Sampler::record_mag(std::uint32_t tick, const rec::Triad& mag) {
  bump(counters_.mag_reads);
  if (have_last_mag_ && mag == last_mag_) return;  // the chip has not updated it yet
  last_mag_ = mag;
  have_last_mag_ = true;
  const rec::MagRecord r{tick, mag};
  if (writer_ != nullptr) writer_->add(r);
  if (stream_on_) stream(r);
}

void Sampler::record_temperature(std::uint32_t tick, std::int8_t counts) {
  const rec::TemperatureRecord r{tick, counts};
  if (writer_ != nullptr) writer_->add(r);
  if (stream_on_) stream(r);
}

void Sampler::service() {
  if (!active()) return;
  // Bounded: at most a few rounds even if the reads themselves take longer than a period.
  for (int round = 0; round < 4; ++round) {
    const std::uint32_t now = hal_.clock.now_us();
    const bool imu_due = tick_reached(now, imu_next_);
    const bool mag_due = mag_period_ != 0 && tick_reached(now, mag_next_);
    const bool temp_due = temp_period_ != 0 && tick_reached(now, temp_next_);
    if (!imu_due && !mag_due && !temp_due) break;

    if (writer_ != nullptr && has_end_ && tick_reached(next_deadline(), end_tick_)) {
      // Duration reached: slots from end_tick on belong to no recording.
      writer_ = nullptr;
      ended_.store(true, std::memory_order_release);
      if (!stream_on_) {
        // Nothing else samples: stop here (the main context finishes the file and disarms).
        active_.store(false, std::memory_order_release);
        return;
      }
    }

    std::uint32_t skipped = 0;
    if (imu_due) {
      const std::uint32_t slot = take_slot(imu_next_, imu_period_, now, skipped);
      if (skipped > 0) {
        bump(counters_.missed_slots, skipped);
        if (writer_ != nullptr) {
          writer_->add(rec::EventRecord{now, rec::EventKind::kImuSamplesDropped, skipped});
        }
        if (hal_.trace != nullptr) hal_.trace->imu_slots_missed(skipped);
      }
      rec::Triad acc{}, mag{}, gyr{};
      const std::uint32_t tick = hal_.clock.now_us();
      if (driver_.read_amg(acc, mag, gyr) == hal::Status::kOk) {
        bump(counters_.imu_samples);
        on_success(tick);
        if (hal_.trace != nullptr) hal_.trace->imu_sample(slot, tick);
        record_imu(tick, acc, gyr);
        if (mag_due) {
          // The burst read the magnetometer registers at this very instant: that is this slot's
          // magnetometer read.
          take_slot(mag_next_, mag_period_, now, skipped);
          record_mag(tick, mag);
        }
      } else {
        bump(counters_.failed_imu_reads);
        on_failure();
        if (mag_due) take_slot(mag_next_, mag_period_, now, skipped);
      }
    } else if (mag_due) {
      take_slot(mag_next_, mag_period_, now, skipped);
      rec::Triad mag{};
      const std::uint32_t tick = hal_.clock.now_us();
      if (driver_.read_mag(mag) == hal::Status::kOk) {
        on_success(tick);
        record_mag(tick, mag);
      } else {
        on_failure();
      }
    }
    if (temp_due) {
      take_slot(temp_next_, temp_period_, now, skipped);
      std::int8_t counts = 0;
      const std::uint32_t tick = hal_.clock.now_us();
      if (driver_.read_temperature(counts) == hal::Status::kOk) {
        on_success(tick);
        record_temperature(tick, counts);
      } else {
        on_failure();
      }
    }
  }
  if (active()) hal_.timer.arm(next_deadline());
}

}  // namespace imurig::fw
