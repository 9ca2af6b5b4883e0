// SPDX-License-Identifier: MIT
#pragma once
// Output and exit through ARM semihosting (BKPT 0xAB), which qemu-system-arm serves with
// -semihosting: the firmware needs no UART driver and no C library I/O.

#include <cstdint>

namespace firmware {

inline int semihost(int op, const void* arg) {
  register int r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

/// Writes a NUL-terminated string to the host's stdout.
inline void write(const char* s) { semihost(0x04, s); }  // SYS_WRITE0

/// Ends the emulation: qemu exits with 0 when `ok`, 1 otherwise.
[[noreturn]] inline void exit(bool ok) {
  // SYS_EXIT with ADP_Stopped_ApplicationExit, or ADP_Stopped_RunTimeErrorUnknown.
  semihost(0x18, reinterpret_cast<const void*>(static_cast<std::uintptr_t>(ok ? 0x20026 : 0x20023)));
  for (;;) {
  }
}

/// A line buffer with just the formatting the firmware prints (no printf: newlib's
/// stdio would bring its heap).
class Line {
 public:
  Line& str(const char* s) {
    while (*s && n_ + 1 < sizeof(buf_)) buf_[n_++] = *s++;
    return *this;
  }
  Line& dec(std::uint32_t v) {  // 32 bits: no 64-bit division routine in the image
    char t[11];
    int k = 0;
    do {
      t[k++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v);
    while (k && n_ + 1 < sizeof(buf_)) buf_[n_++] = t[--k];
    return *this;
  }
  Line& hex(std::uint64_t v, int digits) {
    for (int d = digits - 1; d >= 0 && n_ + 1 < sizeof(buf_); --d)
      buf_[n_++] = "0123456789abcdef"[(v >> (4 * d)) & 0xf];
    return *this;
  }
  void print() {
    buf_[n_++] = '\n';
    buf_[n_] = '\0';
    write(buf_);
    n_ = 0;
  }

 private:
  char buf_[120];
  unsigned n_ = 0;
};

}  // namespace firmware
