#pragma once
// Arm semihosting (what QEMU's -semihosting offers): text out to the host's
// stdout and an exit status, with no C library I/O, no heap and no UART driver.

namespace semihosting {

enum Operation : int { sys_write0 = 0x04, sys_exit = 0x18 };

inline int call(int operation, const void* argument) {
  register int r0 asm("r0") = operation;
  register const void* r1 asm("r1") = argument;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

/// Writes a NUL-terminated string.
inline void write(const char* text) { call(sys_write0, text); }

/// Ends the emulation: QEMU exits with 0 for success, 1 otherwise.
[[noreturn]] inline void exit(bool success) {
  // ADP_Stopped_ApplicationExit, or ADP_Stopped_RunTimeErrorUnknown.
  const int reason = success ? 0x20026 : 0x20023;
  call(sys_exit, reinterpret_cast<const void*>(reason));
  for (;;) {
  }
}

}  // namespace semihosting
