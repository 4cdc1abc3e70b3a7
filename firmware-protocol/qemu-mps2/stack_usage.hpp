// Stack high-water mark by painting (docs/firmware.md, "Size budget"): the reset handler fills the
// stack below its own frame with a pattern; the deepest word that no longer holds it bounds the
// stack used since boot. Freestanding.
#pragma once

#include <cstdint>

extern "C" std::uint32_t __stack_bottom, __stack_top;

namespace imurig::mps2 {

inline constexpr std::uint32_t kStackPaint = 0xC0FFEE5Au;

/// Paints from the bottom of the stack up to 64 bytes below the current stack pointer.
inline void paint_stack() {
  std::uint32_t* sp = nullptr;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (std::uint32_t* p = &__stack_bottom; p < sp - 16; ++p) *p = kStackPaint;
}

/// Bytes of stack used at most since boot.
inline std::uint32_t stack_high_water_bytes() {
  const std::uint32_t* p = &__stack_bottom;
  while (p < &__stack_top && *p == kStackPaint) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(p));
}

inline std::uint32_t stack_size_bytes() {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(&__stack_bottom));
}

}  // namespace imurig::mps2
