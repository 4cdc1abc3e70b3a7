// A register-level BNO055 on a simulated I2C bus, fed by the sensor model (rig/sim/bno055_model)
// and the turntable world: what the firmware core reads through fw::hal::RegisterBus.
//
// Behaviour modelled (datasheet rev 1.4; docs/module-hardware.md, "BNO055"):
//  - after power-on (or a SYS_TRIGGER reset) the chip does not acknowledge for 650 ms; a chip that
//    "stops responding" (fault injection) never acknowledges;
//  - CHIP_ID and the other id registers (CHIP_ID configurable, to test a wrong part);
//  - PAGE_ID selects page 0 (data, status, mode) or page 1 (configuration);
//  - OPR_MODE: CONFIG after power-on; page-1 configuration and UNIT_SEL are writable only in
//    CONFIG mode (writes elsewhere are ignored, as on the chip); a mode switch takes 7 ms from
//    CONFIG and 19 ms to CONFIG, during which data reads return zeros; data registers read zero
//    outside AMG (the only raw mode simulated);
//  - data: each read covering a triad's registers in AMG mode draws that triad's sample from the
//    model at the read's world time (module tick → world through the module clock's ppm);
//    ranges come from ACC_Config / GYR_Config_0 (the model is rebuilt with them on entering
//    AMG), the magnetometer output rate from MAG_Config (kChipClock timing), and UNIT_SEL
//    (mg, rad/s, °F) converts the counts (re-rounded: the model rounds in default units first).
//    Bandwidth fields are stored but not modelled (the model has no low-pass filter).
//  - every transfer costs (3 + n) byte times for a read of n bytes, (2 + n) for a write.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <span>

#include "firmware-protocol/firmware/hal.hpp"
#include "rig/sim/bno055_model.hpp"
#include "rig/sim/module/sim_cpu.hpp"
#include "rig/sim/turntable_world.hpp"

namespace imurig::sim {

struct SimulatedBno055Config {
  Bno055Config imu;        // noise model; its ranges and mag ODR are replaced
                           // by what the registers say
  double clock_ppm = 0.0;  // module clock error (ticks → world time)
  std::uint64_t seed = 1;
  std::uint8_t chip_id = 0xA0;  // 0xA0 for a BNO055
  std::int8_t temperature_c = 25;
  std::chrono::nanoseconds i2c_byte{22'500};  // 400 kHz
  std::chrono::nanoseconds power_on_reset{650'000'000};
};

class SimulatedBno055 final : public fw::hal::RegisterBus {
 public:
  SimulatedBno055(SimCpu& cpu, const TurntableWorld& world, SimulatedBno055Config config);

  fw::hal::Status read(std::uint8_t reg, std::span<std::uint8_t> out) override;
  fw::hal::Status write(std::uint8_t reg, std::span<const std::uint8_t> data) override;

  /// Power applied at `t` (the module clock's tick 0 is then at world time t); `power_index`
  /// varies the noise seed between power-ons.
  void power_on(rig::RigClock::time_point t, std::uint64_t power_index);
  void power_off() { powered_ = false; }
  void set_responding(bool responding) { responding_ = responding; }

  std::uint8_t opr_mode() const { return opr_mode_; }
  std::uint8_t page() const { return page_; }
  std::uint64_t transfers() const { return transfers_; }
  std::uint64_t nacks() const { return nacks_; }
  std::uint64_t data_reads() const { return data_reads_; }  // reads that returned model data

 private:
  bool acknowledges(rig::RigClock::time_point t) const;
  void reset_registers(rig::RigClock::time_point t);
  bool data_valid(rig::RigClock::time_point t) const;
  void ensure_model();
  std::uint8_t page0(std::uint8_t reg) const;
  std::uint8_t page1(std::uint8_t reg) const;
  void fill_data(rig::RigClock::time_point t, std::uint8_t first, std::uint8_t last);
  std::int64_t local_ns(rig::RigClock::time_point t) const;

  SimCpu& cpu_;
  const TurntableWorld& world_;
  SimulatedBno055Config config_;
  bool powered_ = false;
  bool responding_ = true;
  rig::RigClock::time_point power_on_at_{};
  rig::RigClock::time_point ready_at_{};       // end of the power-on reset
  rig::RigClock::time_point mode_ready_at_{};  // end of the last mode switch
  std::uint64_t power_index_ = 0;
  std::uint8_t page_ = 0;
  std::uint8_t opr_mode_ = 0;
  std::uint8_t pwr_mode_ = 0;
  std::uint8_t unit_sel_ = 0;
  std::uint8_t acc_config_ = 0x0D;       // datasheet defaults: 4 g, 62.5 Hz
  std::uint8_t mag_config_ = 0x6D;       // 20 Hz, regular, forced
  std::uint8_t gyr_config0_ = 0x38;      // 2000 °/s, 32 Hz
  std::array<std::uint8_t, 18> data_{};  // acc ‖ mag ‖ gyr, little endian
  std::optional<Bno055Model> model_;
  std::uint8_t model_acc_config_ = 0xFF;  // register values the model was built with
  std::uint8_t model_gyr_config0_ = 0xFF;
  std::uint8_t model_mag_config_ = 0xFF;
  std::uint64_t transfers_ = 0;
  std::uint64_t nacks_ = 0;
  std::uint64_t data_reads_ = 0;
};

}  // namespace imurig::sim
