// The simulated IMU module (docs/firmware.md, "Simulated module"): the SAME firmware core as the
// Arduino Due (firmware-protocol/firmware/module.hpp) compiled for the host, behind simulated
// hardware:
//  - a BNO055 register bus fed by the sensor model (rig/sim/bno055_model.hpp) and the turntable
//    world; its mode and configuration registers take effect (CONFIG mode reads zeros, a wrong
//    chip id or a chip that does not answer gives no data),
//  - storage: one host file per module file in a directory, with a capacity; what was synced
//    survives a power loss, the rest is lost (the file stays readable),
//  - a virtual µs clock: tick = start_tick + (rig time since power-on) × (1 + ppm·1e-6),
//  - the device end of a ByteStream (normally rig::MemoryPipe::device_end()).
//
// Costs. Every HAL call charges the virtual time real hardware takes (ModuleCosts), so the
// firmware's scheduler meets real contention: the main context (Module::poll, one bounded slice
// per call) runs in an EventLoop handler and cannot run again before the time its slice cost has
// passed; the sampling context (Module::on_sample_timer, the Due's timer interrupt) runs at its
// armed tick even while the main context is "inside" a long SD write, and delays the main context
// by its own cost, exactly like a preempting interrupt. See docs/firmware.md.
//
// Faults: byte corruption, drops and link loss are MemoryPipe's (set them on the pipe); the
// module adds power loss (power_off / power_cycle), SD write spikes (seeded, and on demand),
// storage full, and a sensor that stops answering.
//
// Deterministic on virtual time: the same config and seed give the same bytes.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "firmware-protocol/messages.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/table_profile.hpp"
#include "rig/transport/byte_stream.hpp"
#include "rig/transport/event_loop.hpp"

