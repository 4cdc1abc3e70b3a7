// A freestanding BNO055 behind the core's RegisterBus for the QEMU image: the registers the
// firmware's driver uses (firmware-protocol/firmware/bno055_driver.hpp), with data that follow the
// motion the host feeds (motion_feed.hpp). The host's model (rig/sim/module/simulated_bno055.hpp)
// uses Eigen and exceptions, so the image has its own, smaller one:
//  - no acknowledge during the 650 ms power-on reset after boot (datasheet rev 1.4 Table 3-6);
//  - ids, PAGE_ID, OPR_MODE, PWR_MODE, UNIT_SEL and page 1's ACC/MAG/GYR config, writable in
//    CONFIG mode only, read back as written; data read zero outside AMG mode;
//  - in AMG mode a burst read converts the newest feed step to counts under UNIT_SEL and the
//    ranges (bno055.hpp scaling, saturated), plus seeded noise (kNoise* below). Between steps the
//    field is rotated with the body rate, dB_b/dt = −ω_b × B_b (a constant world field), so the
//    magnetometer follows the table's turn; the magnetometer registers change at MAG_Config's
//    output rate, as on the chip.
// Used from the sampling context (burst reads) and, while sampling is off, the main context;
// feed() runs in the feed UART's interrupt, at the sample interrupt's priority (never nested).
#pragma once

#include <cstdint>
#include <span>

#include "firmware-protocol/firmware/hal.hpp"
#include "firmware-protocol/qemu-mps2/motion_feed.hpp"

namespace imurig::mps2 {

class Bno055RegisterModel final : public fw::hal::RegisterBus {
 public:
  // Noise standard deviations in physical units, of the order of the datasheet's output noise
  // (rev 1.4 Tables 0-1 and 0-2); documented in docs/firmware.md, "The motion feed".
  static constexpr float kNoiseGyroDps = 0.05f;
  static constexpr float kNoiseAccMps2 = 0.015f;
  static constexpr float kNoiseMagUt = 0.3f;
  /// Older steps are extrapolated at most this long (a stalled feed holds its last state).
  static constexpr std::uint32_t kMaxExtrapolationUs = 100'000;

  explicit Bno055RegisterModel(fw::hal::Clock& clock) : clock_(clock) {}

  fw::hal::Status read(std::uint8_t reg, std::span<std::uint8_t> out) override;
  fw::hal::Status write(std::uint8_t reg, std::span<const std::uint8_t> data) override;

  /// A new motion step arrived at module tick `tick` (interrupt context).
  void feed(const MotionStep& step, std::uint32_t tick);

  std::uint32_t steps() const { return steps_; }
  std::uint64_t last_sim_time_us() const { return step_.sim_time_us; }
  std::uint32_t data_reads() const { return data_reads_; }

 private:
  std::uint8_t page0(std::uint8_t reg) const;
  std::uint8_t page1(std::uint8_t reg) const;
  void fill_data(std::uint32_t now, bool acc, bool mag, bool gyr);
  float noise(float sigma);
  bool config_mode() const { return opr_mode_ == 0; }

  fw::hal::Clock& clock_;
  MotionStep step_{};
  std::uint32_t step_tick_ = 0;
  std::uint32_t steps_ = 0;
  std::uint32_t data_reads_ = 0;
  std::uint32_t rng_ = 0x12345678u;  // xorshift32 state: the same noise on every boot
  bool mag_started_ = false;
  std::uint32_t next_mag_tick_ = 0;
  std::uint8_t page_ = 0;
  std::uint8_t opr_mode_ = 0;
  std::uint8_t pwr_mode_ = 0;
  std::uint8_t unit_sel_ = 0;
  std::uint8_t acc_config_ = 0x0D;  // datasheet defaults: 4 g, 62.5 Hz
  std::uint8_t mag_config_ = 0x6D;  // 20 Hz, regular, forced
  std::uint8_t gyr_config0_ = 0x38;
  std::uint8_t data_[18] = {};  // acc ‖ mag ‖ gyr, little endian
};

}  // namespace imurig::mps2
