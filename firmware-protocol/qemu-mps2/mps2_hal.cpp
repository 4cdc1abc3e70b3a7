#include "firmware-protocol/qemu-mps2/mps2_hal.hpp"

#include "firmware-protocol/qemu-mps2/mps2_board.hpp"

namespace imurig::mps2 {
namespace {

constexpr std::uint8_t kIrqPriority = 0x40;  // one level for every interrupt of the image
constexpr std::uint32_t kBaudDivisor115200 = kSysClkHz / 115'200;

}  // namespace

// ---- clock ----

void Mps2Clock::begin() {
  reg(kTimer0 + kTimerCtrl) = 0;
  reg(kTimer0 + kTimerReload) = 0xFFFFFFFFu;  // also loads VALUE: a period of 2^32 cycles
  reg(kTimer0 + kTimerIntStatus) = 1;
  nvic_set_priority(kTimer0Irq, kIrqPriority);
  nvic_enable(kTimer0Irq);
  reg(kTimer0 + kTimerCtrl) = kTimerCtrlEnable | kTimerCtrlIrqEnable;
}

std::uint64_t Mps2Clock::now_us64() {
  const std::uint32_t primask = irq_save();
  std::uint32_t wraps = wraps_;
  std::uint32_t value = reg(kTimer0 + kTimerValue);
  if ((reg(kTimer0 + kTimerIntStatus) & 1u) != 0) {
    // Wrapped, interrupt not yet serviced: count the wrap, and read a value after it.
    ++wraps;
    value = reg(kTimer0 + kTimerValue);
  }
  irq_restore(primask);
  const std::uint64_t cycles = (std::uint64_t{wraps} << 32) | (0xFFFFFFFFu - value);
  return cycles / kCyclesPerUs;
}

void Mps2Clock::on_wrap_interrupt() {
  reg(kTimer0 + kTimerIntStatus) = 1;
  ++wraps_;
}

void Mps2Clock::delay_us(std::uint32_t us) {
  const std::uint64_t end = now_us64() + us;
  while (now_us64() < end) {
  }
}

// ---- sample timer ----

void Mps2SampleTimer::begin() {
  reg(kTimer1 + kTimerCtrl) = 0;
  reg(kTimer1 + kTimerIntStatus) = 1;
  nvic_set_priority(kTimer1Irq, kIrqPriority);
  nvic_clear_pending(kTimer1Irq);
  nvic_enable(kTimer1Irq);
}

void Mps2SampleTimer::arm(std::uint32_t tick) {
  reg(kTimer1 + kTimerCtrl) = 0;
  reg(kTimer1 + kTimerIntStatus) = 1;
  nvic_clear_pending(kTimer1Irq);
  const auto delta = static_cast<std::int32_t>(tick - clock_.now_us());
  if (delta <= 1) {  // due (or late): fire now
    nvic_set_pending(kTimer1Irq);
    return;
  }
  // At most 171 s fit the 32-bit counter; a later tick fires early and the sampler re-arms.
  constexpr std::uint32_t kMaxUs = 0xFFFFFFFFu / kCyclesPerUs;
  const std::uint32_t us =
      static_cast<std::uint32_t>(delta) < kMaxUs ? static_cast<std::uint32_t>(delta) : kMaxUs;
  reg(kTimer1 + kTimerReload) = us * kCyclesPerUs;
  reg(kTimer1 + kTimerCtrl) = kTimerCtrlEnable | kTimerCtrlIrqEnable;
}

void Mps2SampleTimer::disarm() {
  reg(kTimer1 + kTimerCtrl) = 0;
  reg(kTimer1 + kTimerIntStatus) = 1;
  nvic_clear_pending(kTimer1Irq);
}

void Mps2SampleTimer::lock() {
  nvic_disable(kTimer1Irq);
}
void Mps2SampleTimer::unlock() {
  nvic_enable(kTimer1Irq);
}

void Mps2SampleTimer::acknowledge() {
  reg(kTimer1 + kTimerCtrl) = 0;
  reg(kTimer1 + kTimerIntStatus) = 1;
}

// ---- QEMU main-loop kick (see mps2_hal.hpp) ----

namespace {
constexpr std::uintptr_t kDualTimer1 = 0x40002000;  // CMSDK APB dual timer, timer 1
constexpr std::uintptr_t kDualLoad = 0x00;
constexpr std::uintptr_t kDualControl = 0x08;
// CONTROL: one-shot (bit 0), 32-bit (bit 1), periodic mode (bit 6: LOAD is the limit), enable
// (bit 7); the interrupt (bit 5) stays off.
constexpr std::uint32_t kDualOneShot32 = (1u << 0) | (1u << 1) | (1u << 6);
constexpr std::uint32_t kDualEnable = 1u << 7;
constexpr std::uint32_t kKickCycles = 2;
}  // namespace

void host_io_kick_begin() {
  reg(kDualTimer1 + kDualControl) = kDualOneShot32;
  reg(kDualTimer1 + kDualLoad) = kKickCycles;
  reg(kDualTimer1 + kDualControl) = kDualOneShot32 | kDualEnable;
}

void kick_host_io() {
  reg(kDualTimer1 + kDualLoad) = kKickCycles;  // restarts the expired one-shot
}

// ---- UARTs ----

void uart_begin(std::uintptr_t base, bool rx_interrupt) {
  reg(base + kUartCtrl) = 0;
  reg(base + kUartBaudDiv) = kBaudDivisor115200;
  reg(base + kUartIntStatus) = 0xF;
  reg(base + kUartCtrl) = kUartCtrlTxEn | kUartCtrlRxEn | (rx_interrupt ? kUartCtrlRxIntEn : 0u);
}

void UartLink::begin() {
  uart_begin(base_, true);
  nvic_set_priority(rx_irq_, kIrqPriority);
  nvic_enable(rx_irq_);
}

void UartLink::on_rx_interrupt() {
  // Clear first, then drain: a byte that lands after the last check raises the flag again.
  reg(base_ + kUartIntStatus) = kUartIntRx;
  while ((reg(base_ + kUartState) & kUartStateRxFull) != 0) {
    if (rx_.full()) {
      // Leave the byte in the UART: QEMU reads no more from the host until read() makes room.
      rx_paused_.store(true, std::memory_order_release);
      nvic_disable(rx_irq_);
      return;
    }
    rx_.push(static_cast<std::uint8_t>(reg(base_ + kUartData)));
    ++rx_bytes_;
  }
  kick_host_io();
}

std::size_t UartLink::read(std::span<std::uint8_t> out) {
  std::size_t n = 0;
  while (n < out.size() && rx_.pop(out[n])) ++n;
  if (n > 0 && rx_paused_.load(std::memory_order_acquire)) {
    rx_paused_.store(false, std::memory_order_release);
    nvic_set_pending(rx_irq_);  // collect the byte left in the UART
    nvic_enable(rx_irq_);
  }
  return n;
}

std::size_t UartLink::write(std::span<const std::uint8_t> data) {
  std::size_t n = 0;
  while (n < data.size() && (reg(base_ + kUartState) & kUartStateTxFull) == 0) {
    reg(base_ + kUartData) = data[n++];
  }
  tx_bytes_ += static_cast<std::uint32_t>(n);
  return n;
}

// ---- console ----

void Console::begin() {
  uart_begin(kUart2, false);
}

void Console::print(std::string_view text) {
  for (char c : text) {
    if (!tx_.push(static_cast<std::uint8_t>(c))) return;  // full: the rest is dropped
  }
}

void Console::print_u64(std::uint64_t value) {
  char digits[20];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + value % 10);
    value /= 10;
  } while (value != 0);
  while (n > 0) tx_.push(static_cast<std::uint8_t>(digits[--n]));
}

void Console::poll() {
  std::uint8_t b = 0;
  while ((reg(kUart2 + kUartState) & kUartStateTxFull) == 0 && tx_.pop(b)) {
    reg(kUart2 + kUartData) = b;
  }
}

}  // namespace imurig::mps2
