/* symdock flight example — the processor-in-the-loop link (docs/flight.md §5.4): the sensors and
 * actuators are the host's simulation of the true chain (`symdock verify DIR --pil ...`), reached
 * over the board's link (UART1). The host sends each sample's measurements and the servo ticks;
 * the board answers with the tracker's outputs and the instructions each call took.
 *
 * Frame: 0xA5 0x5A, type (1 byte), payload length L (2 bytes), L payload bytes, CRC-32/ISO-HDLC
 * (sdf_crc32) of type, length and payload (4 bytes). Integers and IEEE-754 doubles little-endian;
 * every real travels as a double, whatever sdf_real is.
 *   host -> board  'S' sample:   t, valid (u32), target_rel[2], theta[n-1]
 *                  'R' servo:    t
 *                  'Q' end of run
 *   board -> host  'H' hello:    schema, sizeof(sdf_real), SDF_MAX_JOINTS, n, sdf_init status,
 *                                its instructions, sizeof(sdf_tracker) (u32 each)
 *                  'O' output:   instructions (u32), status (i32), mode (i32), t_next, sigma_min,
 *                                distance, rate[n-1]
 *                  'r' rate:     instructions (u32), status (i32), rate[n-1]
 *                  'E' refused:  1 CRC, 2 type or length (u32); the frame is dropped */
#include "board.h"
#include "plant.h"

#define SYNC0 0xA5u
#define SYNC1 0x5Au
#define MAX_PAYLOAD (8u * (SDF_MAX_FULL_JOINTS + 8u))
#define WAIT_FOREVER 0xFFFFFFFFFFFFFFFFull

typedef struct link_state {
  const sdf_plan *plan;
  unsigned char frame[5u + MAX_PAYLOAD + 4u];
  unsigned char type;                 /* of the frame read */
  uint32_t size;                      /* its payload length */
  int32_t stashed;                    /* a frame read by plant_servo is waiting for plant_sample */
} link_state;

static link_state link;
static const sdf_real zero_rates[SDF_MAX_FULL_JOINTS];

static size_t put_u32(unsigned char *p, uint32_t v) {
  p[0] = (unsigned char)(v & 0xFFu);
  p[1] = (unsigned char)((v >> 8) & 0xFFu);
  p[2] = (unsigned char)((v >> 16) & 0xFFu);
  p[3] = (unsigned char)((v >> 24) & 0xFFu);
  return 4u;
}

