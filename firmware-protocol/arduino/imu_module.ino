// imurig IMU module firmware for the Arduino Due + BNO055 (I2C) + SD card (SPI).
// All behaviour is in the firmware core (firmware-protocol/firmware/module.hpp); this sketch only
// wires the Due's peripherals to it (due_hal.hpp) and runs it. Build: README.md.
#include <SD.h>
#include <Wire.h>

#include <new>

#include "due_hal.hpp"
#include "firmware-protocol/firmware/module_ram.hpp"

namespace {

constexpr std::uint8_t kSdChipSelect = 4;  // the Ethernet/SD shield's card slot

imurig::fw::due::DueClock g_clock;
imurig::fw::due::DueSampleTimer g_timer;
imurig::fw::due::DueBno055 g_bno;
imurig::fw::due::DueStorage g_storage;
imurig::fw::due::DueLink g_link;
imurig::fw::hal::Hal g_hal{g_clock, g_timer, g_bno, g_storage, g_link, nullptr};

// ~30 KiB of static RAM (module_ram.hpp): every buffer of the core (docs/firmware.md, "Sizes").
imurig::fw::Module* g_module = nullptr;

}  // namespace

// The sample interrupt: one-shot RC compare of TC0 channel 0 (or set pending by arm()).
extern "C" void TC0_Handler() {
  TC_GetStatus(TC0, 0);  // clears the compare flag
  if (g_module != nullptr) g_module->on_sample_timer();
}

void setup() {
  SerialUSB.begin(0);  // the baud rate of the native port is ignored
  g_bno.begin();
  g_storage.begin(kSdChipSelect);
  imurig::fw::ModuleOptions options;
  options.module_id = imurig::fw::due::read_unique_id();
  options.sampling_in_interrupt = true;
  g_module = new (imurig::fw::module_ram()) imurig::fw::Module(g_hal, options);  // no heap
  g_timer.begin();
  g_module->boot();
}

void loop() {
  g_module->poll();
}
