// The facts of QEMU's `mps2-an385` board (ARM MPS2 with the AN385 Cortex-M3 FPGA image) that the
// image uses. Sources: ARM Application Note AN385 ("Cortex-M3 SMM on V2M-MPS2", memory map and
// interrupt map), the Cortex-M System Design Kit TRM (ARM DDI0479C: APB UART and APB timer
// registers), the ARMv7-M Architecture Reference Manual (NVIC, SysTick, SCB), and QEMU's model of
// the board, hw/arm/mps2.c (25 MHz SYSCLK; UART0..4 at 0x40004000, 0x40005000, 0x40006000,
// 0x40007000, 0x40009000 with RX/TX interrupts 0/1, 2/3, 4/5, 18/19, 20/21; APB timers at
// 0x40000000 and 0x40001000 on interrupts 8 and 9; 4 MB ZBT SSRAM1 at 0x00000000, 4 MB SSRAM2&3
// at 0x20000000, 16 MB PSRAM at 0x21000000), hw/char/cmsdk-apb-uart.c (a one-byte receive buffer
// and a one-byte transmit buffer, no baud-rate pacing) and hw/timer/cmsdk-apb-timer.c (counts
// down, interrupt on the 1 → 0 step, then reloads: a period of RELOAD + 1 cycles).
// Memory map as the image uses it: docs/firmware.md, "The QEMU image".
#pragma once

#include <cstdint>

namespace imurig::mps2 {

inline constexpr std::uint32_t kSysClkHz = 25'000'000;  // hw/arm/mps2.c SYSCLK_FRQ
inline constexpr std::uint32_t kCyclesPerUs = kSysClkHz / 1'000'000;

inline volatile std::uint32_t& reg(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

// ---- CMSDK APB UART (DDI0479C §4.3) ----
inline constexpr std::uintptr_t kUart0 = 0x40004000;  // host link (protocol)
inline constexpr std::uintptr_t kUart1 = 0x40005000;  // motion feed from the host
inline constexpr std::uintptr_t kUart2 = 0x40006000;  // text console
inline constexpr unsigned kUart0RxIrq = 0;
inline constexpr unsigned kUart1RxIrq = 2;
inline constexpr std::uintptr_t kUartData = 0x00;
inline constexpr std::uintptr_t kUartState = 0x04;
inline constexpr std::uintptr_t kUartCtrl = 0x08;
inline constexpr std::uintptr_t kUartIntStatus = 0x0C;  // write 1 to clear
inline constexpr std::uintptr_t kUartBaudDiv = 0x10;
inline constexpr std::uint32_t kUartStateTxFull = 1u << 0;
inline constexpr std::uint32_t kUartStateRxFull = 1u << 1;
inline constexpr std::uint32_t kUartStateRxOverrun = 1u << 3;
inline constexpr std::uint32_t kUartCtrlTxEn = 1u << 0;
inline constexpr std::uint32_t kUartCtrlRxEn = 1u << 1;
inline constexpr std::uint32_t kUartCtrlRxIntEn = 1u << 3;
inline constexpr std::uint32_t kUartIntRx = 1u << 1;

// ---- CMSDK APB timer (DDI0479C §4.2) ----
inline constexpr std::uintptr_t kTimer0 = 0x40000000;  // free-running µs clock
inline constexpr std::uintptr_t kTimer1 = 0x40001000;  // one-shot sample alarm
inline constexpr unsigned kTimer0Irq = 8;
inline constexpr unsigned kTimer1Irq = 9;
inline constexpr std::uintptr_t kTimerCtrl = 0x00;
inline constexpr std::uintptr_t kTimerValue = 0x04;
inline constexpr std::uintptr_t kTimerReload = 0x08;
inline constexpr std::uintptr_t kTimerIntStatus = 0x0C;  // write 1 to clear
inline constexpr std::uint32_t kTimerCtrlEnable = 1u << 0;
inline constexpr std::uint32_t kTimerCtrlIrqEnable = 1u << 3;

// ---- the MPS2 serial communication controller (AN385 §4.5): its ID register ----
inline constexpr std::uintptr_t kSccId = 0x4002F000 + 0xFFC;

// ---- NVIC and SCB (ARMv7-M ARM §B3.4, §B3.2) ----
inline constexpr std::uintptr_t kNvicIser = 0xE000E100;  // set-enable
inline constexpr std::uintptr_t kNvicIcer = 0xE000E180;  // clear-enable
inline constexpr std::uintptr_t kNvicIspr = 0xE000E200;  // set-pending
inline constexpr std::uintptr_t kNvicIcpr = 0xE000E280;  // clear-pending
inline constexpr std::uintptr_t kNvicIpr = 0xE000E400;   // priority bytes

inline void nvic_enable(unsigned irq) {
  reg(kNvicIser) = 1u << irq;
}
inline void nvic_disable(unsigned irq) {
  reg(kNvicIcer) = 1u << irq;
  asm volatile("dsb\n isb" ::: "memory");  // the disable takes effect before the next access
}
inline void nvic_set_pending(unsigned irq) {
  reg(kNvicIspr) = 1u << irq;
}
inline void nvic_clear_pending(unsigned irq) {
  reg(kNvicIcpr) = 1u << irq;
}
inline void nvic_set_priority(unsigned irq, std::uint8_t priority) {
  *reinterpret_cast<volatile std::uint8_t*>(kNvicIpr + irq) = priority;
}

/// Masks every interrupt (PRIMASK) and returns the previous mask, for short critical sections.
inline std::uint32_t irq_save() {
  std::uint32_t primask = 0;
  asm volatile("mrs %0, primask\n cpsid i" : "=r"(primask)::"memory");
  return primask;
}
inline void irq_restore(std::uint32_t primask) {
  asm volatile("msr primask, %0" ::"r"(primask) : "memory");
}

}  // namespace imurig::mps2
