// Startup for the Cortex-M targets (QEMU mps2-an385 / mps2-an386): vector table, reset
// handler (.data copy, .bss zero, FPU enable on M4F, static constructors), fault handlers
// that report through semihosting and exit non-zero, and the C++ runtime stubs a
// no-heap, no-exception image needs.
#include <cstdint>

#include "board/semihosting.hpp"

extern "C" {
extern std::uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int main();
void Reset_Handler();
void Default_Handler();
void HardFault_Handler();
void NMI_Handler() __attribute__((weak, alias("Default_Handler")));
void MemManage_Handler() __attribute__((weak, alias("HardFault_Handler")));
void BusFault_Handler() __attribute__((weak, alias("HardFault_Handler")));
void UsageFault_Handler() __attribute__((weak, alias("HardFault_Handler")));
void SVC_Handler() __attribute__((weak, alias("Default_Handler")));
void PendSV_Handler() __attribute__((weak, alias("Default_Handler")));
void SysTick_Handler() __attribute__((weak, alias("Default_Handler")));

// C++ runtime: the image never exits, so static destructors are not registered.
void* __dso_handle = nullptr;
int __cxa_atexit(void (*)(void*), void*, void*) { return 0; }
void __cxa_pure_virtual() { board::semihost_fail("pure virtual call"); }
}

using Handler = void (*)();
__attribute__((section(".isr_vector"), used)) const Handler g_vectors[16] = {
    reinterpret_cast<Handler>(&_estack),
    Reset_Handler,
    NMI_Handler,
    HardFault_Handler,
    MemManage_Handler,
    BusFault_Handler,
    UsageFault_Handler,
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    SVC_Handler,
    nullptr,
    nullptr,
    PendSV_Handler,
    SysTick_Handler,
};

extern "C" void Reset_Handler() {
#if defined(__ARM_FP)
  // CPACR: full access to CP10/CP11 (the FPU) before any float instruction runs.
  volatile std::uint32_t& cpacr = *reinterpret_cast<volatile std::uint32_t*>(0xE000ED88u);
  cpacr = cpacr | (0xFu << 20);
  __asm volatile("dsb\n isb" ::: "memory");
#endif
  const std::uint32_t* src = &_sidata;
  for (std::uint32_t* dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (std::uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0u;
  for (auto* f = __init_array_start; f < __init_array_end; ++f) (*f)();
  const int rc = main();
  board::semihost_exit(rc);
}

extern "C" void Default_Handler() { board::semihost_fail("unexpected interrupt"); }
extern "C" void HardFault_Handler() { board::semihost_fail("hard fault"); }
