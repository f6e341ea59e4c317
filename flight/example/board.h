/* symdock flight example — the board layer of the example firmware (docs/flight.md §5.4).
 *
 * What the firmware (main.c) needs from a board: a clock, a console, a byte link and a way to stop.
 * board_mps2.c implements it for the QEMU MPS2 boards (AN500 Cortex-M7, AN386 Cortex-M4F): SysTick
 * on the 25 MHz processor clock, UART0 the console, UART1 the link, semihosting to stop QEMU. A
 * flight computer replaces this file; the tracker library (symdock_flight.h) needs none of it. */
#ifndef SDF_EXAMPLE_BOARD_H
#define SDF_EXAMPLE_BOARD_H

#include <stddef.h>
#include <stdint.h>

/* Starts the clock, the console and the link; measures the instructions per clock tick. */
void board_init(void);
/* Clock ticks since board_init (64-bit, never wraps in practice). */
uint64_t board_ticks(void);
/* Ticks per second of board_ticks. */
uint32_t board_tick_rate(void);
/* Instructions executed between two board_ticks readings (QEMU -icount: calibrated at board_init
 * against a loop of known length; on hardware, the cycles at one instruction per cycle). */
uint32_t board_instructions(uint64_t from, uint64_t to);
/* Busy-waits until board_ticks() >= deadline. */
void board_wait_until(uint64_t deadline);

/* The console: text out (polled). */
void board_puts(const char *s);
/* x with `decimals` digits after the point (|x| < 1e9), or "nan"/"inf". */
void board_put_fixed(double x, int32_t decimals);
void board_put_int(int64_t v);

/* The link: bytes in and out (polled). board_link_read returns 0 when a byte arrived within
 * `timeout_ticks`, -1 otherwise. */
void board_link_write(const unsigned char *data, size_t size);
int32_t board_link_read(unsigned char *byte, uint64_t timeout_ticks);

/* Stops the program with an exit code (QEMU: semihosting SYS_EXIT_EXTENDED); never returns. */
void board_exit(int32_t code);

#endif /* SDF_EXAMPLE_BOARD_H */
