// BNO055 registers and timings the firmware needs beyond firmware-protocol/bno055.hpp (datasheet
// rev 1.4 §3.3, §4.3; docs/module-hardware.md, "BNO055"). Kept in their own namespace so they never
// clash with later additions to bno055.hpp. Freestanding.
#pragma once

#include <cstdint>

namespace imurig::fw::bno055reg {

// Page 0.
inline constexpr std::uint8_t kRegChipId = 0x00;  // 0x00 … 0x06: chip, acc, mag, gyr ids, sw rev,
inline constexpr std::uint8_t kIdBlockSize = 7;   // bootloader version
inline constexpr std::uint8_t kRegPageId = 0x07;
inline constexpr std::uint8_t kRegAccData = 0x08;  // acc x,y,z ‖ mag x,y,z ‖ gyr x,y,z: one
inline constexpr std::uint8_t kAmgBurstSize = 18;  // 18-byte burst covers all three triads
inline constexpr std::uint8_t kRegMagData = 0x0E;
inline constexpr std::uint8_t kTriadSize = 6;
inline constexpr std::uint8_t kRegTemp = 0x34;
inline constexpr std::uint8_t kRegSysStatus = 0x39;
inline constexpr std::uint8_t kRegSysErr = 0x3A;
inline constexpr std::uint8_t kRegUnitSel = 0x3B;
inline constexpr std::uint8_t kRegOprMode = 0x3D;
inline constexpr std::uint8_t kRegPwrMode = 0x3E;
inline constexpr std::uint8_t kRegSysTrigger = 0x3F;

// Page 1 (configuration, written in CONFIG mode): ACC_Config, MAG_Config, GYR_Config_0 are
// consecutive, so one 3-byte write sets all three.
inline constexpr std::uint8_t kRegAccConfig = 0x08;
inline constexpr std::uint8_t kRegMagConfig = 0x09;
inline constexpr std::uint8_t kRegGyrConfig0 = 0x0A;

inline constexpr std::uint8_t kPwrModeNormal = 0x00;
inline constexpr std::uint8_t kSysTriggerReset = 0x20;  // bit 5

// Timings (datasheet Table 3-6 and §3.2): power-on reset to CONFIG mode 650 ms; mode switches
// CONFIG → any 7 ms, any → CONFIG 19 ms.
inline constexpr std::uint32_t kPowerOnResetUs = 650'000;
inline constexpr std::uint32_t kConfigToOtherUs = 7'000;
inline constexpr std::uint32_t kOtherToConfigUs = 19'000;

}  // namespace imurig::fw::bno055reg
