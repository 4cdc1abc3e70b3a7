#include "firmware-protocol/qemu-mps2/bno055_register_model.hpp"

#include "firmware-protocol/bno055.hpp"
#include "firmware-protocol/firmware/bno055_registers.hpp"
#include "firmware-protocol/firmware/ticks.hpp"
#include "firmware-protocol/qemu-mps2/mps2_board.hpp"
#include "firmware-protocol/sensor_config.hpp"

namespace imurig::mps2 {
namespace {

namespace reg = fw::bno055reg;
using fw::hal::Status;

constexpr float kStandardGravity = 9.80665f;
constexpr float kPi = 3.14159265358979f;
constexpr float kGyrLsbPerRps = 900.0f;
constexpr float kMagLimitCounts = 2500.0f * 16.0f;  // the largest axis range, ±2500 µT

float acc_range_g(std::uint8_t acc_config) {
  return static_cast<float>(
      fw::bno055::acc_range_g(static_cast<fw::bno055::AccRange>(acc_config & 0x03)));
}

float gyr_range_dps(std::uint8_t gyr_config0) {
  const std::uint8_t code = gyr_config0 & 0x07;
  return code > 4 ? 2000.0f
                  : static_cast<float>(
                        fw::bno055::gyr_range_dps(static_cast<fw::bno055::GyrRange>(code)));
}

std::int16_t counts(float value_in_lsb, float limit) {
  return fw::bno055::to_counts(static_cast<double>(value_in_lsb), static_cast<double>(limit));
}

void store(std::uint8_t* p, std::int16_t v) {
  const auto u = static_cast<std::uint16_t>(v);
  p[0] = static_cast<std::uint8_t>(u & 0xFF);
  p[1] = static_cast<std::uint8_t>(u >> 8);
}

}  // namespace

void Bno055RegisterModel::feed(const MotionStep& step, std::uint32_t tick) {
  step_ = step;
  step_tick_ = tick;
  ++steps_;
}

float Bno055RegisterModel::noise(float sigma) {
  // Sum of four uniforms on [-0.5, 0.5): variance 4/12, close enough to a normal for a sensor
  // model without the cost of a logarithm on a core without an FPU.
  float sum = 0.0f;
  for (int i = 0; i < 4; ++i) {
    rng_ ^= rng_ << 13;
    rng_ ^= rng_ >> 17;
    rng_ ^= rng_ << 5;
    sum += static_cast<float>(rng_ >> 8) * (1.0f / 16777216.0f) - 0.5f;
  }
  return sum * 1.7320508f * sigma;  // × √3: unit variance
}

void Bno055RegisterModel::fill_data(std::uint32_t now, bool acc, bool mag, bool gyr) {
  ++data_reads_;
  const std::uint32_t primask = irq_save();  // a step arriving mid-copy would tear it
  const MotionStep s = step_;
  const std::uint32_t since = now - step_tick_;
  irq_restore(primask);
  const std::uint32_t held = since < kMaxExtrapolationUs ? since : kMaxExtrapolationUs;
  const float dt_s = static_cast<float>(held) * 1e-6f;
  if (acc) {
    const float limit_g = acc_range_g(acc_config_);
    const bool mg = (unit_sel_ & fw::kUnitSelAccMg) != 0;
    for (int i = 0; i < 3; ++i) {
      const float f = s.specific_force_b_mps2[i] + noise(kNoiseAccMps2);
      const float lsb = mg ? f / kStandardGravity * 1000.0f : f * 100.0f;
      const float limit = mg ? limit_g * 1000.0f : limit_g * kStandardGravity * 100.0f;
      store(&data_[2 * i], counts(lsb, limit));
    }
  }
  if (mag && (!mag_started_ || fw::tick_reached(now, next_mag_tick_))) {
    const std::uint32_t rate_mhz =
        fw::mag_output_rate_mhz(static_cast<fw::MagOutputRate>(mag_config_ & 0x07));
    const std::uint32_t period_us = rate_mhz > 0 ? 1'000'000'000u / rate_mhz : 50'000u;
    next_mag_tick_ = (mag_started_ ? next_mag_tick_ : now) + period_us;
    if (!fw::tick_reached(next_mag_tick_, now)) next_mag_tick_ = now + period_us;  // fell behind
    mag_started_ = true;
    const auto& w = s.omega_b_rps;
    const auto& b = s.field_b_uT;
    const float cross[3] = {w[1] * b[2] - w[2] * b[1], w[2] * b[0] - w[0] * b[2],
                            w[0] * b[1] - w[1] * b[0]};
    for (int i = 0; i < 3; ++i) {
      const float field = b[i] - cross[i] * dt_s + noise(kNoiseMagUt);
      store(&data_[6 + 2 * i], counts(field * 16.0f, kMagLimitCounts));
    }
  }
  if (gyr) {
    const float range_dps = gyr_range_dps(gyr_config0_);
    const bool rps = (unit_sel_ & fw::kUnitSelGyrRps) != 0;
    for (int i = 0; i < 3; ++i) {
      const float dps = s.omega_b_rps[i] * (180.0f / kPi) + noise(kNoiseGyroDps);
      const float lsb = rps ? dps * (kPi / 180.0f) * kGyrLsbPerRps : dps * 16.0f;
      const float limit = rps ? range_dps * (kPi / 180.0f) * kGyrLsbPerRps : range_dps * 16.0f;
      store(&data_[12 + 2 * i], counts(lsb, limit));
    }
  }
}

std::uint8_t Bno055RegisterModel::page0(std::uint8_t r) const {
  switch (r) {
    case 0x00:
      return fw::bno055::kChipId;
    case 0x01:
      return fw::bno055::kAccId;
    case 0x02:
      return fw::bno055::kMagId;
    case 0x03:
      return fw::bno055::kGyrId;
    case 0x04:
      return 0x11;  // SW_REV_ID 0x0311
    case 0x05:
      return 0x03;
    case 0x06:
      return 0x15;  // BL_REV_ID
    case reg::kRegPageId:
      return page_;
    case reg::kRegTemp:
      return (unit_sel_ & fw::kUnitSelTempF) != 0 ? static_cast<std::uint8_t>(154)  // 77 °F
                                                  : static_cast<std::uint8_t>(25);
    case reg::kRegSysStatus:
      return opr_mode_ == fw::bno055::kOprModeAmg ? 6 : 0;  // running without fusion / idle
    case reg::kRegUnitSel:
      return unit_sel_;
    case reg::kRegOprMode:
      return opr_mode_;
    case reg::kRegPwrMode:
      return pwr_mode_;
    default:
      if (r >= reg::kRegAccData && r < reg::kRegAccData + 18) return data_[r - reg::kRegAccData];
      return 0;
  }
}

std::uint8_t Bno055RegisterModel::page1(std::uint8_t r) const {
  switch (r) {
    case reg::kRegPageId:
      return page_;
    case reg::kRegAccConfig:
      return acc_config_;
    case reg::kRegMagConfig:
      return mag_config_;
    case reg::kRegGyrConfig0:
      return gyr_config0_;
    default:
      return 0;
  }
}

Status Bno055RegisterModel::read(std::uint8_t r, std::span<std::uint8_t> out) {
  const std::uint32_t now = clock_.now_us();
  if (!fw::tick_reached(now, reg::kPowerOnResetUs)) return Status::kNack;
  if (out.empty()) return Status::kOk;
  const unsigned first = r;
  const unsigned last = first + out.size() - 1;
  if (page_ == 0) {
    auto covers = [&](unsigned lo) { return first <= lo + 5 && last >= lo; };
    const bool acc = covers(reg::kRegAccData);
    const bool mag = covers(reg::kRegMagData);
    const bool gyr = covers(fw::bno055::kRegGyrData);
    if (acc || mag || gyr) {
      if (opr_mode_ == fw::bno055::kOprModeAmg) {
        fill_data(now, acc, mag, gyr);
      } else {
        for (auto& b : data_) b = 0;
      }
    }
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    const auto a = static_cast<std::uint8_t>(r + i);
    out[i] = page_ == 0 ? page0(a) : page1(a);
  }
  return Status::kOk;
}

Status Bno055RegisterModel::write(std::uint8_t r, std::span<const std::uint8_t> data) {
  if (!fw::tick_reached(clock_.now_us(), reg::kPowerOnResetUs)) return Status::kNack;
  for (std::size_t i = 0; i < data.size(); ++i) {
    const auto a = static_cast<std::uint8_t>(r + i);
    const std::uint8_t v = data[i];
    if (a == reg::kRegPageId) {
      page_ = v & 0x01;
      continue;
    }
    if (page_ == 1) {
      if (!config_mode()) continue;  // configuration is taken in CONFIG mode only
      if (a == reg::kRegAccConfig) acc_config_ = v;
      if (a == reg::kRegMagConfig) mag_config_ = v;
      if (a == reg::kRegGyrConfig0) gyr_config0_ = v & 0x3F;
      continue;
    }
    if (a == reg::kRegUnitSel && config_mode()) unit_sel_ = v;
    if (a == reg::kRegOprMode) {
      opr_mode_ = v & 0x0F;
      mag_started_ = false;
    }
    if (a == reg::kRegPwrMode && config_mode()) pwr_mode_ = v & 0x03;
  }
  return Status::kOk;
}

}  // namespace imurig::mps2
