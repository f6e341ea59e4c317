/* Consumer of `symdock export --format c-header`: a flight computer's check of the table it has in
 * memory. Compiled against the exported header (-include or -DSYMDOCK_PLAN_HEADER) as C99 with
 * -Wall -Wextra -Werror -pedantic and as C++17; recomputes CRC-32/ISO-HDLC (reflected polynomial
 * 0xEDB88320, init and final xor 0xFFFFFFFF) over symdock_plan_table as little-endian float64,
 * row-major, and compares it with SYMDOCK_PLAN_CRC32. Prints "crc32 0x........ rows R cols C
 * first_column <name>"; exit 0 when equal. */
#include <stdio.h>
#include <string.h>

#include SYMDOCK_PLAN_HEADER

static unsigned long crc_update(unsigned long crc, const unsigned char *p, size_t n) {
  size_t i;
  int k;
  for (i = 0; i < n; ++i) {
    crc ^= p[i];
    for (k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320UL & (0UL - (crc & 1UL)));
  }
  return crc;
}

int main(void) {
  unsigned long crc = 0xFFFFFFFFUL;
  int r, c, b;
  for (r = 0; r < SYMDOCK_PLAN_ROWS; ++r) {
    for (c = 0; c < SYMDOCK_PLAN_COLS; ++c) {
      unsigned char bytes[8];
      unsigned long long u;
      double v = symdock_plan_table[r][c];
      memcpy(&u, &v, sizeof u);
      for (b = 0; b < 8; ++b) bytes[b] = (unsigned char)((u >> (8 * b)) & 0xFFu);
      crc = crc_update(crc, bytes, 8);
    }
  }
  crc = (crc ^ 0xFFFFFFFFUL) & 0xFFFFFFFFUL;
  printf("crc32 0x%08lx rows %d cols %d joints %d period %.17g first_column %s\n", crc, SYMDOCK_PLAN_ROWS, SYMDOCK_PLAN_COLS,
         SYMDOCK_PLAN_JOINTS, SYMDOCK_PLAN_PERIOD, symdock_plan_columns[0]);
  return crc == SYMDOCK_PLAN_CRC32 ? 0 : 1;
}
