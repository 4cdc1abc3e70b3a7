#include "sequences/storage_estimate.hpp"

#include <algorithm>
#include <cmath>

namespace imurig::seq {
namespace {

// ⌊record_s · rate⌋ as a count; the small epsilon keeps 600 s · 100 Hz at 60000 whatever the
// rounding of the product. Non-finite or negative products count nothing; absurd ones saturate
// (the validator reports them; here only the cast must stay defined).
std::uint64_t count(double record_s, double rate_hz) {
  const double n = std::floor(record_s * rate_hz + 1e-9);
  if (!(n > 0.0)) return 0;
  if (n >= 9.0e18) return 9'000'000'000'000'000'000ULL;
  return static_cast<std::uint64_t>(n);
}

}  // namespace

SampleCounts& SampleCounts::operator+=(const SampleCounts& o) {
  gyro += o.gyro;
  acc += o.acc;
  mag += o.mag;
  temperature += o.temperature;
  return *this;
}

double recorded_mag_rate_hz(const SensorConfig& sensor) {
  return std::min(sensor.mag_output_rate_hz, sensor.mag_read_rate_hz);
}

SampleCounts expected_samples(const SensorConfig& sensor, double record_s) {
  SampleCounts c;
  if (has_gyro(sensor.mode)) c.gyro = count(record_s, sensor.imu_rate_hz);
  if (has_acc(sensor.mode)) c.acc = count(record_s, sensor.imu_rate_hz);
  if (has_mag(sensor.mode)) c.mag = count(record_s, recorded_mag_rate_hz(sensor));
  c.temperature = count(record_s, sensor.temperature_rate_hz);
  return c;
}

double recording_bytes_per_s(const SensorConfig& sensor, const RecordSizes& sizes) {
  double payload = 0.0;
  if (has_gyro(sensor.mode) || has_acc(sensor.mode)) {
    payload += sizes.imu_record_bytes * sensor.imu_rate_hz;
  }
  if (has_mag(sensor.mode)) payload += sizes.mag_record_bytes * recorded_mag_rate_hz(sensor);
  payload += sizes.temperature_record_bytes * sensor.temperature_rate_hz;
  return payload * sizes.block_bytes / (sizes.block_bytes - sizes.block_overhead_bytes);
}

}  // namespace imurig::seq
