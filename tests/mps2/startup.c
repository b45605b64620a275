/* Start-up of the golden images on QEMU's MPS2 boards (Cortex-M7 on mps2-an500, Cortex-M3 on
 * mps2-an385): the vector table, and a reset handler that enables the FPU (on a core that has one)
 * before any floating-point instruction can run, zeroes .bss, runs the
 * C++ constructors (there are none in the kernel; newlib's own), opens semihosting and calls main.
 * Nothing here touches a float register: with CPACR still clear, the first VFP instruction faults. */
#include <stdint.h>
#include <stdlib.h>

extern uint32_t __bss_start__[], __bss_end__[];
/* The linker script's top of the stack, declared as a function so that the vector table is an array
 * of one pointer type (ISO C has no object-to-function pointer conversion). */
extern void __stack_top(void);
extern int main(void);
extern void __libc_init_array(void);
extern void initialise_monitor_handles(void);

void Reset_Handler(void);
static void Fault_Handler(void) {
  for (;;) {
  }
}

__attribute__((section(".vectors"), used)) static void (*const vectors[16])(void) = {
    __stack_top, /* initial stack pointer */
    Reset_Handler,
    Fault_Handler, /* NMI */
    Fault_Handler, /* HardFault */
    Fault_Handler, /* MemManage */
    Fault_Handler, /* BusFault */
    Fault_Handler, /* UsageFault (e.g. a VFP instruction with the FPU off) */
    0, 0, 0, 0,
    Fault_Handler, /* SVCall */
    Fault_Handler, /* DebugMonitor */
    0,
    Fault_Handler, /* PendSV */
    Fault_Handler, /* SysTick */
};

#define CPACR (*(volatile uint32_t*)0xE000ED88u)

__attribute__((noreturn)) void Reset_Handler(void) {
#if defined(__ARM_FP)
  CPACR |= 0xFu << 20; /* CP10 and CP11: full access */
  __asm volatile("dsb\n\tisb" ::: "memory");
#endif
  for (uint32_t* p = __bss_start__; p < __bss_end__; ++p) *p = 0;
  initialise_monitor_handles();
  __libc_init_array();
  exit(main());
}

/* __libc_init_array calls _init, which crti.o would define; this image links no start files. */
void _init(void) {}
void _fini(void) {}
