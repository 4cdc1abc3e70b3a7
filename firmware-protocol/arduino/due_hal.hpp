// The Arduino Due board behind the firmware core's HAL (firmware-protocol/firmware/hal.hpp):
// micros() for the clock, timer counter TC0 channel 0 as the one-shot sample interrupt, Wire
// (TWI1 at 400 kHz) for the BNO055, the SD library on SPI for storage, SerialUSB (the native USB
// port) for the link. Thin on purpose: all logic is in the core, which the host tests run.
// Not built in this repository (no Arduino core in Debian): see README.md.
#pragma once

#include <Arduino.h>
#include <SD.h>

#include "firmware-protocol/firmware/hal.hpp"
#include "firmware-protocol/firmware/module.hpp"

namespace imurig::fw::due {

class DueClock final : public hal::Clock {
 public:
  std::uint32_t now_us() override { return micros(); }
  void delay_us(std::uint32_t us) override;
};

/// TC0 channel 0, MCK/2 = 42 MHz, one-shot RC compare. TC0_Handler calls the module.
class DueSampleTimer final : public hal::SampleTimer {
 public:
  void begin();
  void arm(std::uint32_t tick) override;
  void disarm() override;
  void lock() override { NVIC_DisableIRQ(TC0_IRQn); }
  void unlock() override { NVIC_EnableIRQ(TC0_IRQn); }
};

class DueBno055 final : public hal::RegisterBus {
 public:
  void begin();
  hal::Status read(std::uint8_t reg, std::span<std::uint8_t> out) override;
  hal::Status write(std::uint8_t reg, std::span<const std::uint8_t> data) override;
};

class DueStorage final : public hal::Storage {
 public:
  /// Mounts the card on chip select `cs_pin`; false if there is none.
  bool begin(std::uint8_t cs_pin);
  bool mounted() override { return mounted_; }
  std::uint64_t capacity_bytes() override { return capacity_; }
  std::uint64_t free_bytes() override;
  hal::Status create(std::string_view name) override;
  hal::Status append(std::span<const std::uint8_t> data) override;
  hal::Status sync() override;
  hal::Status close() override;
  hal::Status read(std::string_view name, std::uint32_t offset, std::span<std::uint8_t> out,
                   std::size_t& got) override;
  hal::Status file_size(std::string_view name, std::uint32_t& size) override;
  hal::Status remove(std::string_view name) override;
  hal::Status list(std::uint16_t index, hal::FileName& name, std::uint32_t& size) override;

 private:
  File& reader(std::string_view name);
  void close_reader();

  bool mounted_ = false;
  std::uint64_t capacity_ = 0;
  std::uint32_t cluster_bytes_ = 512;
  File writer_;
  bool writing_ = false;
  File reader_;
  hal::FileName reader_name_;
};

class DueLink final : public hal::SerialLink {
 public:
  std::size_t read(std::span<std::uint8_t> out) override;
  std::size_t write(std::span<const std::uint8_t> data) override;
};

/// The SAM3X8E's 128-bit unique identifier (datasheet §18.4.3.8), read from RAM code.
ModuleId read_unique_id();

}  // namespace imurig::fw::due
