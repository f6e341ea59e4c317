/* symdock flight target — replay of a tracker log on the flight processor (docs/flight.md §5.2).
 *
 *   replay LOG.csv [double|float]
 *
 * Initialises the tracker on the compiled-in plan (sdf_plan_data.c), reads LOG.csv (through
 * semihosting on the target, stdio on a host) and re-runs sdf_step on every row's inputs; compares
 * each output with the log: per rate column the largest |deviation|, per row the deviation relative
 * to the row's largest logged rate, and mode and status exactly. Pass criterion:
 *   double: every row's relative deviation <= 1e-12 and no mode or status mismatch;
 *   float:  every rate within the row bound of docs/flight.md §7.3 (floatBound below), no mismatch.
 * On the target it also measures, with the SysTick counter under QEMU -icount (calibrated against a
 * loop of known length), the instructions of sdf_init and of every sdf_step and of sdf_rate at the
 * middle of every hold, and the stack sdf_step and sdf_rate use (painted stack, high-water mark).
 * Prints "replay: PASS" or "replay: FAIL" last; exit status 0 on PASS, 1 on FAIL, 2 on an input
 * error. This is a test harness, not flight code: it uses stdio and static buffers. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sdf_plan_data.h"
#include "symdock_flight.h"

#define NJ (SDF_PLAN_DATA_N_LINKS - 1)
#define NCOLS (1 + NJ + 3 + NJ + 2)

static char line[1 << 16];
static sdf_tracker tracker;
static double max_dev[NJ], max_bound_ratio;

#if defined(__arm__)
#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define PAINT_WORDS 4096u
#define PAINT 0xA5A5A5A5u
static double insn_per_tick = 0.0;

static uint32_t ticks(void) { return SYST_CVR; }
static double insns(uint32_t start, uint32_t end) { return (double)((start - end) & 0xFFFFFFu) * insn_per_tick; }

/* SysTick on the processor clock; calibrated with a loop of 2 n + 2 instructions. */
static void timer_start(void) {
  uint32_t a, b, n = 20000u;
  SYST_RVR = 0xFFFFFFu;
  SYST_CVR = 0u;
  SYST_CSR = 5u;
  a = ticks();
  __asm__ volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(n));
  b = ticks();
  insn_per_tick = (2.0 * 20000.0 + 2.0) / (double)((a - b) & 0xFFFFFFu);
}

/* Paints PAINT_WORDS words below the current stack pointer; returns that stack pointer. */
static uintptr_t paint_stack(void) {
  uintptr_t sp;
  volatile uint32_t *p;
  uint32_t i;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  p = (volatile uint32_t *)(sp - 4u * PAINT_WORDS);
  for (i = 0; i < PAINT_WORDS - 16u; ++i) p[i] = PAINT;
  return sp;
}

/* Bytes below `sp` that were written since paint_stack (the deepest overwritten word). */
static uint32_t stack_used(uintptr_t sp) {
  volatile const uint32_t *p = (volatile const uint32_t *)(sp - 4u * PAINT_WORDS);
  uint32_t i;
  for (i = 0; i < PAINT_WORDS - 16u; ++i) {
    if (p[i] != PAINT) return (uint32_t)(4u * (PAINT_WORDS - i));
  }
  return 0u;
}
#endif

/* Plan quantities of the float bound (docs/flight.md §7.3). */
typedef struct plan_scales {
  double q_max;      /* max |q| over the knots [rad] */
  double h_min;      /* shortest knot interval [s] */
  double sigma_sq;   /* trace bound of J_v J_v^T over all postures [m^2/rad^2] */
  double target;     /* max |P_T(t)| over [0, T + extra] [m] */
} plan_scales;

static plan_scales scales_of(const sdf_plan *p) {
  plan_scales s;
  const sdf_model *m = &p->model;
  const sdf_trajectory *tr = &p->trajectory;
  double sx = 0.0, sy = 0.0, T;
  long k;
  int i;
  s.q_max = 0.0;
  s.h_min = HUGE_VAL;
  s.sigma_sq = 0.0;
  for (k = 0; k < (long)tr->n_knots * m->n_joints; ++k) {
    const double a = fabs((double)tr->knot_q[k]);
    if (a > s.q_max) s.q_max = a;
  }
  for (k = 0; k + 1 < tr->n_knots; ++k) {
    const double h = tr->knot_t[k + 1] - tr->knot_t[k];
    if (h < s.h_min) s.h_min = h;
  }
  /* J_Xi^2 + J_Yi^2 <= c_i^2 ((sum_{j<=i} l_j)^2 + (sum_{j<=i} M_j l_j)^2), docs/physics.md §4. */
  for (i = 0; i < m->n_joints; ++i) {
    const double c = (double)m->c[i];
    sx += (double)m->length[i];
    sy += (double)m->mass_factor[i] * (double)m->length[i];
    s.sigma_sq += c * c * (sx * sx + sy * sy);
  }
  T = tr->knot_t[tr->n_knots - 1] + p->timing.extra_time;
  s.target = sqrt((double)p->target.p0[0] * (double)p->target.p0[0] + (double)p->target.p0[1] * (double)p->target.p0[1]) +
             T * sqrt((double)p->target.v[0] * (double)p->target.v[0] + (double)p->target.v[1] * (double)p->target.v[1]);
  return s;
}

