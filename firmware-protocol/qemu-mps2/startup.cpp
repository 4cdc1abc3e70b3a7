// Vector table and reset code of the QEMU image (ARMv7-M ARM §B1.5: the table's first word is
// the initial stack pointer, the second the reset handler; 16 system exceptions, then the
// board's interrupts — 32 on AN385, numbered as in hw/arm/mps2.c). The reset handler copies
// .data, zeroes .bss, paints the stack for the high-water mark (stack_usage.hpp), runs static
// constructors and calls main(). No C library start-up code is linked (-nostartfiles).
#include <cstdint>

#include "firmware-protocol/qemu-mps2/stack_usage.hpp"

extern "C" {
extern std::uint32_t __data_start, __data_end, __data_load, __bss_start, __bss_end;
extern std::uint32_t __stack_bottom, __stack_top;
using InitFunction = void (*)();
extern InitFunction __init_array_start[], __init_array_end[];

int main();
void Reset_Handler();
void Default_Handler();
void HardFault_Handler();
// Board interrupt handlers (main.cpp), weak defaults below.
void Timer0_Handler() __attribute__((weak, alias("Default_Handler")));
void Timer1_Handler() __attribute__((weak, alias("Default_Handler")));
void Uart0Rx_Handler() __attribute__((weak, alias("Default_Handler")));
void Uart1Rx_Handler() __attribute__((weak, alias("Default_Handler")));
void SysTick_Handler() __attribute__((weak, alias("Default_Handler")));
}

namespace {

using Vector = void (*)();
constexpr int kSystemVectors = 16;
constexpr int kBoardIrqs = 32;

}  // namespace

extern "C" __attribute__((section(".isr_vector"), used))
const Vector g_vectors[kSystemVectors + kBoardIrqs] = {
    reinterpret_cast<Vector>(&__stack_top),
    Reset_Handler,
    Default_Handler,    // NMI
    HardFault_Handler,  // HardFault
    Default_Handler,    // MemManage
    Default_Handler,    // BusFault
    Default_Handler,    // UsageFault
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    Default_Handler,  // SVCall
    Default_Handler,  // DebugMonitor
    nullptr,
    Default_Handler,  // PendSV
    SysTick_Handler,
    // IRQ 0: UART0 RX, 1: UART0 TX, 2: UART1 RX, 3: UART1 TX, 4/5: UART2, 6..7: GPIO/…,
    // 8: timer 0, 9: timer 1 (AN385 interrupt map).
    Uart0Rx_Handler,
    Default_Handler,
    Uart1Rx_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Timer0_Handler,
    Timer1_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
};

extern "C" void Reset_Handler() {
  for (std::uint32_t *src = &__data_load, *dst = &__data_start; dst < &__data_end;) *dst++ = *src++;
  for (std::uint32_t* p = &__bss_start; p < &__bss_end; ++p) *p = 0;
  imurig::mps2::paint_stack();
  for (InitFunction* f = __init_array_start; f < __init_array_end; ++f) (*f)();
  main();
  for (;;) {
  }
}

// An unexpected exception: stop here (a debugger attached to QEMU's gdb stub sees where).
extern "C" void Default_Handler() {
  for (;;) {
  }
}
extern "C" void HardFault_Handler() {
  for (;;) {
  }
}

// The C++ runtime pieces a freestanding image needs: a pure virtual call is a bug, and there is
// no heap to delete into.
extern "C" void __cxa_pure_virtual() {
  for (;;) {
  }
}
