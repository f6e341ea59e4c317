/* symdock flight example — the QEMU MPS2 boards (docs/flight.md §5.4): SysTick, two CMSDK APB
 * UARTs and semihosting. AN500 (Cortex-M7) and AN386 (Cortex-M4F) share this map: UART0 at
 * 0x40004000 (QEMU's first -serial), UART1 at 0x40005000 (the second), SysTick on the 25 MHz
 * processor clock. Not flight code: a flight computer has its own drivers. */
#include <math.h>

#include "board.h"

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define SYST_RELOAD 0xFFFFFFu
#define SYSCLK_HZ 25000000u

#define UART0_BASE 0x40004000u
#define UART1_BASE 0x40005000u
#define UART_DATA(b) (*(volatile uint32_t *)((b) + 0x00u))
#define UART_STATE(b) (*(volatile uint32_t *)((b) + 0x04u))
#define UART_CTRL(b) (*(volatile uint32_t *)((b) + 0x08u))
#define UART_BAUDDIV(b) (*(volatile uint32_t *)((b) + 0x10u))
#define UART_TX_FULL 1u
#define UART_RX_FULL 2u

/* The board's one piece of mutable state: SysTick wraps (written by its interrupt only). */
static volatile uint32_t systick_wraps;
static uint32_t insn_per_tick_q16 = 65536u; /* instructions per tick, 16.16 fixed point */

void SysTick_Handler(void);
void SysTick_Handler(void) { systick_wraps = systick_wraps + 1u; }

uint64_t board_ticks(void) {
  uint32_t hi, lo;
  do { /* a wrap between the two reads: read again */
    hi = systick_wraps;
    lo = SYST_CVR;
  } while (hi != systick_wraps);
  return (uint64_t)hi * (SYST_RELOAD + 1u) + (SYST_RELOAD - lo);
}

uint32_t board_tick_rate(void) { return SYSCLK_HZ; }

uint32_t board_instructions(uint64_t from, uint64_t to) {
  const uint64_t n = ((to - from) * insn_per_tick_q16) >> 16;
  return n > 0xFFFFFFFFu ? 0xFFFFFFFFu : (uint32_t)n;
}

void board_wait_until(uint64_t deadline) {
  while (board_ticks() < deadline) {
  }
}

static void uart_init(uint32_t base) {
  UART_BAUDDIV(base) = 16u;
  UART_CTRL(base) = 3u; /* TX and RX enabled, no interrupts */
}

static void uart_put(uint32_t base, unsigned char c) {
  while ((UART_STATE(base) & UART_TX_FULL) != 0u) {
  }
  UART_DATA(base) = c;
}

void board_init(void) {
  uint32_t n = 20000u;
  uint64_t a, b;
  systick_wraps = 0u;
  SYST_RVR = SYST_RELOAD;
  SYST_CVR = 0u;
  SYST_CSR = 7u; /* enabled, interrupt on wrap, processor clock */
  uart_init(UART0_BASE);
  uart_init(UART1_BASE);
  /* A loop of 2 n + 2 instructions (subs, bne per turn). */
  a = board_ticks();
  __asm__ volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(n));
  b = board_ticks();
  if (b > a) insn_per_tick_q16 = (uint32_t)(((2u * 20000u + 2u) * 65536ull) / (b - a));
}

void board_puts(const char *s) {
  for (; *s != '\0'; ++s) {
    if (*s == '\n') uart_put(UART0_BASE, '\r');
    uart_put(UART0_BASE, (unsigned char)*s);
  }
}

void board_put_int(int64_t v) {
  char buf[24];
  int32_t i = 0;
  uint64_t u = v < 0 ? (uint64_t)(-(v + 1)) + 1u : (uint64_t)v;
  if (v < 0) board_puts("-");
  do {
    buf[i++] = (char)('0' + (int32_t)(u % 10u));
    u /= 10u;
  } while (u != 0u && i < 23);
  while (i > 0) {
    char c[2] = {buf[--i], '\0'};
    board_puts(c);
  }
}

void board_put_fixed(double x, int32_t decimals) {
  uint64_t scale = 1u, whole, frac;
  int32_t i;
  if (isnan(x)) {
    board_puts("nan");
    return;
  }
  if (x > 1e9 || x < -1e9) {
    board_puts(x > 0.0 ? "inf" : "-inf");
    return;
  }
  for (i = 0; i < decimals && i < 9; ++i) scale *= 10u;
  if (x < 0.0) {
    board_puts("-");
    x = -x;
  }
  frac = (uint64_t)(x * (double)scale + 0.5);
  whole = frac / scale;
  frac %= scale;
  board_put_int((int64_t)whole);
  if (decimals <= 0) return;
  board_puts(".");
  for (scale /= 10u; scale > 0u; scale /= 10u) {
    char c[2] = {(char)('0' + (int32_t)((frac / scale) % 10u)), '\0'};
    board_puts(c);
  }
}

void board_link_write(const unsigned char *data, size_t size) {
  size_t i;
  for (i = 0; i < size; ++i) uart_put(UART1_BASE, data[i]);
}

int32_t board_link_read(unsigned char *byte, uint64_t timeout_ticks) {
  const uint64_t deadline = board_ticks() + timeout_ticks;
  while ((UART_STATE(UART1_BASE) & UART_RX_FULL) == 0u) {
    if (board_ticks() > deadline) return -1;
  }
  *byte = (unsigned char)(UART_DATA(UART1_BASE) & 0xFFu);
  return 0;
}

void board_exit(int32_t code) {
  /* SYS_EXIT_EXTENDED (0x20): r1 points to {ADP_Stopped_ApplicationExit, code}. */
  volatile uint32_t block[2];
  block[0] = 0x20026u;
  block[1] = (uint32_t)code;
  __asm__ volatile("mov r0, #0x20\n\tmov r1, %0\n\tbkpt #0xAB" : : "r"(block) : "r0", "r1", "memory");
  for (;;) {
  }
}
