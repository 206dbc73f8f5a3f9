// Start-up of the QEMU mps2 boards (AN386 Cortex-M4F, AN500 Cortex-M7): the vector table, the FPU
// switched on, .data copied and .bss zeroed, static constructors, main(), and its return value as
// QEMU's exit status (semihosting). A fault ends the run with status 99. The free RAM below the
// stack is painted first, so that stack.hpp can measure how deep the stack went.
#include <cstdint>

#include "boogie/mps2/semihosting.hpp"
#include "boogie/mps2/stack.hpp"

extern "C" {
extern std::uint32_t _sidata, _sdata, _edata, _sbss;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int main();
[[noreturn]] void Reset_Handler();
[[noreturn]] void Fault_Handler();
// An image that uses the NMI (the watchdog's) or SysTick defines its own handler.
void NMI_Handler() __attribute__((weak, alias("Fault_Handler")));
void SysTick_Handler() __attribute__((weak, alias("Fault_Handler")));
}

extern "C" [[noreturn]] void Reset_Handler() {
  // CPACR: full access to CP10 and CP11 (the FPU) before any floating-point instruction.
  *reinterpret_cast<volatile std::uint32_t*>(0xE000ED88U) |= 0xFU << 20;
  asm volatile("dsb\n isb" ::: "memory");
  const std::uint32_t* src = &_sidata;
  for (std::uint32_t* dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (std::uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  // Paint the free RAM up to 64 bytes below this frame (the stack's high-water mark, stack.hpp).
  std::uint32_t here = 0;
  asm volatile("mov %0, sp" : "=r"(here));
  for (std::uint32_t* dst = &_ebss; reinterpret_cast<std::uintptr_t>(dst) + 64 < here;) *dst++ = boogie::mps2::kStackPaint;
  for (void (**f)() = __init_array_start; f < __init_array_end; ++f) (*f)();
  boogie::mps2::exit(main());
}

extern "C" [[noreturn]] void Fault_Handler() {
  boogie::mps2::write("FAULT\n");
  boogie::mps2::exit(99);
}

// The first 16 entries: the initial stack pointer, reset, and the core's exceptions.
__attribute__((section(".isr_vector"), used)) void (*const g_vectors[16])() = {
    reinterpret_cast<void (*)()>(&_estack), Reset_Handler, NMI_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    nullptr, nullptr, nullptr, nullptr, Fault_Handler, Fault_Handler, nullptr, Fault_Handler, SysTick_Handler};
