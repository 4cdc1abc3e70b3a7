#include "rig/sim/module/simulated_bno055.hpp"

#include <cmath>

#include "estimators/types.hpp"
#include "firmware-protocol/bno055.hpp"
#include "firmware-protocol/firmware/bno055_registers.hpp"
#include "firmware-protocol/sensor_config.hpp"
#include "rig/sim/normal.hpp"

namespace imurig::sim {
namespace {

namespace bno_reg = fw::bno055reg;
using fw::hal::Status;

constexpr double kGyrLsbPerRps = 900.0;
constexpr std::uint64_t kModelSeedStream = 7000;

double acc_range_g(std::uint8_t acc_config) {
  return fw::bno055::acc_range_g(static_cast<fw::bno055::AccRange>(acc_config & 0x03));
}

double gyr_range_dps(std::uint8_t gyr_config0) {
  const std::uint8_t code = gyr_config0 & 0x07;
  // Codes 5…7 are reserved; the chip then behaves as 2000 °/s.
  return code > 4 ? 2000.0 : fw::bno055::gyr_range_dps(static_cast<fw::bno055::GyrRange>(code));
}

double mag_rate_hz(std::uint8_t mag_config) {
  return static_cast<double>(
             fw::mag_output_rate_mhz(static_cast<fw::MagOutputRate>(mag_config & 0x07))) /
         1000.0;
}

void store_triad(std::span<std::uint8_t> out, const std::array<std::int16_t, 3>& c) {
  for (std::size_t i = 0; i < 3; ++i) {
    const auto v = static_cast<std::uint16_t>(c[i]);
    out[2 * i] = static_cast<std::uint8_t>(v & 0xFF);
    out[2 * i + 1] = static_cast<std::uint8_t>(v >> 8);
  }
}

}  // namespace

SimulatedBno055::SimulatedBno055(SimCpu& cpu, const TurntableWorld& world,
                                 SimulatedBno055Config config)
    : cpu_(cpu), world_(world), config_(std::move(config)) {
  config_.imu.validate();
}

std::int64_t SimulatedBno055::local_ns(rig::RigClock::time_point t) const {
  const double elapsed = static_cast<double>((t - power_on_at_).count());
  return std::llround(elapsed * (1.0 + config_.clock_ppm * 1e-6));
}

bool SimulatedBno055::acknowledges(rig::RigClock::time_point t) const {
  return powered_ && responding_ && t >= ready_at_;
}

void SimulatedBno055::power_on(rig::RigClock::time_point t, std::uint64_t power_index) {
  powered_ = true;
  power_on_at_ = t;
  power_index_ = power_index;
  model_.reset();
  model_acc_config_ = model_gyr_config0_ = model_mag_config_ = 0xFF;
  reset_registers(t);
}

void SimulatedBno055::reset_registers(rig::RigClock::time_point t) {
  ready_at_ = t + config_.power_on_reset;
  mode_ready_at_ = t;
  page_ = 0;
  opr_mode_ = fw::bno055::kOprModeConfig;
  pwr_mode_ = 0;
  unit_sel_ = 0;
  acc_config_ = 0x0D;
  mag_config_ = 0x6D;
  gyr_config0_ = 0x38;
  data_.fill(0);
}

bool SimulatedBno055::data_valid(rig::RigClock::time_point t) const {
  return opr_mode_ == fw::bno055::kOprModeAmg && t >= mode_ready_at_;
}

void SimulatedBno055::ensure_model() {
  if (model_ && model_acc_config_ == acc_config_ && model_gyr_config0_ == gyr_config0_ &&
      model_mag_config_ == mag_config_) {
    return;
  }
  Bno055Config c = config_.imu;
  c.acc.range = Vec3::Constant(acc_range_g(acc_config_) * kStandardGravity);
  c.gyro.range = Vec3::Constant(gyr_range_dps(gyr_config0_) * kDegToRad);
  c.mag.output_rate_hz = mag_rate_hz(mag_config_);
  c.module_clock = DeviceClock{config_.clock_ppm, rig::seconds_since_start(power_on_at_)};
  model_.emplace(c, derive_seed(config_.seed, kModelSeedStream + power_index_));
  model_acc_config_ = acc_config_;
  model_gyr_config0_ = gyr_config0_;
  model_mag_config_ = mag_config_;
}

void SimulatedBno055::fill_data(rig::RigClock::time_point t, std::uint8_t first,
                                std::uint8_t last) {
  if (!data_valid(t)) {
    data_.fill(0);
    return;
  }
  ensure_model();
  ++data_reads_;
  const double world_s = rig::seconds_since_start(t);
  const WorldState w = world_.state(world_s);
  auto covers = [first, last](std::uint8_t lo) { return first <= lo + 5 && last >= lo; };
  const auto span_at = [this](std::uint8_t r) {
    return std::span<std::uint8_t>(data_).subspan(
        static_cast<std::size_t>(r - bno_reg::kRegAccData), 6);
  };
  if (covers(bno_reg::kRegAccData)) {
    std::array<std::int16_t, 3> c = model_->sample_acc(w.specific_force_b);
    if ((unit_sel_ & fw::kUnitSelAccMg) != 0) {
      const double limit = acc_range_g(acc_config_) * 1000.0;
      for (auto& v : c) {
        v = fw::bno055::to_counts(
            static_cast<double>(v) / fw::bno055::kAccLsbPerMps2 / kStandardGravity * 1000.0, limit);
      }
    }
    store_triad(span_at(bno_reg::kRegAccData), c);
  }
  if (covers(bno_reg::kRegMagData)) {
    const Bno055Model::MagPoll poll = model_->poll_mag(local_ns(t));
    if (poll.fresh) {
      const WorldState at = world_.state(poll.field_time_s);
      store_triad(span_at(bno_reg::kRegMagData), model_->sample_mag(at.field_b_uT));
    }
  }
  if (covers(fw::bno055::kRegGyrData)) {
    std::array<std::int16_t, 3> c = model_->sample_gyro(w.omega_b);
    if ((unit_sel_ & fw::kUnitSelGyrRps) != 0) {
      const double limit = gyr_range_dps(gyr_config0_) * kDegToRad * kGyrLsbPerRps;
      for (auto& v : c) {
        v = fw::bno055::to_counts(
            static_cast<double>(v) / fw::bno055::kGyrLsbPerDps * kDegToRad * kGyrLsbPerRps, limit);
      }
    }
    store_triad(span_at(fw::bno055::kRegGyrData), c);
  }
}

std::uint8_t SimulatedBno055::page0(std::uint8_t r) const {
  switch (r) {
    case 0x00:
      return config_.chip_id;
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
    case bno_reg::kRegPageId:
      return page_;
    case bno_reg::kRegTemp: {
      if ((unit_sel_ & fw::kUnitSelTempF) != 0) {
        return static_cast<std::uint8_t>(
            static_cast<std::int8_t>((config_.temperature_c * 9 / 5 + 32) * 2));
      }
      return static_cast<std::uint8_t>(config_.temperature_c);
    }
    case bno_reg::kRegSysStatus:
      // 0 idle (CONFIG), 6 running without fusion (AMG)
      return opr_mode_ == fw::bno055::kOprModeAmg ? 6 : 0;
    case bno_reg::kRegSysErr:
      return 0;
    case bno_reg::kRegUnitSel:
      return unit_sel_;
    case bno_reg::kRegOprMode:
      return opr_mode_;
    case bno_reg::kRegPwrMode:
      return pwr_mode_;
    default:
      if (r >= bno_reg::kRegAccData && r < bno_reg::kRegAccData + 18) {
        return data_[static_cast<std::size_t>(r - bno_reg::kRegAccData)];
      }
      return 0;
  }
}

std::uint8_t SimulatedBno055::page1(std::uint8_t r) const {
  switch (r) {
    case bno_reg::kRegPageId:
      return page_;
    case bno_reg::kRegAccConfig:
      return acc_config_;
    case bno_reg::kRegMagConfig:
      return mag_config_;
    case bno_reg::kRegGyrConfig0:
      return gyr_config0_;
    default:
      return 0;
  }
}

Status SimulatedBno055::read(std::uint8_t r, std::span<std::uint8_t> out) {
  ++transfers_;
  const rig::RigClock::time_point t = cpu_.now();
  if (!acknowledges(t)) {
    ++nacks_;
    cpu_.charge(2 * config_.i2c_byte);  // the address byte goes unanswered
    return Status::kNack;
  }
  const std::size_t last = static_cast<std::size_t>(r) + out.size() - 1;
  if (page_ == 0 && !out.empty() && last >= bno_reg::kRegAccData &&
      r < bno_reg::kRegAccData + bno_reg::kAmgBurstSize) {
    const auto first =
        static_cast<std::uint8_t>(r < bno_reg::kRegAccData ? bno_reg::kRegAccData : r);
    const auto end = static_cast<std::uint8_t>(
        last > bno_reg::kRegAccData + 17u ? bno_reg::kRegAccData + 17u : last);
    fill_data(t, first, end);
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    const auto a = static_cast<std::uint8_t>(r + i);
    out[i] = page_ == 0 ? page0(a) : page1(a);
  }
  cpu_.charge(static_cast<std::int64_t>(3 + out.size()) * config_.i2c_byte);
  return Status::kOk;
}

Status SimulatedBno055::write(std::uint8_t r, std::span<const std::uint8_t> data) {
  ++transfers_;
  const rig::RigClock::time_point t = cpu_.now();
  if (!acknowledges(t)) {
    ++nacks_;
    cpu_.charge(2 * config_.i2c_byte);
    return Status::kNack;
  }
  const bool config_mode = opr_mode_ == fw::bno055::kOprModeConfig && t >= mode_ready_at_;
  for (std::size_t i = 0; i < data.size(); ++i) {
    const auto a = static_cast<std::uint8_t>(r + i);
    const std::uint8_t v = data[i];
    if (a == bno_reg::kRegPageId) {
      page_ = v & 0x01;
      continue;
    }
    if (page_ == 1) {
      if (!config_mode) continue;  // configuration is taken in CONFIG mode only
      if (a == bno_reg::kRegAccConfig) acc_config_ = v;
      if (a == bno_reg::kRegMagConfig) mag_config_ = v;
      if (a == bno_reg::kRegGyrConfig0) gyr_config0_ = v & 0x3F;
      continue;
    }
    switch (a) {
      case bno_reg::kRegUnitSel:
        if (config_mode) unit_sel_ = v;
        break;
      case bno_reg::kRegOprMode: {
        const std::uint8_t mode = v & 0x0F;
        if (mode == opr_mode_) break;
        const auto delay = std::chrono::microseconds(opr_mode_ == fw::bno055::kOprModeConfig
                                                         ? bno_reg::kConfigToOtherUs
                                                         : bno_reg::kOtherToConfigUs);
        mode_ready_at_ = t + delay;
        opr_mode_ = mode;
        if (mode == fw::bno055::kOprModeAmg) ensure_model();
        break;
      }
      case bno_reg::kRegPwrMode:
        if (config_mode) pwr_mode_ = v & 0x03;
        break;
      case bno_reg::kRegSysTrigger:
        if ((v & bno_reg::kSysTriggerReset) != 0) {
          cpu_.charge(static_cast<std::int64_t>(2 + data.size()) * config_.i2c_byte);
          reset_registers(cpu_.now());
          return Status::kOk;
        }
        break;
      default:
        break;
    }
  }
  cpu_.charge(static_cast<std::int64_t>(2 + data.size()) * config_.i2c_byte);
  return Status::kOk;
}

}  // namespace imurig::sim
