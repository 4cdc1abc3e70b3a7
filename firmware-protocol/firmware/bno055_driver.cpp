#include "firmware-protocol/firmware/bno055_driver.hpp"

#include <array>

#include "firmware-protocol/bno055.hpp"
#include "firmware-protocol/firmware/bno055_registers.hpp"

namespace imurig::fw {
namespace {

constexpr std::uint32_t kProbeRetryUs = 10'000;

/// True once `now` has reached `tick` (wrap-safe within 2^31 µs).
constexpr bool reached(std::uint32_t now, std::uint32_t tick) {
  return static_cast<std::int32_t>(now - tick) >= 0;
}

rec::Triad triad_at(const std::uint8_t* p) {
  return {bno055::le_int16(p[0], p[1]), bno055::le_int16(p[2], p[3]), bno055::le_int16(p[4], p[5])};
}

}  // namespace

void Bno055Driver::begin(const SensorConfig& config, bool probe, std::uint32_t now,
                         std::uint32_t probe_timeout_us) {
  config_ = config;
  progress_ = Progress::kRunning;
  failure_ = Failure::kNone;
  probe_saw_wrong_id_ = false;
  probe_deadline_ = now + probe_timeout_us;
  step_ = probe ? Step::kProbe : Step::kPage0;
  wait_until_ = now;
}

void Bno055Driver::fail(Failure f) {
  failure_ = f;
  progress_ = Progress::kFailed;
}

void Bno055Driver::next(Step s, std::uint32_t now, std::uint32_t wait_us) {
  step_ = s;
  wait_until_ = now + wait_us;
}

bool Bno055Driver::write_reg(std::uint8_t reg, std::uint8_t value) {
  const std::array<std::uint8_t, 1> v{value};
  if (bus_.write(reg, v) == hal::Status::kOk) return true;
  fail(Failure::kNoAnswer);
  return false;
}

Bno055Driver::Progress Bno055Driver::step(std::uint32_t now) {
  if (progress_ != Progress::kRunning || !reached(now, wait_until_)) return progress_;
  switch (step_) {
    case Step::kProbe: {
      std::array<std::uint8_t, bno055reg::kIdBlockSize> id{};
      const hal::Status s = bus_.read(bno055reg::kRegChipId, id);
      if (s == hal::Status::kOk && id[0] == bno055::kChipId) {
        ids_.chip_id = id[0];
        ids_.acc_id = id[1];
        ids_.mag_id = id[2];
        ids_.gyr_id = id[3];
        ids_.sw_revision = static_cast<std::uint16_t>(id[4] | (id[5] << 8));
        ids_.bootloader_version = id[6];
        next(Step::kPage0, now);
        break;
      }
      if (s == hal::Status::kOk) {
        probe_saw_wrong_id_ = true;
        ids_ = SensorIds{};
        ids_.chip_id = id[0];
      }
      // Still in its power-on reset (or absent): retry until the deadline.
      if (reached(now, probe_deadline_)) {
        fail(probe_saw_wrong_id_ ? Failure::kWrongChipId : Failure::kNoAnswer);
      } else {
        next(Step::kProbe, now, kProbeRetryUs);
      }
      break;
    }
    case Step::kPage0:
      if (write_reg(bno055reg::kRegPageId, 0)) next(Step::kConfigMode, now);
      break;
    case Step::kConfigMode:
      // From any mode to CONFIG takes 19 ms (from CONFIG itself it is a no-op; waiting is cheap).
      if (write_reg(bno055reg::kRegOprMode, bno055::kOprModeConfig)) {
        next(Step::kPowerMode, now, bno055reg::kOtherToConfigUs);
      }
      break;
    case Step::kPowerMode:
      if (write_reg(bno055reg::kRegPwrMode, bno055reg::kPwrModeNormal)) next(Step::kPage1, now);
      break;
    case Step::kPage1:
      if (write_reg(bno055reg::kRegPageId, 1)) next(Step::kWriteConfig, now);
      break;
    case Step::kWriteConfig: {
      const std::array<std::uint8_t, 3> regs{acc_config_register(config_),
                                             mag_config_register(config_),
                                             gyr_config0_register(config_)};
      if (bus_.write(bno055reg::kRegAccConfig, regs) != hal::Status::kOk) {
        fail(Failure::kNoAnswer);
        break;
      }
      next(Step::kVerifyConfig, now);
      break;
    }
    case Step::kVerifyConfig: {
      std::array<std::uint8_t, 3> regs{};
      if (bus_.read(bno055reg::kRegAccConfig, regs) != hal::Status::kOk) {
        fail(Failure::kNoAnswer);
        break;
      }
      if (regs[0] != acc_config_register(config_) || regs[1] != mag_config_register(config_) ||
          regs[2] != gyr_config0_register(config_)) {
        fail(Failure::kReadBack);
        break;
      }
      next(Step::kPage0Again, now);
      break;
    }
    case Step::kPage0Again:
      if (write_reg(bno055reg::kRegPageId, 0)) next(Step::kUnitSel, now);
      break;
    case Step::kUnitSel:
      if (write_reg(bno055reg::kRegUnitSel, config_.unit_sel)) next(Step::kAmgMode, now);
      break;
    case Step::kAmgMode:
      if (write_reg(bno055reg::kRegOprMode, config_.opr_mode)) {
        next(Step::kVerifyMode, now, bno055reg::kConfigToOtherUs);
      }
      break;
    case Step::kVerifyMode: {
      std::array<std::uint8_t, 1> unit{};
      std::array<std::uint8_t, 1> mode{};
      if (bus_.read(bno055reg::kRegUnitSel, unit) != hal::Status::kOk ||
          bus_.read(bno055reg::kRegOprMode, mode) != hal::Status::kOk) {
        fail(Failure::kNoAnswer);
        break;
      }
      // OPR_MODE bits 3:0 hold the mode; UNIT_SEL bits the decoder does not know must stay 0.
      if ((mode[0] & 0x0F) != config_.opr_mode || unit[0] != config_.unit_sel) {
        fail(Failure::kReadBack);
        break;
      }
      progress_ = Progress::kDone;
      break;
    }
  }
  return progress_;
}

hal::Status Bno055Driver::read_amg(rec::Triad& acc, rec::Triad& mag, rec::Triad& gyr) {
  std::array<std::uint8_t, bno055reg::kAmgBurstSize> b{};
  const hal::Status s = bus_.read(bno055reg::kRegAccData, b);
  if (s != hal::Status::kOk) return s;
  acc = triad_at(&b[0]);
  mag = triad_at(&b[6]);
  gyr = triad_at(&b[12]);
  return s;
}

hal::Status Bno055Driver::read_mag(rec::Triad& mag) {
  std::array<std::uint8_t, bno055reg::kTriadSize> b{};
  const hal::Status s = bus_.read(bno055reg::kRegMagData, b);
  if (s == hal::Status::kOk) mag = triad_at(&b[0]);
  return s;
}

hal::Status Bno055Driver::read_temperature(std::int8_t& counts) {
  std::array<std::uint8_t, 1> b{};
  const hal::Status s = bus_.read(bno055reg::kRegTemp, b);
  if (s == hal::Status::kOk) counts = static_cast<std::int8_t>(b[0]);
  return s;
}

}  // namespace imurig::fw
