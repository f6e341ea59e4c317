/* symdock flight target — start-up of the emulated flight processor (QEMU MPS2 boards, docs/flight.md §5.2).
 * The vector table at 0x00000000 (link.ld) holds the initial stack pointer and the reset handler;
 * the reset handler copies .data from its load address, enables the FPU (CPACR CP10/CP11 full
 * access, bits 20-23) and enters newlib's _start (rdimon.specs: semihosting C library start-up,
 * which clears .bss, passes the semihosting command line as argv and calls main). Every other
 * exception stops in a loop. */
#include <stdint.h>

extern uint32_t __data_load__[], __data_start__[], __data_end__[], __stack_top__[];
extern void _start(void);

void reset_handler(void);
void fault_handler(void);

void reset_handler(void) {
  volatile uint32_t *cpacr = (volatile uint32_t *)0xE000ED88u;
  const uintptr_t words = ((uintptr_t)__data_end__ - (uintptr_t)__data_start__) / 4u;
  uintptr_t i;
  for (i = 0; i < words; ++i) {
    __data_start__[i] = __data_load__[i];
  }
  *cpacr |= 0x00F00000u; /* CP10 and CP11 full access: bits 20-23 */
  __asm__ volatile("dsb\n\tisb" ::: "memory");
  _start();
  for (;;) {
  }
}

void fault_handler(void) {
  for (;;) {
  }
}

typedef void (*vector_entry)(void);
extern const vector_entry vector_table[16];
__attribute__((section(".vectors"), used)) const vector_entry vector_table[16] = {
    (vector_entry)(uintptr_t)__stack_top__, reset_handler, fault_handler, fault_handler, fault_handler,
    fault_handler, fault_handler, 0, 0, 0, 0, fault_handler, fault_handler, 0, fault_handler, fault_handler};
