/* symdock flight — CRC-32/ISO-HDLC and the plan's serialisation for it (docs/flight.md §2.3).
 *
 * CRC-32/ISO-HDLC: reflected polynomial 0xEDB88320, init 0xFFFFFFFF, final xor 0xFFFFFFFF — the
 * CRC of zlib, PNG, Ethernet and boost::crc_32_type. Freestanding C has no library for it, so it is
 * implemented here with a 16-entry table (64 bytes of .rodata, two steps per byte). */
#include "sdf_internal.h"

uint32_t sdf_crc32(uint32_t crc, const unsigned char *data, size_t size) {
  static const uint32_t kNibble[16] = {
      0x00000000u, 0x1DB71064u, 0x3B6E20C8u, 0x26D930ACu, 0x76DC4190u, 0x6B6B51F4u, 0x4DB26158u, 0x5005713Cu,
      0xEDB88320u, 0xF00F9344u, 0xD6D6A3E8u, 0xCB61B38Cu, 0x9B64C2B0u, 0x86D3D2D4u, 0xA00AE278u, 0xBDBDF21Cu};
  uint32_t c = crc ^ 0xFFFFFFFFu;
  size_t i;
  if (data == NULL) { /* no bytes */
    return crc;
  }
  for (i = 0; i < size; ++i) {
    c ^= (uint32_t)data[i];
    c = (c >> 4) ^ kNibble[c & 15u];
    c = (c >> 4) ^ kNibble[c & 15u];
  }
  return c ^ 0xFFFFFFFFu;
}

/* Serialisation: integers as 4 bytes, reals as sizeof(sdf_real) bytes, times as 8 bytes, each
 * little-endian (the IEEE-754 bit pattern taken as an unsigned integer), fields in declaration order. */
static uint32_t crc_u32(uint32_t crc, uint32_t v) {
  unsigned char b[4];
  b[0] = (unsigned char)(v & 0xFFu);
  b[1] = (unsigned char)((v >> 8) & 0xFFu);
  b[2] = (unsigned char)((v >> 16) & 0xFFu);
  b[3] = (unsigned char)((v >> 24) & 0xFFu);
  return sdf_crc32(crc, b, 4u);
}

static uint32_t crc_i32(uint32_t crc, int32_t v) { return crc_u32(crc, (uint32_t)v); }

static uint32_t crc_f64(uint32_t crc, double v) {
  union {
    double d;
    uint64_t u;
  } x;
  x.d = v;
  return crc_u32(crc_u32(crc, (uint32_t)(x.u & 0xFFFFFFFFu)), (uint32_t)(x.u >> 32));
}

static uint32_t crc_real(uint32_t crc, sdf_real v) {
#if SDF_REAL_IS_FLOAT
  union {
    float f;
    uint32_t u;
  } x;
  x.f = v;
  return crc_u32(crc, x.u);
#else
  return crc_f64(crc, v);
#endif
}

static uint32_t crc_reals(uint32_t crc, const sdf_real *v, size_t count) {
  uint32_t c = crc;
  size_t i;
  for (i = 0; i < count; ++i) {
    c = crc_real(c, v[i]);
  }
  return c;
}

uint32_t sdf_plan_header_crc(const sdf_plan *p) {
  uint32_t crc = 0u;
  crc = crc_u32(crc, p->schema);
  crc = crc_u32(crc, p->real_size);
  crc = crc_i32(crc, p->model.n_links);
  crc = crc_i32(crc, p->model.n_joints);
  crc = crc_i32(crc, p->model.parity);
  crc = crc_real(crc, p->model.l_star);
  crc = crc_real(crc, p->model.total_length);
  crc = crc_real(crc, p->gains.gain);
  crc = crc_real(crc, p->gains.feedback_sigma0);
  crc = crc_real(crc, p->gains.final_sigma0);
  crc = crc_real(crc, p->gains.final_lambda0);
  crc = crc_real(crc, p->gains.singular_threshold);
  crc = crc_real(crc, p->gains.speed);
  crc = crc_real(crc, p->gains.capture_tolerance);
  crc = crc_i32(crc, p->gains.terminal_ramp);
  crc = crc_real(crc, p->limits.max_rate);
  crc = crc_real(crc, p->limits.encoder_min);
  crc = crc_real(crc, p->limits.encoder_max);
  crc = crc_real(crc, p->limits.max_target_range);
  crc = crc_i32(crc, p->limits.max_vision_dropout);
  crc = crc_f64(crc, p->timing.sampling_time);
  crc = crc_f64(crc, p->timing.extra_time);
  crc = crc_f64(crc, p->timing.max_hold);
  crc = crc_i32(crc, p->trajectory.interpolation);
  crc = crc_i32(crc, p->trajectory.n_knots);
  crc = crc_real(crc, p->target.p0[0]);
  crc = crc_real(crc, p->target.p0[1]);
  crc = crc_real(crc, p->target.v[0]);
  crc = crc_real(crc, p->target.v[1]);
  return crc;
}

uint32_t sdf_plan_crc(const sdf_plan *p) {
  /* Counts clamped to the compile-time maxima (sdf_init has checked them; a plan beyond them cannot
   * match its CRC anyway). */
  const int32_t n_raw = p->model.n_joints, k_raw = p->trajectory.n_knots;
  const size_t N = (size_t)(n_raw < 0 ? 0 : (n_raw > SDF_MAX_JOINTS ? SDF_MAX_JOINTS : n_raw));
  const size_t K = (size_t)(k_raw < 0 ? 0 : (k_raw > SDF_MAX_KNOTS ? SDF_MAX_KNOTS : k_raw));
  uint32_t crc = sdf_plan_header_crc(p);
  size_t k;
  crc = crc_reals(crc, p->model.length, N);
  crc = crc_reals(crc, p->model.mass_factor, N);
  crc = crc_reals(crc, p->model.c, N);
  for (k = 0; k < K; ++k) {
    crc = crc_f64(crc, p->trajectory.knot_t[k]);
  }
  crc = crc_reals(crc, p->trajectory.knot_q, K * N);
  crc = crc_reals(crc, p->trajectory.knot_qd, K * N);
  return crc;
}