/* The float build's deviation bound for one row [rad/s], docs/flight.md §7.3: first-order rounding
 * of the Hermite rate (the knots' rounding amplified by 1/h), of the feedback error e (the
 * cancelling vectors dP and d_plan, the rounded angles), of the damped 2 x 2 solve (its Gram
 * matrix's sum of N terms relative to its smallest eigenvalue) and of the rate scaling. r_max is
 * the row's largest |rate|. */
static double float_bound(const sdf_plan *p, const plan_scales *s, const sdf_output *o, double r_max) {
  const double u = (double)FLT_EPSILON / 2.0;
  const double N = (double)p->model.n_joints, l = (double)p->model.total_length;
  const double K = (double)p->gains.gain / p->timing.sampling_time;
  const double rate_limit = (double)p->limits.max_rate, dist = (double)o->distance;
  const double sigma = (double)o->sigma_min, angle = 3.0 * N * s->q_max;
  if (o->mode == SDF_MODE_TRACK || o->mode == SDF_MODE_TERMINAL) {
    const double lambda0 = (double)p->gains.feedback_sigma0;
    const double sg = sigma > lambda0 ? sigma : lambda0;            /* |J^+| <= 1 / sg */
    const double E = (4.0 + angle) * dist + 2.0 * s->target + 0.5 * l * (angle + 2.0);  /* |de| / u */
    const double kappa = N * s->sigma_sq / (sg * sg) + angle + 4.0;  /* relative error of J^+ / u */
    return u * (12.0 * s->q_max / s->h_min + 4.0 * r_max + 2.0 * K * E / sg + 2.0 * kappa * (r_max + rate_limit));
  }
  if (o->mode == SDF_MODE_FEEDBACK) {
    const double s0 = (double)p->gains.final_sigma0;
    const double sg = sigma > s0 ? sigma : s0;
    const double kappa = N * s->sigma_sq / (sg * sg) + angle + 4.0;
    return u * (4.0 * r_max + 2.0 * (double)p->gains.speed * (4.0 + angle) / sg + kappa * r_max);
  }
  return 0.0; /* CAPTURED, SAFE_HOLD: exactly zero */
}

