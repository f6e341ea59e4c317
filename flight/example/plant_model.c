/* symdock flight example — the symmetric model as the plant (docs/flight.md §5.4): the joints
 * follow the commanded rates held over each servo period (theta += rate h), end A and link 1's
 * angle come from the plan's own symmetric model (sdf_forward_kinematics), the target moves as the
 * plan says. This is the world the tracker assumes, without dispersions: a stand-in that lets the
 * firmware run on a board without sensors. `symdock verify DIR --pil` flies the true dynamics.
 *
 * The knot-to-encoder map (docs/flight.md §2.4): encoders theta_j = theta_{n-j} = q_j, j = 1..N. */
#include <math.h>

#include "board.h"
#include "plant.h"

#define SERVO_DIVISIONS 8 /* servo ticks per control period */

typedef struct model_state {
  const sdf_plan *plan;
  uint64_t t0;                        /* board ticks at t = 0 */
  sdf_time t;                         /* time of theta [s] */
  sdf_time servo_t;                   /* last servo tick or sample [s] */
  sdf_real theta[SDF_MAX_FULL_JOINTS];
  sdf_real rate[SDF_MAX_FULL_JOINTS]; /* the command being applied */
  sdf_real error;                     /* |P_T - P_A| at the last sample [m] */
  sdf_real speed;                     /* |v_A - v_T| at the last sample [m/s] */
  uint32_t step_worst, rate_worst, samples;
} model_state;

static model_state model;

static int32_t joints(void) { return model.plan->model.n_links - 1; }

/* theta += rate (t_to - model.t). */
static void advance(sdf_time t_to) {
  const sdf_real h = (sdf_real)(t_to - model.t);
  int32_t j;
  if (!(h > (sdf_real)0)) return;
  for (j = 0; j < joints(); ++j) model.theta[j] += model.rate[j] * h;
  model.t = t_to;
}

static void wait_for(sdf_time t) { board_wait_until(model.t0 + (uint64_t)(t * (double)board_tick_rate())); }

int32_t plant_init(const sdf_plan *plan, sdf_status init_status, uint32_t init_insns) {
  const int32_t n = plan->model.n_links, N = plan->model.n_joints;
  int32_t j;
  model.plan = plan;
  board_puts("example: sdf_init ");
  board_put_int(init_status);
  board_puts(" in ");
  board_put_int(init_insns);
  board_puts(" instructions; plant: the symmetric model on the board\n");
  if (init_status != SDF_OK) return 1;
  for (j = 1; j <= N; ++j) { /* theta_j = theta_{n-j} = q_j at the first knot */
    model.theta[j - 1] = plan->trajectory.knot_q[j - 1];
    model.theta[n - j - 1] = plan->trajectory.knot_q[j - 1];
  }
  for (j = 0; j < n - 1; ++j) model.rate[j] = (sdf_real)0;
  model.t = 0.0;
  model.servo_t = 0.0;
  model.t0 = board_ticks();
  return 0;
}

int32_t plant_sample(sdf_time t_due, sdf_input *in) {
  const sdf_plan *p = model.plan;
  sdf_real q[SDF_MAX_JOINTS], jx[SDF_MAX_JOINTS], jy[SDF_MAX_JOINTS], qd[SDF_MAX_JOINTS], pa[2], d[2], c1, s1, v[2];
  sdf_real norm;
  int32_t j;
  wait_for(t_due);
  advance(t_due);
  model.servo_t = t_due;
  in->t = t_due;
  for (j = 0; j < joints(); ++j) in->theta[j] = model.theta[j];
  sdf_symmetric_joints(&p->model, model.theta, q);
  sdf_symmetric_joints(&p->model, model.rate, qd);
  sdf_forward_kinematics(&p->model, q, pa, jx, jy, &c1, &s1);
  d[0] = p->target.p0[0] + p->target.v[0] * (sdf_real)t_due - pa[0];
  d[1] = p->target.p0[1] + p->target.v[1] * (sdf_real)t_due - pa[1];
  /* The camera vector in link 1's frame: target_rel = R(phi_1 + pi)^T d (docs/flight.md §2.4). */
  in->target_rel[0] = -(c1 * d[0] + s1 * d[1]);
  in->target_rel[1] = -(-s1 * d[0] + c1 * d[1]);
  in->valid = SDF_VALID_ENCODERS | SDF_VALID_VISION;
  v[0] = -p->target.v[0];
  v[1] = -p->target.v[1];
  for (j = 0; j < p->model.n_joints; ++j) {
    v[0] += jx[j] * qd[j];
    v[1] += jy[j] * qd[j];
  }
  norm = (sdf_real)sqrt((double)(d[0] * d[0] + d[1] * d[1]));
  model.error = norm;
  model.speed = (sdf_real)sqrt((double)(v[0] * v[0] + v[1] * v[1]));
  return PLANT_SAMPLE;
}

void plant_command(const sdf_output *out, uint32_t step_insns) {
  int32_t j;
  for (j = 0; j < joints(); ++j) model.rate[j] = out->rate[j];
  if (step_insns > model.step_worst) model.step_worst = step_insns;
  ++model.samples;
}

int32_t plant_servo(sdf_time t_due, sdf_time *t) {
  const sdf_time next = model.servo_t + model.plan->timing.sampling_time / SERVO_DIVISIONS;
  if (next >= t_due - 1e-9) return PLANT_DUE;
  wait_for(next);
  advance(next);
  model.servo_t = next;
  *t = next;
  return PLANT_SERVO;
}

void plant_servo_command(sdf_time t, const sdf_real rate[], sdf_status st, uint32_t rate_insns) {
  int32_t j;
  (void)t;
  for (j = 0; j < joints(); ++j) model.rate[j] = st == SDF_OK ? rate[j] : (sdf_real)0;
  if (rate_insns > model.rate_worst) model.rate_worst = rate_insns;
}

void plant_finish(sdf_mode mode) {
  board_puts(mode == SDF_MODE_CAPTURED ? "example: CAPTURED at t = " : "example: NOT CAPTURED, stopped at t = ");
  board_put_fixed(model.t, 3);
  board_puts(" s, end A error ");
  board_put_fixed(1e3 * (double)model.error, 3);
  board_puts(" mm, speed relative to the target ");
  board_put_fixed((double)model.speed, 5);
  board_puts(" m/s; ");
  board_put_int(model.samples);
  board_puts(" samples, worst sdf_step ");
  board_put_int(model.step_worst);
  board_puts(", worst sdf_rate ");
  board_put_int(model.rate_worst);
  board_puts(" instructions\n");
}
