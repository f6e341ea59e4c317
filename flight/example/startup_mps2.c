/* symdock flight example — start-up of the QEMU MPS2 boards (docs/flight.md §5.4). The vector
 * table at 0x00000000 (mps2.ld): the initial stack pointer, the reset handler, SysTick; every
 * other exception stops in a loop. The reset handler copies .data, clears .bss, enables the FPU
 * (CPACR CP10/CP11 full access) and calls main; main's return stops the board with its code. */
#include <stdint.h>

#include "board.h"

extern uint32_t __data_load__[], __data_start__[], __data_end__[], __bss_start__[], __bss_end__[], __stack_top__[];
extern int main(void);

void Reset_Handler(void);
void Fault_Handler(void);
void SysTick_Handler(void);

void Reset_Handler(void) {
  volatile uint32_t *cpacr = (volatile uint32_t *)0xE000ED88u;
  uint32_t *p;
  const uint32_t *s = __data_load__;
  for (p = __data_start__; p < __data_end__; ++p) *p = *s++;
  for (p = __bss_start__; p < __bss_end__; ++p) *p = 0u;
  *cpacr |= 0xFu << 20;
  __asm__ volatile("dsb\n\tisb" ::: "memory");
  board_exit(main());
}

void Fault_Handler(void) {
  board_puts("example: processor fault\n");
  board_exit(3);
}

typedef void (*vector_entry)(void);
__attribute__((section(".vectors"), used)) const vector_entry vector_table[16] = {
    (vector_entry)(uintptr_t)__stack_top__, Reset_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, 0, 0, 0, 0, Fault_Handler, Fault_Handler, 0, Fault_Handler, SysTick_Handler};
