// The mps2-an385 board behind the firmware core's HAL (firmware-protocol/firmware/hal.hpp):
//  - Clock: APB timer 0 free-running at SYSCLK (25 MHz), counting down from 0xFFFFFFFF; its
//    wrap interrupt (every 171.8 s) extends it to 64 bits, so now_us() = cycles / 25.
//  - SampleTimer: APB timer 1 as a one-shot alarm (stopped in its own interrupt); a tick that is
//    due or past sets the interrupt pending, as the Due's TC0 does.
//  - SerialLink: UART0. Its receive interrupt moves bytes into a ring; when the ring is full it
//    leaves the byte in the UART, and QEMU then stops reading the host's pty (backpressure, no
//    loss). write() fills the one-byte transmit buffer while it is free.
//  - the console: UART2, text, written from the main context through a ring (never blocks).
// Interrupt priorities: all of the image's interrupts share one level, so none preempts another
// (the register model's feed and the sampler never interleave); the main loop runs below them.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "firmware-protocol/firmware/hal.hpp"

namespace imurig::mps2 {

class Mps2Clock final : public fw::hal::Clock {
 public:
  void begin();
  std::uint32_t now_us() override { return static_cast<std::uint32_t>(now_us64()); }
  void delay_us(std::uint32_t us) override;
  std::uint64_t now_us64();
  void on_wrap_interrupt();

 private:
  std::uint32_t wraps_ = 0;
};

class Mps2SampleTimer final : public fw::hal::SampleTimer {
 public:
  explicit Mps2SampleTimer(Mps2Clock& clock) : clock_(clock) {}
  void begin();
  void arm(std::uint32_t tick) override;
  void disarm() override;
  void lock() override;
  void unlock() override;
  /// From the timer's interrupt handler: stops the one-shot.
  void acknowledge();

 private:
  Mps2Clock& clock_;
};

/// A single-producer single-consumer byte ring (one side in an interrupt).
template <std::size_t N>
class ByteRing {
 public:
  bool push(std::uint8_t b) {
    const std::size_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) == N) return false;
    buf_[h % N] = b;
    head_.store(h + 1, std::memory_order_release);
    return true;
  }
  bool pop(std::uint8_t& b) {
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    if (head_.load(std::memory_order_acquire) == t) return false;
    b = buf_[t % N];
    tail_.store(t + 1, std::memory_order_release);
    return true;
  }
  bool full() const { return size() == N; }
  std::size_t size() const {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }

 private:
  std::array<std::uint8_t, N> buf_{};
  std::atomic<std::size_t> head_{0};
  std::atomic<std::size_t> tail_{0};
};

/// QEMU's CMSDK UART model holds one received byte, and QEMU's main loop offers the next one only
/// when it next wakes up — at its next timer deadline, when nothing else happens (hw/char/
/// cmsdk-apb-uart.c does not call back into the character device when the guest reads DATA).
/// Left alone, that paces reception at one byte per timer event (measured: about one per
/// SysTick period; docs/firmware.md, "Measurements"). After taking a byte the receive handlers
/// restart a one-shot of the otherwise unused dual timer (0x40002000, no interrupt): re-arming a
/// QEMU timer wakes QEMU's main loop, which then delivers the next byte at once. Real hardware
/// needs none of this; on it the kick is a harmless timer write.
void host_io_kick_begin();
void kick_host_io();

/// Initialises a CMSDK UART (8N1; the divisor only matters on real hardware: QEMU's model does
/// not pace bytes) with the receive interrupt on or off.
void uart_begin(std::uintptr_t base, bool rx_interrupt);

class UartLink final : public fw::hal::SerialLink {
 public:
  static constexpr std::size_t kRxRingSize = 2048;
  explicit UartLink(std::uintptr_t base, unsigned rx_irq) : base_(base), rx_irq_(rx_irq) {}
  void begin();
  std::size_t read(std::span<std::uint8_t> out) override;
  std::size_t write(std::span<const std::uint8_t> data) override;
  void on_rx_interrupt();
  bool rx_pending() const { return rx_.size() > 0; }
  std::uint32_t rx_bytes() const { return rx_bytes_; }
  std::uint32_t tx_bytes() const { return tx_bytes_; }

 private:
  std::uintptr_t base_;
  unsigned rx_irq_;
  ByteRing<kRxRingSize> rx_;
  std::atomic<bool> rx_paused_{false};
  std::uint32_t rx_bytes_ = 0;
  std::uint32_t tx_bytes_ = 0;
};

/// Text console on UART2 (boot banner, periodic statistics): buffered, drained by poll().
class Console {
 public:
  void begin();
  void print(std::string_view text);
  void print_u64(std::uint64_t value);
  void poll();

 private:
  ByteRing<2048> tx_;
};

}  // namespace imurig::mps2