static uint32_t get_u32(const unsigned char *p) {
  return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

static size_t put_f64(unsigned char *p, double x) {
  union { double d; uint64_t u; } v;
  v.d = x;
  (void)put_u32(p, (uint32_t)(v.u & 0xFFFFFFFFu));
  (void)put_u32(p + 4, (uint32_t)(v.u >> 32));
  return 8u;
}

static double get_f64(const unsigned char *p) {
  union { double d; uint64_t u; } v;
  v.u = (uint64_t)get_u32(p) | ((uint64_t)get_u32(p + 4) << 32);
  return v.d;
}

/* Sends the payload link.frame[5 .. 5 + size) as a frame of `type`. */
static void send(unsigned char type, uint32_t size) {
  unsigned char *f = link.frame;
  f[0] = SYNC0;
  f[1] = SYNC1;
  f[2] = type;
  f[3] = (unsigned char)(size & 0xFFu);
  f[4] = (unsigned char)(size >> 8);
  (void)put_u32(f + 5 + size, sdf_crc32(0u, f + 2, 3u + size));
  board_link_write(f, 5u + size + 4u);
}

static unsigned char read_byte(void) {
  unsigned char b = 0u;
  while (board_link_read(&b, WAIT_FOREVER) != 0) {
  }
  return b;
}

/* Reads frames until one with a good CRC and a known type of the right length arrives. */
static void receive(void) {
  const uint32_t joints = (uint32_t)(link.plan->model.n_links - 1);
  for (;;) {
    unsigned char *f = link.frame;
    uint32_t i, want;
    if (read_byte() != SYNC0) continue;
    if ((f[1] = read_byte()) != SYNC1) continue;
    f[2] = read_byte();
    f[3] = read_byte();
    f[4] = read_byte();
    link.type = f[2];
    link.size = (uint32_t)f[3] | ((uint32_t)f[4] << 8);
    want = link.type == 'S' ? 8u * (3u + joints) + 4u : link.type == 'R' ? 8u : link.type == 'Q' ? 0u : 0xFFFFu;
    if (link.size > MAX_PAYLOAD) {
      (void)put_u32(f + 5, 2u);
      send('E', 4u);
      continue;
    }
    for (i = 0; i < link.size + 4u; ++i) f[5 + i] = read_byte();
    if (sdf_crc32(0u, f + 2, 3u + link.size) != get_u32(f + 5 + link.size)) {
      (void)put_u32(f + 5, 1u);
      send('E', 4u);
      continue;
    }
    if (link.size != want) {
      (void)put_u32(f + 5, 2u);
      send('E', 4u);
      continue;
    }
    return;
  }
}

int32_t plant_init(const sdf_plan *plan, sdf_status init_status, uint32_t init_insns) {
  unsigned char *p = link.frame + 5;
  link.plan = plan;
  link.stashed = 0;
  p += put_u32(p, SDF_PLAN_SCHEMA);
  p += put_u32(p, (uint32_t)sizeof(sdf_real));
  p += put_u32(p, (uint32_t)SDF_MAX_JOINTS);
  p += put_u32(p, (uint32_t)plan->model.n_links);
  p += put_u32(p, (uint32_t)init_status);
  p += put_u32(p, init_insns);
  (void)put_u32(p, (uint32_t)sizeof(sdf_tracker));
  send('H', 28u);
  board_puts("example: plant: the processor-in-the-loop link (UART1)\n");
  return 0;
}

int32_t plant_sample(sdf_time t_due, sdf_input *in) {
  const int32_t joints = link.plan->model.n_links - 1;
  const unsigned char *p = link.frame + 5;
  int32_t j;
  (void)t_due; /* the host's clock decides */
  for (;;) {
    if (!link.stashed) receive();
    link.stashed = 0;
    if (link.type == 'Q') return PLANT_END;
    if (link.type == 'S') break;
    /* A servo request outside a hold (before the first sample): refused with zero rates. */
    plant_servo_command(0.0, zero_rates, SDF_ERR_NO_SAMPLE, 0u);
  }
  in->t = get_f64(p);
  in->valid = get_u32(p + 8);
  in->target_rel[0] = (sdf_real)get_f64(p + 12);
  in->target_rel[1] = (sdf_real)get_f64(p + 20);
  for (j = 0; j < joints; ++j) in->theta[j] = (sdf_real)get_f64(p + 28 + 8 * j);
  return PLANT_SAMPLE;
}

void plant_command(const sdf_output *out, uint32_t step_insns) {
  const int32_t joints = link.plan->model.n_links - 1;
  unsigned char *p = link.frame + 5;
  int32_t j;
  p += put_u32(p, step_insns);
  p += put_u32(p, (uint32_t)out->status);
  p += put_u32(p, (uint32_t)out->mode);
  p += put_f64(p, out->t_next);
  p += put_f64(p, (double)out->sigma_min);
  p += put_f64(p, (double)out->distance);
  for (j = 0; j < joints; ++j) p += put_f64(p, (double)out->rate[j]);
  send('O', 36u + 8u * (uint32_t)joints);
}

int32_t plant_servo(sdf_time t_due, sdf_time *t) {
  (void)t_due;
  receive();
  if (link.type != 'R') {
    link.stashed = 1;
    return PLANT_DUE;
  }
  *t = get_f64(link.frame + 5);
  return PLANT_SERVO;
}

void plant_servo_command(sdf_time t, const sdf_real rate[], sdf_status st, uint32_t rate_insns) {
  const int32_t joints = link.plan->model.n_links - 1;
  unsigned char *p = link.frame + 5;
  int32_t j;
  (void)t;
  p += put_u32(p, rate_insns);
  p += put_u32(p, (uint32_t)st);
  for (j = 0; j < joints; ++j) p += put_f64(p, (double)rate[j]);
  send('r', 8u + 8u * (uint32_t)joints);
}

void plant_finish(sdf_mode mode) {
  board_puts(mode == SDF_MODE_CAPTURED ? "example: CAPTURED; waiting for the host's end of run\n"
                                       : "example: stopped; waiting for the host's end of run\n");
  for (;;) { /* answer until the host ends the run */
    if (!link.stashed) receive();
    link.stashed = 0;
    if (link.type == 'Q') return;
  }
}
