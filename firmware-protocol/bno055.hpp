// BNO055 register map subset and data scaling (Bosch BNO055 datasheet rev 1.4, §3.6 and §4.3).
// Shared by the module firmware and the host: register counts are what the chip delivers and what
// a recording stores; SI values are derived from them in exactly one place.
// Freestanding: no exceptions, no RTTI, no heap (compiled for Cortex-M3 by check_cortex_m3.sh).
#pragma once

#include <cstdint>

namespace imurig::fw::bno055 {

// Identification and page selection.
inline constexpr std::uint8_t kI2cAddress = 0x28;
inline constexpr std::uint8_t kRegChipId = 0x00;
inline constexpr std::uint8_t kChipId = 0xA0;
inline constexpr std::uint8_t kAccId = 0xFB;
inline constexpr std::uint8_t kMagId = 0x32;
inline constexpr std::uint8_t kGyrId = 0x0F;
inline constexpr std::uint8_t kRegPageId = 0x07;

// Page 0 data registers, int16 little endian, x/y/z.
inline constexpr std::uint8_t kRegAccData = 0x08;
inline constexpr std::uint8_t kRegMagData = 0x0E;
inline constexpr std::uint8_t kRegGyrData = 0x14;
inline constexpr std::uint8_t kRegTemp = 0x34;
inline constexpr std::uint8_t kRegOprMode = 0x3D;
inline constexpr std::uint8_t kOprModeConfig = 0x00;
inline constexpr std::uint8_t kOprModeAmg = 0x07;

// Data scaling in register counts per unit (datasheet Table 3-17, 3-19, 3-22; UNIT_SEL default).
// The paper's Table 1 prints 1/64 °/s per LSB for the gyro; the datasheet says 16 LSB per °/s.
inline constexpr double kAccLsbPerMps2 = 100.0;  // 1 m/s² = 100 LSB
inline constexpr double kMagLsbPerUt = 16.0;     // 1 µT = 16 LSB
inline constexpr double kGyrLsbPerDps = 16.0;    // 1 °/s = 16 LSB

// Page 1 configuration registers (written in CONFIG mode, effective in non-fusion modes).
inline constexpr std::uint8_t kRegAccConfig = 0x08;
inline constexpr std::uint8_t kRegMagConfig = 0x09;
inline constexpr std::uint8_t kRegGyrConfig0 = 0x0A;

enum class AccRange : std::uint8_t { k2g = 0, k4g = 1, k8g = 2, k16g = 3 };
enum class GyrRange : std::uint8_t { k2000 = 0, k1000 = 1, k500 = 2, k250 = 3, k125 = 4 };

/// Full-scale range of the accelerometer setting in g.
constexpr double acc_range_g(AccRange r) {
  switch (r) {
    case AccRange::k2g:
      return 2.0;
    case AccRange::k4g:
      return 4.0;
    case AccRange::k8g:
      return 8.0;
    case AccRange::k16g:
      return 16.0;
  }
  return 0.0;
}

/// Full-scale range of the gyro setting in °/s.
constexpr double gyr_range_dps(GyrRange r) {
  switch (r) {
    case GyrRange::k2000:
      return 2000.0;
    case GyrRange::k1000:
      return 1000.0;
    case GyrRange::k500:
      return 500.0;
    case GyrRange::k250:
      return 250.0;
    case GyrRange::k125:
      return 125.0;
  }
  return 0.0;
}

/// Rounds a physical value (already in register units, i.e. value × LSB-per-unit) to the nearest
/// count and saturates it to ±limit counts: what the chip's int16 data register holds.
constexpr std::int16_t to_counts(double value_in_lsb, double limit_counts) {
  if (!(value_in_lsb == value_in_lsb)) return 0;  // NaN never reaches a register
  if (value_in_lsb > limit_counts) value_in_lsb = limit_counts;
  if (value_in_lsb < -limit_counts) value_in_lsb = -limit_counts;
  const double rounded = value_in_lsb >= 0.0 ? value_in_lsb + 0.5 : value_in_lsb - 0.5;
  return static_cast<std::int16_t>(static_cast<std::int32_t>(rounded));
}

/// Little-endian int16 from two register bytes (never cast a byte buffer to a struct).
constexpr std::int16_t le_int16(std::uint8_t lo, std::uint8_t hi) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(lo | (hi << 8)));
}

}  // namespace imurig::fw::bno055
