// SPDX-License-Identifier: MIT
#pragma once
// PGGPM_M4_RECORDED(name, file): the file's bytes in flash (section .recorded, which the
// linker script keeps apart from the image's own code and data), as the float arrays
// name[] and name_end[] (little-endian float32, as the host tools write them).

#define PGGPM_M4_RECORDED(name, file)                                                                 \
  extern "C" const float name[];                                                                      \
  extern "C" const float name##_end[];                                                                \
  __asm__(".section .recorded,\"a\"\n\t.balign 4\n\t.global " #name "\n" #name ":\n\t.incbin \"" file \
          "\"\n\t.global " #name "_end\n" #name "_end:\n\t.text\n")