namespace imurig::sim {

/// Virtual time charged per hardware operation (defaults: docs/module-hardware.md, "Arduino Due";
/// the SD figures are typical values assumed for a card, not measurements).
struct ModuleCosts {
  // I2C at 400 kHz: 9 bit times per byte. A register read moves address + register, a repeated
  // start + address, then the data: (3 + n) bytes, so an 18-byte burst read takes 0.47 ms.
  std::chrono::nanoseconds i2c_byte{22'500};
  // SerialUSB.write on the Due: ~0.2 ms per call plus the transfer (4.5–5 MB/s with big writes).
  std::chrono::nanoseconds usb_write_fixed{200'000};
  std::chrono::nanoseconds usb_write_per_byte{200};
  // Cortex-M3 at 84 MHz: CRC-32 + COBS of outgoing frames, ~12 cycles per byte.
  std::chrono::nanoseconds encode_per_byte{150};
  // Decoding received bytes (COBS + CRC-32 as they arrive), the same ~12 cycles per byte.
  std::chrono::nanoseconds decode_per_byte{150};
  // SD card over SPI: one 512-byte block write, read, a sync (directory entry + FAT update), and
  // opening/creating a file.
  std::chrono::nanoseconds storage_block_write{2'000'000};
  std::chrono::nanoseconds storage_block_read{500'000};
  std::chrono::nanoseconds storage_sync{3'000'000};
  std::chrono::nanoseconds storage_open{5'000'000};
  // Seeded write spikes (wear levelling, erase): per block write with this probability the write
  // takes a uniformly drawn extra time up to storage_spike_max.
  double storage_spike_probability = 0.0;
  std::chrono::nanoseconds storage_spike_max{150'000'000};
  // CPU time of one main-loop slice besides its HAL calls.
  std::chrono::nanoseconds poll_overhead{10'000};
};

/// Where the firmware takes its samples: in the timer interrupt (the Due firmware), or only from
/// the main loop's poll (no interrupt: shows why the interrupt is needed with SD spikes).
enum class SamplingContext { kTimerInterrupt, kMainLoop };

struct SimulatedModuleConfig {
  SimConfig sim = make_sim_config(SimProfile::kPaper);  // world + BNO055 model; sim.imu's
                                                        // module_clock is replaced by clock_ppm
  const TableAngleSource* table = nullptr;              // the table's motion (world time = RigClock
                                            // seconds); nullptr: at rest. Must outlive the module.
  std::filesystem::path storage_dir;  // required; created if missing; files survive
  std::uint64_t storage_capacity_bytes = 256ull << 20;
  std::uint64_t seed = 1;        // sensor noise and SD spikes
  double clock_ppm = 0.0;        // module clock runs fast by this against RigClock
  std::uint32_t start_tick = 0;  // module µs tick at power-on (e.g. 2^32 − 10 s: wrap tests)
  fw::ModuleId module_id{};      // all zero: derived from seed
  std::uint8_t sensor_chip_id = 0xA0;  // what CHIP_ID reads (another value: a wrong part)
  std::int8_t sensor_temperature_c = 25;
  ModuleCosts costs;
  SamplingContext sampling = SamplingContext::kTimerInterrupt;
};

/// One gyro+accelerometer sample as the firmware took it (64-bit module µs).
struct SampleTiming {
  std::uint64_t scheduled_us = 0;  // its slot on the period grid
  std::uint64_t taken_us = 0;      // when the data registers were read
};

struct SamplingStats {
  std::uint64_t imu_samples = 0;     // IMU bursts read
  std::uint64_t mag_reads = 0;       // magnetometer reads (changed or not)
  std::uint64_t missed_slots = 0;    // grid slots skipped because the sampler came too late
  std::uint64_t late_over_1ms = 0;   // samples taken more than 1 ms after their slot
  std::int64_t max_lateness_us = 0;  // worst taken − scheduled
};

struct StorageStats {
  std::uint64_t blocks_written = 0;
  std::uint64_t blocks_read = 0;
  std::uint64_t syncs = 0;
  std::uint64_t spikes = 0;         // writes that took a spike (seeded or injected)
  std::uint64_t failed_writes = 0;  // refused: storage full
  std::uint64_t used_bytes = 0;
};

class SimulatedModule {
 public:
  /// Throws std::invalid_argument naming the field at fault (empty storage_dir, bad sim config).
  SimulatedModule(rig::EventLoop& loop, std::unique_ptr<rig::ByteStream> device_end,
                  SimulatedModuleConfig config);
  ~SimulatedModule();
  SimulatedModule(const SimulatedModule&) = delete;
  SimulatedModule& operator=(const SimulatedModule&) = delete;

  /// Power on: the firmware boots (probes and configures the BNO055, recovers interrupted
  /// recordings) and serves the link. No-op if already on.
  void start();
  /// Power loss now: RAM, the open block and unsynced writes are lost; synced data survives.
  void power_off();
  /// power_off(), then start() after `off_time` of rig time (immediately for zero).
  void power_cycle(rig::RigClock::duration off_time = rig::RigClock::duration::zero());
  bool powered() const;
  /// Powered and booted (the firmware's Module::ready()): what a host waits for after start().
  bool ready() const;

  // ---- fault injection ----
  /// The next storage block write takes `duration` (an SD write spike).
  void inject_storage_spike(rig::RigClock::duration duration);
  /// Full: writes fail and free space reads 0 (false: the configured capacity again).
  void set_storage_full(bool full);
  /// The BNO055 stops (or resumes) acknowledging I2C transfers.
  void set_sensor_responding(bool responding);

  // ---- observation for tests ----
  std::uint64_t module_time_us() const;  // 64-bit module clock now (0 while off)
  /// World time (rig::seconds_since_start) at which the module clock of the current power-on
  /// read `module_ns` (a decoded recording's timestamp: the 64-bit µs tick × 1000): the exact
  /// inverse of the clock model, for comparing a reconstructed truth with the world's.
  double world_time_s_of_module_ns(std::int64_t module_ns) const;
  /// What a status request would answer now (state, counters, errors).
  fw::StatusResponse status() const;
  /// Every IMU sample since power-on (or clear_sample_log()).
  const std::vector<SampleTiming>& imu_sample_log() const;
  void clear_sample_log();
  SamplingStats sampling_stats() const;
  StorageStats storage_stats() const;
  const SimulatedModuleConfig& config() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace imurig::sim
