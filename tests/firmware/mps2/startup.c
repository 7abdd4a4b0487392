/* Bare-metal start for QEMU's mps2-an386 (Cortex-M4F): the vector table, the
   FPU enabled, .data copied and .bss zeroed, static constructors, then main.
   Output and the exit status go to the host through Arm semihosting (newlib's
   librdimon): the program's return value is QEMU's exit status. */
#include <stdint.h>
#include <stdlib.h>

extern uint32_t __data_load[], __data_start[], __data_end[], __bss_start__[], __bss_end__[], __stack_top[];
extern void __libc_init_array(void);
extern void initialise_monitor_handles(void);
extern int main(void);

/* crti/crtn's hooks, empty: the init arrays carry the constructors. */
void _init(void) {}
void _fini(void) {}

#define CPACR (*(volatile uint32_t*)0xE000ED88u)

void Reset_Handler(void) {
  CPACR |= 0xFu << 20; /* full access to CP10 and CP11: the single-precision FPU */
  __asm volatile("dsb\n isb");
  for (uint32_t *src = __data_load, *dst = __data_start; dst < __data_end;) *dst++ = *src++;
  for (uint32_t* dst = __bss_start__; dst < __bss_end__;) *dst++ = 0;
  initialise_monitor_handles();
  __libc_init_array();
  exit(main());
}

/* A fault ends the run with a failure status instead of hanging QEMU. */
static void Fault_Handler(void) { exit(99); }

__attribute__((section(".vectors"), used)) static void (*const vectors[16])(void) = {
    (void (*)(void))(uintptr_t)__stack_top, /* initial main stack pointer */
    Reset_Handler,
    Fault_Handler, /* NMI */
    Fault_Handler, /* HardFault */
    Fault_Handler, /* MemManage */
    Fault_Handler, /* BusFault */
    Fault_Handler, /* UsageFault */
};
