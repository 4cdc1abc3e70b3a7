#include "firmware-protocol/sensor_config.hpp"

namespace imurig::fw {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kStandardGravity = 9.80665;  // the chip's "mg" unit
constexpr double kGyrLsbPerRps = 900.0;       // datasheet Table 3-22, UNIT_SEL rad/s
constexpr double kTempLsbPerF = 2.0;          // datasheet Table 3-37

bool period_ok(std::uint32_t period_us, std::uint32_t lo, std::uint32_t hi, bool may_be_off) {
  if (period_us == 0) return may_be_off;
  return period_us >= lo && period_us <= hi;
}

}  // namespace

ConfigField validate(const SensorConfig& c) {
  if (c.opr_mode != bno055::kOprModeAmg) return ConfigField::kOprMode;
  if ((c.unit_sel & ~kUnitSelKnownBits) != 0) return ConfigField::kUnitSel;
  if (static_cast<std::uint8_t>(c.acc_range) > 3) return ConfigField::kAccRange;
  if (static_cast<std::uint8_t>(c.acc_bandwidth) > 7) return ConfigField::kAccBandwidth;
  if (static_cast<std::uint8_t>(c.gyr_range) > 4) return ConfigField::kGyrRange;
  if (static_cast<std::uint8_t>(c.gyr_bandwidth) > 7) return ConfigField::kGyrBandwidth;
  if (static_cast<std::uint8_t>(c.mag_rate) > 7) return ConfigField::kMagRate;
  if (static_cast<std::uint8_t>(c.mag_mode) > 3) return ConfigField::kMagMode;
  if (!period_ok(c.imu_period_us, kMinImuPeriodUs, kMaxImuPeriodUs, false)) {
    return ConfigField::kImuPeriod;
  }
  if (!period_ok(c.mag_period_us, kMinMagPeriodUs, kMaxMagPeriodUs, true)) {
    return ConfigField::kMagPeriod;
  }
  if (!period_ok(c.temp_period_us, kMinTempPeriodUs, kMaxTempPeriodUs, true)) {
    return ConfigField::kTempPeriod;
  }
  return ConfigField::kNone;
}

void write_sensor_config(ByteWriter& out, const SensorConfig& c) {
  out.u8(c.opr_mode);
  out.u8(c.unit_sel);
  out.u8(static_cast<std::uint8_t>(c.acc_range));
  out.u8(static_cast<std::uint8_t>(c.acc_bandwidth));
  out.u8(static_cast<std::uint8_t>(c.gyr_range));
  out.u8(static_cast<std::uint8_t>(c.gyr_bandwidth));
  out.u8(static_cast<std::uint8_t>(c.mag_rate));
  out.u8(static_cast<std::uint8_t>(c.mag_mode));
  out.u32(c.imu_period_us);
  out.u32(c.mag_period_us);
  out.u32(c.temp_period_us);
}

SensorConfig read_sensor_config(ByteReader& in) {
  SensorConfig c;
  c.opr_mode = in.u8();
  c.unit_sel = in.u8();
  c.acc_range = static_cast<bno055::AccRange>(in.u8());
  c.acc_bandwidth = static_cast<AccBandwidth>(in.u8());
  c.gyr_range = static_cast<bno055::GyrRange>(in.u8());
  c.gyr_bandwidth = static_cast<GyrBandwidth>(in.u8());
  c.mag_rate = static_cast<MagOutputRate>(in.u8());
  c.mag_mode = static_cast<MagOperationMode>(in.u8());
  c.imu_period_us = in.u32();
  c.mag_period_us = in.u32();
  c.temp_period_us = in.u32();
  return c;
}

std::uint8_t acc_config_register(const SensorConfig& c) {
  // bits 7:5 operation mode 0 = normal
  return static_cast<std::uint8_t>(static_cast<unsigned>(c.acc_range) |
                                   (static_cast<unsigned>(c.acc_bandwidth) << 2));
}

std::uint8_t gyr_config0_register(const SensorConfig& c) {
  return static_cast<std::uint8_t>(static_cast<unsigned>(c.gyr_range) |
                                   (static_cast<unsigned>(c.gyr_bandwidth) << 3));
}

std::uint8_t mag_config_register(const SensorConfig& c) {
  // bits 6:5 power mode 0 = normal
  return static_cast<std::uint8_t>(static_cast<unsigned>(c.mag_rate) |
                                   (static_cast<unsigned>(c.mag_mode) << 3));
}

std::uint32_t acc_bandwidth_mhz(AccBandwidth bw) {
  switch (bw) {
    case AccBandwidth::k7_81Hz:
      return 7'810;
    case AccBandwidth::k15_63Hz:
      return 15'630;
    case AccBandwidth::k31_25Hz:
      return 31'250;
    case AccBandwidth::k62_5Hz:
      return 62'500;
    case AccBandwidth::k125Hz:
      return 125'000;
    case AccBandwidth::k250Hz:
      return 250'000;
    case AccBandwidth::k500Hz:
      return 500'000;
    case AccBandwidth::k1000Hz:
      return 1'000'000;
  }
  return 0;
}

std::uint32_t gyr_bandwidth_mhz(GyrBandwidth bw) {
  switch (bw) {
    case GyrBandwidth::k523Hz:
      return 523'000;
    case GyrBandwidth::k230Hz:
      return 230'000;
    case GyrBandwidth::k116Hz:
      return 116'000;
    case GyrBandwidth::k47Hz:
      return 47'000;
    case GyrBandwidth::k23Hz:
      return 23'000;
    case GyrBandwidth::k12Hz:
      return 12'000;
    case GyrBandwidth::k64Hz:
      return 64'000;
    case GyrBandwidth::k32Hz:
      return 32'000;
  }
  return 0;
}

std::uint32_t mag_output_rate_mhz(MagOutputRate rate) {
  switch (rate) {
    case MagOutputRate::k2Hz:
      return 2'000;
    case MagOutputRate::k6Hz:
      return 6'000;
    case MagOutputRate::k8Hz:
      return 8'000;
    case MagOutputRate::k10Hz:
      return 10'000;
    case MagOutputRate::k15Hz:
      return 15'000;
    case MagOutputRate::k20Hz:
      return 20'000;
    case MagOutputRate::k25Hz:
      return 25'000;
    case MagOutputRate::k30Hz:
      return 30'000;
  }
  return 0;
}

SiScale si_scale(const SensorConfig& c) {
  SiScale s;
  if ((c.unit_sel & kUnitSelGyrRps) != 0) {
    s.gyr_lsb_per_unit = kGyrLsbPerRps;
    s.gyr_unit_in_si = 1.0;
  } else {
    s.gyr_lsb_per_unit = bno055::kGyrLsbPerDps;
    s.gyr_unit_in_si = kPi / 180.0;
  }
  if ((c.unit_sel & kUnitSelAccMg) != 0) {
    s.acc_lsb_per_unit = 1.0;
    s.acc_unit_in_si = kStandardGravity * 1e-3;
  } else {
    s.acc_lsb_per_unit = bno055::kAccLsbPerMps2;
    s.acc_unit_in_si = 1.0;
  }
  s.mag_lsb_per_unit = bno055::kMagLsbPerUt;
  return s;
}

double temperature_celsius(std::int8_t counts, const SensorConfig& c) {
  if ((c.unit_sel & kUnitSelTempF) != 0) {
    return (static_cast<double>(counts) / kTempLsbPerF - 32.0) * 5.0 / 9.0;
  }
  return static_cast<double>(counts);
}

}  // namespace imurig::fw
