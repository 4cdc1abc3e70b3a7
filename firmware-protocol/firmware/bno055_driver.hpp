// BNO055 access for the module: configuration as a non-blocking step machine for the main context
// (one register transfer per step, waits as deadlines instead of delays, so commands are still
// answered while the chip boots or switches mode), and the burst reads of the sampling context.
// Register sequence (datasheet rev 1.4 §3.3, §4.3; docs/module-hardware.md, "BNO055"):
//   [probe: read ids 0x00–0x06 until CHIP_ID = 0xA0, retrying through the 650 ms power-on reset]
//   PAGE_ID 0 → OPR_MODE CONFIG, wait 19 ms → PWR_MODE normal → PAGE_ID 1 → ACC_Config,
//   MAG_Config, GYR_Config_0 (one 3-byte write) → read back and compare → PAGE_ID 0 → UNIT_SEL →
//   OPR_MODE AMG, wait 7 ms → read back OPR_MODE and UNIT_SEL.
// A transfer that fails, a wrong chip id or a read-back that differs ends in kFailed.
// Freestanding.
#pragma once

#include <cstdint>

#include "firmware-protocol/firmware/hal.hpp"
#include "firmware-protocol/messages.hpp"
#include "firmware-protocol/recording_format.hpp"
#include "firmware-protocol/sensor_config.hpp"

namespace imurig::fw {

class Bno055Driver {
 public:
  enum class Progress : std::uint8_t { kIdle, kRunning, kDone, kFailed };
  enum class Failure : std::uint8_t {
    kNone = 0,
    kNoAnswer,     // transfers not acknowledged (until the probe timeout)
    kWrongChipId,  // CHIP_ID ≠ 0xA0 (until the probe timeout)
    kReadBack,     // a configuration register did not take the written value
  };

  explicit Bno055Driver(hal::RegisterBus& bus) : bus_(bus) {}

  /// Starts configuring (main context; sampling must be stopped). With `probe`, first waits up to
  /// probe_timeout_us for the chip to answer with the right id (power-on reset takes 650 ms).
  void begin(const SensorConfig& config, bool probe, std::uint32_t now,
             std::uint32_t probe_timeout_us);
  /// Does at most one register transfer if the next step is due. kRunning until done or failed.
  Progress step(std::uint32_t now);
  Progress progress() const { return progress_; }
  /// While kRunning: the tick before which step() has nothing to do.
  std::uint32_t wake_tick() const { return wait_until_; }
  Failure failure() const { return failure_; }
  /// Ids read by the last successful probe.
  const SensorIds& ids() const { return ids_; }
  /// The configuration the chip now runs (valid after kDone).
  const SensorConfig& config() const { return config_; }

  // ---- sampling context (page 0 selected, AMG mode) ----
  /// acc ‖ mag ‖ gyr in one 18-byte burst from 0x08.
  hal::Status read_amg(rec::Triad& acc, rec::Triad& mag, rec::Triad& gyr);
  hal::Status read_mag(rec::Triad& mag);
  hal::Status read_temperature(std::int8_t& counts);

 private:
  enum class Step : std::uint8_t {
    kProbe,
    kPage0,
    kConfigMode,
    kPowerMode,
    kPage1,
    kWriteConfig,
    kVerifyConfig,
    kPage0Again,
    kUnitSel,
    kAmgMode,
    kVerifyMode,
  };
  bool write_reg(std::uint8_t reg, std::uint8_t value);
  void fail(Failure f);
  void next(Step s, std::uint32_t now, std::uint32_t wait_us = 0);

  hal::RegisterBus& bus_;
  SensorConfig config_{};
  SensorIds ids_{};
  Progress progress_ = Progress::kIdle;
  Failure failure_ = Failure::kNone;
  Step step_ = Step::kProbe;
  std::uint32_t wait_until_ = 0;
  std::uint32_t probe_deadline_ = 0;
  bool probe_saw_wrong_id_ = false;
};

}  // namespace imurig::fw
