// SPDX-License-Identifier: MIT
// Reset and fault handlers and the vector table for QEMU's mps2-an386 (Cortex-M4F):
// copy .data, zero .bss, paint the stack (to measure its use), enable the FPU, run the
// static constructors, call firmware::run, exit through semihosting.
#include <cstdint>

#include "semihosting.hpp"

extern "C" {
extern std::uint32_t __data_start[], __data_end[], __data_load[], __bss_start[], __bss_end[];
extern std::uint32_t __stack_bottom[], __stack_top[];
extern void (*__init_array_start[])(), (*__init_array_end[])();
void reset_handler();
void fault_handler();
}

namespace firmware {
int run();  // the image's program (main.cpp)

inline constexpr std::uint32_t kStackPaint = 0x5a5aa5a5u;

/// Bytes of stack ever used: the painted words still intact are the unused part.
std::uint32_t stack_used() {
  const std::uint32_t* p = __stack_bottom;
  while (p < __stack_top && *p == kStackPaint) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(p));
}
}  // namespace firmware

extern "C" void reset_handler() {
  for (std::uint32_t *d = __data_start, *s = __data_load; d < __data_end;) *d++ = *s++;
  for (std::uint32_t* b = __bss_start; b < __bss_end;) *b++ = 0;
  // Paint the stack below the current frame (this handler uses a few words at the top).
  std::uint32_t* sp;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  for (std::uint32_t* p = __stack_bottom; p < sp - 16; ++p) *p = firmware::kStackPaint;
  // CP10 and CP11 full access (CPACR), then make the FPU state visible.
  *reinterpret_cast<volatile std::uint32_t*>(0xE000ED88u) |= 0xFu << 20;
  __asm__ volatile("dsb\n\tisb" ::: "memory");
  for (auto f = __init_array_start; f < __init_array_end; ++f) (*f)();
  firmware::exit(firmware::run() == 0);
}

extern "C" void fault_handler() {
  firmware::write("fault\n");
  firmware::exit(false);
}

// Initial stack pointer, then the handlers: reset, NMI, HardFault, MemManage, BusFault,
// UsageFault (the rest are unused here).
__attribute__((section(".vectors"), used)) void* const g_vectors[16] = {
    __stack_top,
    reinterpret_cast<void*>(&reset_handler),
    reinterpret_cast<void*>(&fault_handler),
    reinterpret_cast<void*>(&fault_handler),
    reinterpret_cast<void*>(&fault_handler),
    reinterpret_cast<void*>(&fault_handler),
    reinterpret_cast<void*>(&fault_handler),
};
