// imurig IMU module firmware for QEMU's mps2-an385 (Cortex-M3): the firmware core
// (firmware-protocol/firmware/module.hpp) on the board's timers and UARTs (mps2_hal.hpp), with
// recordings in RAM (ram_storage.hpp) and a BNO055 register model fed with the host's motion
// (bno055_register_model.hpp, motion_feed.hpp). docs/firmware.md, "The QEMU image".
//   UART0: the host link (the module protocol), UART1: the motion feed, UART2: the console.
// The console prints a banner and, every second, one `stats` line: the stack high-water mark,
// the sampler's worst lateness (since boot and since the current or last recording started),
// missed slots, feed steps and link byte counts.
#include <atomic>
#include <cstdint>
#include <new>
#include <span>

#include "firmware-protocol/firmware/module.hpp"
#include "firmware-protocol/firmware/module_ram.hpp"
#include "firmware-protocol/firmware/ticks.hpp"
#include "firmware-protocol/qemu-mps2/bno055_register_model.hpp"
#include "firmware-protocol/qemu-mps2/motion_feed.hpp"
#include "firmware-protocol/qemu-mps2/mps2_board.hpp"
#include "firmware-protocol/qemu-mps2/mps2_hal.hpp"
#include "firmware-protocol/qemu-mps2/ram_storage.hpp"
#include "firmware-protocol/qemu-mps2/stack_usage.hpp"

extern "C" std::uint8_t __ramdisk_start[], __ramdisk_end[];

namespace imurig::mps2 {
namespace {

constexpr std::uint32_t kStatsPeriodUs = 1'000'000;
constexpr std::uint32_t kSysTickReload = kSysClkHz / 1'000 - 1;  // a 1 ms wake-up for WFI

/// The sampler's lateness as the firmware sees it (hal::Trace, sampling context).
class LatenessTrace final : public fw::hal::Trace {
 public:
  void imu_sample(std::uint32_t slot_tick, std::uint32_t read_tick) override {
    const std::uint32_t late = read_tick - slot_tick;
    if (late > max_late_us.load(std::memory_order_relaxed)) max_late_us.store(late);
    if (late > rec_max_late_us.load(std::memory_order_relaxed)) rec_max_late_us.store(late);
  }
  void imu_slots_missed(std::uint32_t count) override {
    missed.store(missed.load(std::memory_order_relaxed) + count);
  }
  std::atomic<std::uint32_t> max_late_us{0};
  std::atomic<std::uint32_t> rec_max_late_us{0};
  std::atomic<std::uint32_t> missed{0};
};

Mps2Clock g_clock;
Mps2SampleTimer g_timer(g_clock);
Bno055RegisterModel g_bno(g_clock);
RamStorage g_storage(std::span<std::uint8_t>(__ramdisk_start, __ramdisk_end));
UartLink g_link(kUart0, kUart0RxIrq);
Console g_console;
LatenessTrace g_trace;
MotionFeedDecoder g_feed;
fw::Module* g_module = nullptr;

fw::ModuleId module_id() {
  // "QEMU-MPS2" and the board's SCC id (AN385: 0x41043850): the same on every boot.
  fw::ModuleId id{'Q', 'E', 'M', 'U', '-', 'M', 'P', 'S', '2'};
  const std::uint32_t scc = reg(kSccId);
  for (int i = 0; i < 4; ++i) id[12 + i] = static_cast<std::uint8_t>(scc >> (8 * i));
  return id;
}

void print_kv(const char* key, std::uint64_t value) {
  g_console.print(" ");
  g_console.print(key);
  g_console.print("=");
  g_console.print_u64(value);
}

void print_stats() {
  const fw::SamplerCounters& c = g_module->sampler_counters();
  g_console.print("stats");
  print_kv("uptime_us", g_clock.now_us64());
  print_kv("stack_hwm_bytes", stack_high_water_bytes());
  print_kv("stack_bytes", stack_size_bytes());
  print_kv("max_late_us", g_trace.max_late_us.load());
  print_kv("rec_max_late_us", g_trace.rec_max_late_us.load());
  print_kv("missed_slots", g_trace.missed.load());
  print_kv("imu_samples", c.imu_samples.load());
  print_kv("feed_steps", g_bno.steps());
  print_kv("feed_rejected", g_feed.rejected());
  print_kv("feed_sim_time_us", g_bno.last_sim_time_us());
  print_kv("link_rx_bytes", g_link.rx_bytes());
  print_kv("link_tx_bytes", g_link.tx_bytes());
  g_console.print("\n");
}

void start_systick() {
  reg(0xE000E014) = kSysTickReload;  // SYST_RVR
  reg(0xE000E018) = 0;               // SYST_CVR
  reg(0xE000E010) = 0x7;             // SYST_CSR: processor clock, interrupt, enable
}

/// Sleeps until the next interrupt unless there is work (WFI wakes on a pending interrupt even
/// with PRIMASK set, so nothing that arrives between the check and the WFI is missed).
void idle(const fw::PollHint& hint) {
  const std::uint32_t primask = irq_save();
  if (!hint.more_work && !g_module->main_work_pending() && !g_link.rx_pending()) {
    asm volatile("dsb\n wfi" ::: "memory");
  }
  irq_restore(primask);
}

}  // namespace
}  // namespace imurig::mps2