int main(int argc, char **argv) {
  FILE *f;
  int rows = 0, mode_bad = 0, status_bad = 0, j, is_float, verbose;
  double max_rel = 0.0;
  plan_scales scales;
  sdf_status st;
#if defined(__arm__)
  double init_insn, step_sum = 0.0, step_max = 0.0, rate_sum = 0.0, rate_max_insn = 0.0;
  uint32_t stack_step = 0u, stack_rate = 0u, t0, t1;
  uintptr_t sp;
  int rate_calls = 0;
  timer_start();
#endif
  if (argc < 2) {
    printf("usage: replay LOG.csv [double|float]\n");
    return 2;
  }
  is_float = SDF_REAL_IS_FLOAT;
  verbose = argc > 3 && strcmp(argv[3], "-v") == 0;
  if (argc > 2 && strcmp(argv[2], is_float ? "float" : "double") != 0) {
    printf("replay: built for %s, asked for %s\n", is_float ? "float" : "double", argv[2]);
    return 2;
  }
  scales = scales_of(&symdock_plan);
#if defined(__arm__)
  t0 = ticks();
#endif
  st = sdf_init(&tracker, &symdock_plan);
#if defined(__arm__)
  t1 = ticks();
  init_insn = insns(t0, t1);
#endif
  printf("replay: %s build, plan n = %d, N = %d, K = %d, sdf_init -> %d; sizeof sdf_tracker %u, sdf_input %u, "
         "sdf_output %u, sdf_plan %u B\n", is_float ? "float" : "double", SDF_PLAN_DATA_N_LINKS, SDF_PLAN_DATA_N_JOINTS,
         SDF_PLAN_DATA_N_KNOTS, (int)st, (unsigned)sizeof(sdf_tracker), (unsigned)sizeof(sdf_input),
         (unsigned)sizeof(sdf_output), (unsigned)sizeof(sdf_plan));
  if (st != SDF_OK) {
    printf("replay: FAIL (sdf_init)\n");
    return 1;
  }
  f = fopen(argv[1], "r");
  if (f == NULL) {
    printf("replay: cannot open %s\n", argv[1]);
    return 2;
  }
  if (fgets(line, sizeof line, f) == NULL) {
    printf("replay: empty log\n");
    return 2;
  }
  while (fgets(line, sizeof line, f) != NULL) {
    double v[NCOLS], scale = 0.0, dev = 0.0, bound;
    sdf_input in;
    sdf_output out;
    char *s = line, *end;
    int c;
    if (line[0] == '\n' || line[0] == '\0') continue;
    for (c = 0; c < NCOLS; ++c) {
      v[c] = strtod(s, &end);
      if (end == s) {
        printf("replay: row %d: column %d is not a number\n", rows + 1, c + 1);
        return 2;
      }
      s = end;
      if (*s == ',') ++s;
    }
    memset(&in, 0, sizeof in);
    in.t = v[0];
    for (j = 0; j < NJ; ++j) in.theta[j] = (sdf_real)v[1 + j];
    in.target_rel[0] = (sdf_real)v[1 + NJ];
    in.target_rel[1] = (sdf_real)v[2 + NJ];
    in.valid = (uint32_t)v[3 + NJ];
#if defined(__arm__)
    sp = paint_stack();
    t0 = ticks();
#endif
    st = sdf_step(&tracker, &in, &out);
#if defined(__arm__)
    t1 = ticks();
    {
      const double n_insn = insns(t0, t1);
      const uint32_t used = stack_used(sp);
      step_sum += n_insn;
      if (n_insn > step_max) step_max = n_insn;
      if (used > stack_step) stack_step = used;
    }
    if (out.mode == SDF_MODE_TRACK || out.mode == SDF_MODE_TERMINAL || out.mode == SDF_MODE_FEEDBACK) {
      sdf_real r[SDF_MAX_FULL_JOINTS];
      const double tm = in.t + 0.5 * (out.t_next - in.t);
      sp = paint_stack();
      t0 = ticks();
      (void)sdf_rate(&tracker, tm, r);
      t1 = ticks();
      {
        const double n_insn = insns(t0, t1);
        const uint32_t used = stack_used(sp);
        rate_sum += n_insn;
        ++rate_calls;
        if (n_insn > rate_max_insn) rate_max_insn = n_insn;
        if (used > stack_rate) stack_rate = used;
      }
    }
#endif
    ++rows;
    if ((int)out.mode != (int)v[3 + 2 * NJ + 1]) ++mode_bad;
    if ((int)st != (int)v[3 + 2 * NJ + 2] || out.status != st) ++status_bad;
    for (j = 0; j < NJ; ++j) {
      const double logged = v[4 + NJ + j], d = fabs((double)out.rate[j] - logged);
      if (fabs(logged) > scale) scale = fabs(logged);
      if (d > dev) dev = d;
      if (d > max_dev[j]) max_dev[j] = d;
    }
    bound = float_bound(&symdock_plan, &scales, &out, scale);
    if (verbose) {
      printf("row %d t %.4f mode %d sigma %.4g dist %.4g scale %.4g dev %.3e bound %.3e\n", rows, in.t, (int)out.mode,
             (double)out.sigma_min, (double)out.distance, scale, dev, bound);
    }
    if (dev > 0.0) {
      /* relative to the row's largest rate, at least 1e-3 of the rate limit (a rate at round-off level) */
      const double floor = 1e-3 * (double)symdock_plan.limits.max_rate;
      const double rel = dev / (scale > floor ? scale : floor);
      if (rel > max_rel) max_rel = rel;
      if (bound > 0.0 && dev / bound > max_bound_ratio) max_bound_ratio = dev / bound;
      if (bound == 0.0) max_bound_ratio = HUGE_VAL;
    }
  }
  fclose(f);
  for (j = 0; j < NJ; ++j) printf("replay: rate_%d max |deviation| %.3e rad/s\n", j + 1, max_dev[j]);
  printf("replay: rows %d, max relative deviation %.3e, max deviation / float bound %.3e, mode mismatches %d, "
         "status mismatches %d\n", rows, max_rel, max_bound_ratio, mode_bad, status_bad);
#if defined(__arm__)
  printf("replay: instructions sdf_init %.0f, sdf_step mean %.0f max %.0f, sdf_rate mean %.0f max %.0f; "
         "stack sdf_step %lu B, sdf_rate %lu B\n", init_insn, rows ? step_sum / rows : 0.0, step_max,
         rate_calls ? rate_sum / rate_calls : 0.0, rate_max_insn, (unsigned long)stack_step, (unsigned long)stack_rate);
#endif
  {
    const int ok = rows > 0 && mode_bad == 0 && status_bad == 0 && (is_float ? max_bound_ratio <= 1.0 : max_rel <= 1e-12);
    printf("replay: %s\n", ok ? "PASS" : "FAIL");
    return ok ? 0 : 1;
  }
}
