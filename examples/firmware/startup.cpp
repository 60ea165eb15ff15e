// Reset and vector table for a Cortex-M4F: enable the FPU, set up .data and
// .bss, run static constructors, call firmware_main(), report its result over semihosting.

#include <cstdint>

#include "semihosting.hpp"

extern "C" {
extern std::uint32_t __data_start, __data_end, __data_load, __bss_start, __bss_end, __stack_top;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int firmware_main();  // the application (main.cpp)

[[noreturn]] void reset_handler() {
  // CPACR: full access to CP10/CP11 (the single-precision FPU) before any float code runs.
  auto* cpacr = reinterpret_cast<volatile std::uint32_t*>(0xE000ED88);
  *cpacr = *cpacr | (0xFu << 20);
  asm volatile("dsb\n isb" ::: "memory");
  for (std::uint32_t *src = &__data_load, *dst = &__data_start; dst < &__data_end;) *dst++ = *src++;
  for (std::uint32_t* dst = &__bss_start; dst < &__bss_end;) *dst++ = 0;
  for (auto* init = __init_array_start; init < __init_array_end; ++init) (*init)();
  semihosting::exit(firmware_main() == 0);
}

[[noreturn]] void fault_handler() {
  semihosting::write("firmware: fault exception\n");
  semihosting::exit(false);
}

using Handler = void (*)();
__attribute__((section(".vectors"), used)) const Handler vector_table[16] = {
    reinterpret_cast<Handler>(&__stack_top),  // initial stack pointer
    reset_handler,
    fault_handler,  // NMI
    fault_handler,  // HardFault
    fault_handler,  // MemManage
    fault_handler,  // BusFault
    fault_handler,  // UsageFault
};
}