using namespace imurig::mps2;

extern "C" void Timer0_Handler() {
  g_clock.on_wrap_interrupt();
}

extern "C" void Timer1_Handler() {
  g_timer.acknowledge();
  if (g_module != nullptr) g_module->on_sample_timer();
}

extern "C" void Uart0Rx_Handler() {
  g_link.on_rx_interrupt();
}

extern "C" void Uart1Rx_Handler() {
  reg(kUart1 + kUartIntStatus) = kUartIntRx;
  while ((reg(kUart1 + kUartState) & kUartStateRxFull) != 0) {
    const auto step = g_feed.push(static_cast<std::uint8_t>(reg(kUart1 + kUartData)));
    if (step) g_bno.feed(*step, g_clock.now_us());
  }
  kick_host_io();
}

extern "C" void SysTick_Handler() {}

int main() {
  g_clock.begin();
  g_console.begin();
  g_link.begin();
  uart_begin(kUart1, true);
  nvic_set_priority(kUart1RxIrq, 0x40);
  nvic_enable(kUart1RxIrq);
  g_timer.begin();
  host_io_kick_begin();
  start_systick();

  static const imurig::fw::hal::Hal hal{g_clock, g_timer, g_bno, g_storage, g_link, &g_trace};
  imurig::fw::ModuleOptions options;
  options.module_id = module_id();
  options.sampling_in_interrupt = true;
  g_module = new (imurig::fw::module_ram()) imurig::fw::Module(hal, options);  // no heap
  g_console.print("imurig mps2-an385 image: firmware core ");
  g_console.print_u64(imurig::fw::kFirmwareVersion.major);
  g_console.print(".");
  g_console.print_u64(imurig::fw::kFirmwareVersion.minor);
  g_console.print(".");
  g_console.print_u64(imurig::fw::kFirmwareVersion.patch);
  g_console.print(", ram disk ");
  g_console.print_u64(g_storage.capacity_bytes());
  g_console.print(" B\n");
  g_module->boot();

  std::uint32_t next_stats = kStatsPeriodUs;
  bool was_recording = false;
  bool announced_ready = false;
  for (;;) {
    const imurig::fw::PollHint hint = g_module->poll();
    if (!announced_ready && g_module->ready()) {
      announced_ready = true;  // the host's launcher waits for this line
      g_console.print("module ready\n");
    }
    const bool recording = g_module->recording();
    if (recording && !was_recording) g_trace.rec_max_late_us.store(0);
    was_recording = recording;
    if (imurig::fw::tick_reached(g_clock.now_us(), next_stats)) {
      next_stats += kStatsPeriodUs;
      print_stats();
    }
    g_console.poll();
    idle(hint);
  }
}
