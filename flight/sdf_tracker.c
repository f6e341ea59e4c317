/* symdock flight — the onboard tracker: sdf_init, sdf_step, sdf_rate (docs/flight.md §3, §4).
 *
 * The law is the one of docs/physics.md §12 with the feedback error formed from the encoders and
 * the camera (docs/flight.md §3.2):
 *   q = symmetric joints of the encoders, J_v(q) and phi_1(q) from the symmetric model;
 *   dP = R(phi_1 + pi) target_rel          the camera vector in the reference frame;
 *   t < T:  e = dP - d_plan(t_k), d_plan(t) = P_T(t) - p_A(q_plan(t)) (planning frame),
 *           corr = J_v^+ K e (variable damping, sigma_0 = lambda_0 = feedback_sigma0), held over the
 *           hold; over the hold ending at T ramped to zero (terminal_ramp 1) or to the arrival
 *           correction a (terminal_ramp 2, arrival_correction): command qdot_plan(t) + w(t) corr
 *           + (1 - w(t)) a;
 *   t >= T: u = dP / |dP| min(V_e, |dP| / dT), command J_v^+ u (paper Eq. 43), held;
 * full-joint rates, scaled down uniformly to max_rate. */
#include "sdf_internal.h"

/* sdf_real must be float or double and times double (a negative array size stops the build). */
typedef char sdf_types_check[(sizeof(sdf_real) == (SDF_REAL_IS_FLOAT ? 4u : 8u) && sizeof(sdf_time) == 8u) ? 1 : -1];

static void zero_reals(sdf_real v[], int32_t count) {
  int32_t i;
  for (i = 0; i < count && i < SDF_MAX_FULL_JOINTS; ++i) {
    v[i] = SDF_R(0.0);
  }
}

/* Writes a zero-rate output (the safe command of every fault). */
static sdf_status zero_output(sdf_output *out, sdf_mode mode, sdf_status status, sdf_time t_next) {
  zero_reals(out->rate, SDF_MAX_FULL_JOINTS);
  out->mode = (int32_t)mode;
  out->status = (int32_t)status;
  out->t_next = t_next;
  out->sigma_min = SDF_R(0.0);
  out->distance = SDF_R(0.0);
  return status;
}

static sdf_status enter_safe_hold(sdf_tracker *tr, sdf_status cause, sdf_output *out) {
  tr->fault = (int32_t)cause;
  tr->mode = SDF_MODE_SAFE_HOLD; /* one store: sdf_rate commands zero from here on */
  return zero_output(out, SDF_MODE_SAFE_HOLD, cause, tr->t_k);
}

static int finite_reals(const sdf_real *v, size_t count) {
  size_t i;
  for (i = 0; i < count && i < (size_t)SDF_MAX_KNOTS * (size_t)SDF_MAX_JOINTS; ++i) {
    if (!SDF_FINITE_REAL(v[i])) {
      return 0;
    }
  }
  return 1;
}

/* Value checks of a plan whose sizes and CRCs passed (docs/flight.md §2.2). */
static int plan_values_ok(const sdf_plan *p) {
  const sdf_model *m = &p->model;
  const sdf_gains *g = &p->gains;
  const sdf_limits *lim = &p->limits;
  const sdf_timing *tm = &p->timing;
  const sdf_trajectory *tr = &p->trajectory;
  const int32_t N = m->n_joints, K = tr->n_knots;
  int32_t i;
  if (!(m->l_star >= SDF_R(0.0) && SDF_FINITE_REAL(m->l_star) && m->total_length > SDF_R(0.0) &&
        SDF_FINITE_REAL(m->total_length))) {
    return 0;
  }
  for (i = 0; i < N && i < SDF_MAX_JOINTS; ++i) {
    const sdf_real c_want = (i == N - 1 && m->parity == 0) ? SDF_R(0.5) : SDF_R(1.0);
    if (!(m->length[i] > SDF_R(0.0) && SDF_FINITE_REAL(m->length[i]))) {
      return 0;
    }
    if (!(m->mass_factor[i] >= SDF_R(0.0) && m->mass_factor[i] <= SDF_R(1.0))) {
      return 0;
    }
    if (!sdf_same_real(m->c[i], c_want)) {
      return 0;
    }
  }
  if (!(g->gain > SDF_R(0.0) && g->gain < SDF_R(2.0))) {
    return 0;
  }
  if (!(g->feedback_sigma0 > SDF_R(0.0) && SDF_FINITE_REAL(g->feedback_sigma0))) {
    return 0;
  }
  if (!(g->final_sigma0 >= SDF_R(0.0) && SDF_FINITE_REAL(g->final_sigma0))) {
    return 0;
  }
  if (!(g->final_lambda0 >= SDF_R(0.0) && SDF_FINITE_REAL(g->final_lambda0))) {
    return 0;
  }
  if (!(g->singular_threshold >= SDF_R(0.0) && SDF_FINITE_REAL(g->singular_threshold))) {
    return 0;
  }
  if (!(g->speed > SDF_R(0.0) && SDF_FINITE_REAL(g->speed))) {
    return 0;
  }
  if (!(g->capture_tolerance > SDF_R(0.0) && SDF_FINITE_REAL(g->capture_tolerance))) {
    return 0;
  }
  if (g->terminal_ramp < 0 || g->terminal_ramp > 2) {
    return 0;
  }
  if (!(lim->max_rate > SDF_R(0.0) && SDF_FINITE_REAL(lim->max_rate))) {
    return 0;
  }
  if (!(lim->encoder_min < lim->encoder_max && SDF_FINITE_REAL(lim->encoder_min) && SDF_FINITE_REAL(lim->encoder_max))) {
    return 0;
  }
  if (!(lim->max_target_range > SDF_R(0.0) && SDF_FINITE_REAL(lim->max_target_range))) {
    return 0;
  }
  if (lim->max_vision_dropout < 0 || lim->max_vision_dropout > SDF_MAX_VISION_DROPOUT) {
    return 0;
  }
  /* Times within SDF_MAX_TIME: every time and 1 / dT is then representable in the real type. */
  if (!(tm->sampling_time >= SDF_MIN_SAMPLING_TIME && tm->sampling_time <= SDF_MAX_TIME)) {
    return 0;
  }
  if (!(tm->extra_time >= 0.0 && tm->extra_time <= SDF_MAX_TIME)) {
    return 0;
  }
  if (!(tm->max_hold >= tm->sampling_time && tm->max_hold <= SDF_MAX_TIME)) {
    return 0;
  }
  if (!sdf_same_time(tr->knot_t[0], 0.0)) {
    return 0;
  }
  for (i = 1; i < K && i < SDF_MAX_KNOTS; ++i) {
    if (!(tr->knot_t[i] > tr->knot_t[i - 1] && tr->knot_t[i] <= SDF_MAX_TIME)) {
      return 0;
    }
  }
  if (!finite_reals(tr->knot_q, (size_t)K * (size_t)N) || !finite_reals(tr->knot_qd, (size_t)K * (size_t)N)) {
    return 0;
  }
  if (!finite_reals(p->target.p0, 2u) || !finite_reals(p->target.v, 2u)) {
    return 0;
  }
  return 1;
}

sdf_status sdf_init_abi(sdf_tracker *tracker, const sdf_plan *plan, sdf_time t_start, uint32_t abi_tag,
                        uint32_t tracker_size, uint32_t input_size, uint32_t output_size) {
  const sdf_model *m;
  const sdf_trajectory *tr;
  sdf_time t_end;
  int32_t h;
  if (tracker == NULL) {
    return SDF_ERR_NULL;
  }
  tracker->magic = 0u; /* the first field: inside any caller's sdf_tracker */
  if (abi_tag != SDF_ABI_TAG || tracker_size != (uint32_t)sizeof(sdf_tracker) ||
      input_size != (uint32_t)sizeof(sdf_input) || output_size != (uint32_t)sizeof(sdf_output)) {
    return SDF_ERR_ABI;
  }
  tracker->plan = NULL;
  if (plan == NULL) {
    return SDF_ERR_NULL;
  }
  m = &plan->model;
  tr = &plan->trajectory;
  if (plan->schema != SDF_PLAN_SCHEMA || plan->real_size != (uint32_t)sizeof(sdf_real)) {
    return SDF_ERR_SCHEMA;
  }
  if (m->n_links < 2 || m->n_links > SDF_MAX_LINKS || m->n_joints != m->n_links / 2 || m->parity != m->n_links % 2 ||
      tr->n_knots < 2 || tr->n_knots > SDF_MAX_KNOTS ||
      (tr->interpolation != SDF_INTERP_CUBIC_HERMITE && tr->interpolation != SDF_INTERP_QUADRATIC)) {
    return SDF_ERR_SIZE;
  }
  if (sdf_plan_header_crc(plan) != plan->header_crc) {
    return SDF_ERR_HEADER_CRC;
  }
  if (m->length == NULL || m->mass_factor == NULL || m->c == NULL || tr->knot_t == NULL || tr->knot_q == NULL ||
      tr->knot_qd == NULL) {
    return SDF_ERR_NULL;
  }
  if (sdf_plan_crc(plan) != plan->crc) {
    return SDF_ERR_CRC;
  }
  if (!plan_values_ok(plan)) {
    return SDF_ERR_PLAN_VALUE;
  }
  /* The time tolerance t_eps = 1e-9 max(1, T + extra) must stay far below dT (at most 1e-2 dT, i.e.
   * at most 1e7 samples of T + extra): otherwise two samples could not be told apart. */
  t_end = tr->knot_t[tr->n_knots - 1] + plan->timing.extra_time;
  if (!(1e-9 * (t_end > 1.0 ? t_end : 1.0) <= 1e-2 * plan->timing.sampling_time)) {
    return SDF_ERR_PLAN_VALUE;
  }
  /* A resume starts inside the plan's flight [0, T + extra_time) (docs/flight.md §4.1). */
  if (!SDF_FINITE_TIME(t_start) || !(t_start >= 0.0 && t_start < t_end)) {
    return SDF_ERR_TIME_RANGE;
  }

  tracker->plan = plan;
  tracker->duration = tr->knot_t[tr->n_knots - 1];
  tracker->t_eps = 1e-9 * (t_end > 1.0 ? t_end : 1.0);
  tracker->inv_dt = (sdf_real)(1.0 / plan->timing.sampling_time);
  tracker->k_gain = plan->gains.gain * tracker->inv_dt;
  tracker->started = 0;
  tracker->vision_missing = 0;
  tracker->mode = SDF_MODE_TRACK;
  tracker->fault = SDF_OK;
  tracker->active = 0;
  tracker->t_start = t_start;
  tracker->t_k = t_start;
  tracker->t_next = t_start;
  for (h = 0; h < 2; ++h) {
    tracker->holds[h].t_k = t_start;
    tracker->holds[h].length = plan->timing.sampling_time;
    tracker->holds[h].mode = 0;
    tracker->holds[h].ramp = 0;
    zero_reals(tracker->holds[h].corr, SDF_MAX_JOINTS);
    zero_reals(tracker->holds[h].arrival, SDF_MAX_JOINTS);
  }
  zero_reals(tracker->ws_q, SDF_MAX_JOINTS);
  zero_reals(tracker->ws_qp, SDF_MAX_JOINTS);
  zero_reals(tracker->ws_jx, SDF_MAX_JOINTS);
  zero_reals(tracker->ws_jy, SDF_MAX_JOINTS);
  zero_reals(tracker->ws_qT, SDF_MAX_JOINTS);
  zero_reals(tracker->ws_qdT, SDF_MAX_JOINTS);
  tracker->magic = SDF_TRACKER_MAGIC;
  return SDF_OK;
}

/* Copies the N symmetric rates into the n - 1 joints (fullJoints), in place: rate[0..N-1] holds q. */
static void expand_full(const sdf_model *m, sdf_real rate[]) {
  const int32_t n = m->n_links, N = m->n_joints;
  int32_t j;
  /* j descending: rate[n-j-1] never overwrites a q still to be read (n - j > N >= j). */
  for (j = N; j >= 1 && j <= SDF_MAX_JOINTS; --j) {
    rate[n - j - 1] = rate[j - 1];
  }
}

/* Uniform scaling of the N symmetric rates to max_rate (the full vector has the same peak). The
 * clamp after the scaling only removes its rounding, which is large when max_rate / peak is
 * subnormal: no command ever exceeds max_rate. */
static void limit_rates(sdf_real max_rate, int32_t N, sdf_real q[]) {
  sdf_real peak = SDF_R(0.0);
  int32_t j;
  for (j = 0; j < N && j < SDF_MAX_JOINTS; ++j) {
    const sdf_real a = SDF_FABS(q[j]);
    if (a > peak) {
      peak = a;
    }
  }
  if (peak > max_rate) {
    const sdf_real f = max_rate / peak;
    for (j = 0; j < N && j < SDF_MAX_JOINTS; ++j) {
      q[j] *= f;
      if (q[j] > max_rate) {
        q[j] = max_rate;
      }
      if (q[j] < -max_rate) {
        q[j] = -max_rate;
      }
    }
  }
}

/* The command at t of the hold hd (mode TRACK, TERMINAL or FEEDBACK): n - 1 rates. Reads only
 * hd and the tracker's fields that sdf_init sets (docs/flight.md §4.2). */
static void command_at(const sdf_tracker *tr, const sdf_hold *hd, sdf_time t, sdf_real rate[]) {
  const sdf_plan *p = tr->plan;
  const int32_t N = p->model.n_joints;
  int32_t j;
  if (hd->mode == (int32_t)SDF_MODE_FEEDBACK) {
    for (j = 0; j < N && j < SDF_MAX_JOINTS; ++j) {
      rate[j] = hd->corr[j];
    }
  } else if (t > tr->duration + tr->t_eps) {
    /* Past T before the next sample: hold still (never the plan's last knot rate). */
    for (j = 0; j < N && j < SDF_MAX_JOINTS; ++j) {
      rate[j] = SDF_R(0.0);
    }
  } else {
    sdf_real w = SDF_R(1.0);
    if (hd->ramp != 0) { /* the terminal ramp 2 (1 - (t - t_k) / h), zero from T on */
      const sdf_time r = 2.0 * (1.0 - (t - hd->t_k) / hd->length);
      w = r > 0.0 ? (sdf_real)r : SDF_R(0.0);
    }
    sdf_trajectory_evaluate(&p->trajectory, N, t, NULL, rate);
    for (j = 0; j < N && j < SDF_MAX_JOINTS; ++j) {
      rate[j] += w * hd->corr[j];
    }
    if (hd->ramp != 0) { /* zero unless terminal_ramp 2: the ramp ends on the arrival correction */
      for (j = 0; j < N && j < SDF_MAX_JOINTS; ++j) {
        rate[j] += (SDF_R(1.0) - w) * hd->arrival[j];
      }
    }
    limit_rates(p->limits.max_rate, N, rate);
  }
  expand_full(&p->model, rate);
}

/* Time checks of a new sample (docs/flight.md §4). */
static sdf_status check_time(const sdf_tracker *tr, sdf_time t) {
  const sdf_time max_hold = tr->plan->timing.max_hold + tr->t_eps;
  if (!SDF_FINITE_TIME(t)) {
    return SDF_ERR_TIME_INVALID;
  }
  if (!tr->started) { /* the first sample: in [t_start, t_start + max_hold] */
    if (t < tr->t_start) {
      return SDF_ERR_TIME_BACKWARDS;
    }
    if (t - tr->t_start > max_hold) {
      return SDF_ERR_TIME_JUMP;
    }
    return SDF_OK;
  }
  if (!(t > tr->t_k)) {
    return SDF_ERR_TIME_BACKWARDS;
  }
  if (t - tr->t_k > max_hold) {
    return SDF_ERR_TIME_JUMP;
  }
  return SDF_OK;
}

static int encoders_ok(const sdf_plan *p, const sdf_input *in) {
  const int32_t joints = p->model.n_links - 1;
  int32_t j;
  if ((in->valid & SDF_VALID_ENCODERS) == 0u) {
    return 0;
  }
  for (j = 0; j < joints && j < SDF_MAX_FULL_JOINTS; ++j) {
    if (!(in->theta[j] >= p->limits.encoder_min && in->theta[j] <= p->limits.encoder_max)) {
      return 0;
    }
  }
  return 1;
}

static int vision_ok(const sdf_plan *p, const sdf_input *in) {
  const sdf_real range = p->limits.max_target_range;
  return (in->valid & SDF_VALID_VISION) != 0u && SDF_FABS(in->target_rel[0]) <= range &&
         SDF_FABS(in->target_rel[1]) <= range;
}

/* The arrival correction a of the hold [t, T] (terminal_ramp 2, docs/flight.md §3.3): the joint
 * rate that, added to qdot_plan(T) at the posture predicted for T,
 *   q_pred = q_plan(T) + (q - q_plan(t)) + (T - t) corr,
 * gives end A the planned arrival velocity:
 *   a = J_v(q_pred)^+ (J_v(q_plan(T)) - J_v(q_pred)) qdot_plan(T).
 * Uses ws_qp (q_plan(t) on entry) for q_pred and ws_jx, ws_jy for the Jacobians; reads hd->corr
 * and writes hd->arrival. */
static void arrival_correction(sdf_tracker *tr, sdf_hold *hd, sdf_time t) {
  const sdf_plan *p = tr->plan;
  const sdf_model *m = &p->model;
  const int32_t N = m->n_joints;
  const sdf_real h = (sdf_real)(tr->duration - t);
  sdf_real v[2] = {SDF_R(0.0), SDF_R(0.0)}, p_end[2];
  int32_t j;
  sdf_trajectory_evaluate(&p->trajectory, N, tr->duration, tr->ws_qT, tr->ws_qdT);
  sdf_forward_kinematics(m, tr->ws_qT, p_end, tr->ws_jx, tr->ws_jy, NULL, NULL);
  for (j = 0; j < N && j < SDF_MAX_JOINTS; ++j) {
    v[0] += tr->ws_jx[j] * tr->ws_qdT[j];
    v[1] += tr->ws_jy[j] * tr->ws_qdT[j];
    tr->ws_qp[j] = tr->ws_qT[j] + (tr->ws_q[j] - tr->ws_qp[j]) + h * hd->corr[j];
  }
  sdf_forward_kinematics(m, tr->ws_qp, p_end, tr->ws_jx, tr->ws_jy, NULL, NULL);
  for (j = 0; j < N && j < SDF_MAX_JOINTS; ++j) {
    v[0] -= tr->ws_jx[j] * tr->ws_qdT[j];
    v[1] -= tr->ws_jy[j] * tr->ws_qdT[j];
  }
  (void)sdf_solve_rate(N, tr->ws_jx, tr->ws_jy, v, p->gains.feedback_sigma0, p->gains.feedback_sigma0, hd->arrival);
}

sdf_status sdf_step(sdf_tracker *tracker, const sdf_input *in, sdf_output *out) {
  const sdf_plan *p;
  const sdf_model *m;
  int32_t N, j;
  sdf_time t, T, dT;
  sdf_status st, result = SDF_OK;
  sdf_real cos1, sin1, p_a[2], dP[2], dist = SDF_R(0.0), sigma;
  int vision;
  int32_t next;
  sdf_hold *nh;
  if (out == NULL) {
    return SDF_ERR_NULL;
  }
  if (tracker == NULL || in == NULL) {
    return zero_output(out, SDF_MODE_SAFE_HOLD, SDF_ERR_NULL, 0.0);
  }
  if (tracker->magic != SDF_TRACKER_MAGIC || tracker->plan == NULL) {
    return zero_output(out, SDF_MODE_SAFE_HOLD, SDF_ERR_NOT_INITIALISED, 0.0);
  }
  if (tracker->mode == (int32_t)SDF_MODE_SAFE_HOLD) {
    return zero_output(out, SDF_MODE_SAFE_HOLD, SDF_ERR_SAFE_HOLD, tracker->t_k);
  }
  if (tracker->mode == (int32_t)SDF_MODE_CAPTURED) {
    return zero_output(out, SDF_MODE_CAPTURED, SDF_OK, tracker->t_k);
  }
  p = tracker->plan;
  m = &p->model;
  N = m->n_joints;
  t = in->t;
  T = tracker->duration;
  dT = p->timing.sampling_time;
  /* The new hold is written into the buffer sdf_rate does not read, published at the end. */
  if (tracker->active == 1) {
    next = 0;
  } else {
    next = 1;
  }
  nh = &tracker->holds[next];

  st = check_time(tracker, t);
  if (st != SDF_OK) {
    /* The sample is refused; the hold's reference time stays that of the last good sample. */
    tracker->started = 1;
    return enter_safe_hold(tracker, st, out);
  }
  tracker->started = 1;
  tracker->t_k = t;
  if (!encoders_ok(p, in)) {
    return enter_safe_hold(tracker, SDF_ERR_ENCODER, out);
  }

  /* Encoder kinematics: q, J_v(q), phi_1(q) (symmetric model in the measured reference frame). */
  sdf_symmetric_joints(m, in->theta, tracker->ws_q);
  sdf_forward_kinematics(m, tracker->ws_q, p_a, tracker->ws_jx, tracker->ws_jy, &cos1, &sin1);
  vision = vision_ok(p, in);
  if (vision != 0) {
    /* dP = R(phi_1 + pi) target_rel: link 1 points P_0 -> P_1 along phi_1 + pi. */
    dP[0] = -(cos1 * in->target_rel[0] - sin1 * in->target_rel[1]);
    dP[1] = -(sin1 * in->target_rel[0] + cos1 * in->target_rel[1]);
    dist = sdf_hypot2(in->target_rel[0], in->target_rel[1]);
    tracker->vision_missing = 0;
  } else {
    dP[0] = SDF_R(0.0);
    dP[1] = SDF_R(0.0);
    if (tracker->vision_missing < p->limits.max_vision_dropout + 1) {
      ++tracker->vision_missing;
    }
    if (tracker->vision_missing > p->limits.max_vision_dropout) {
      return enter_safe_hold(tracker, SDF_ERR_VISION_LOST, out);
    }
    result = SDF_WARN_VISION_DROPOUT;
  }

  nh->t_k = t;
  nh->ramp = 0;
  zero_reals(nh->arrival, N);
  if (t < T - tracker->t_eps) {
    /* Within the plan: feed-forward plus the held correction over [t, t + h). */
    sdf_time h = dT < T - t ? dT : T - t;
    if (T - (t + h) < 1e-3 * dT) { /* no sliver of a last hold */
      h = T - t;
    }
    if (vision != 0) {
      sdf_real p_plan[2], e[2];
      sdf_trajectory_evaluate(&p->trajectory, N, t, tracker->ws_qp, NULL);
      sdf_forward_kinematics(m, tracker->ws_qp, p_plan, NULL, NULL, NULL, NULL);
      /* e = dP - d_plan(t), d_plan = P_T(t) - p_A(q_plan(t)); K e is the wanted end A velocity. */
      e[0] = dP[0] - (p->target.p0[0] + p->target.v[0] * (sdf_real)t - p_plan[0]);
      e[1] = dP[1] - (p->target.p0[1] + p->target.v[1] * (sdf_real)t - p_plan[1]);
      e[0] *= tracker->k_gain;
      e[1] *= tracker->k_gain;
      sigma = sdf_solve_rate(N, tracker->ws_jx, tracker->ws_jy, e, p->gains.feedback_sigma0, p->gains.feedback_sigma0,
                             nh->corr);
      if (!finite_reals(nh->corr, (size_t)N)) {
        return enter_safe_hold(tracker, SDF_ERR_NUMERIC, out);
      }
    } else {
      sigma = sdf_sigma_min(N, tracker->ws_jx, tracker->ws_jy);
      zero_reals(nh->corr, N); /* degraded: the feed-forward alone */
    }
    nh->length = h;
    nh->mode = (t + h >= T - tracker->t_eps) ? SDF_MODE_TERMINAL : SDF_MODE_TRACK;
    if (nh->mode == (int32_t)SDF_MODE_TERMINAL && p->gains.terminal_ramp != 0) {
      nh->ramp = 1;
    }
    if (nh->ramp && p->gains.terminal_ramp == 2 && vision) {
      arrival_correction(tracker, nh, t);
      if (!finite_reals(nh->arrival, (size_t)N)) {
        return enter_safe_hold(tracker, SDF_ERR_NUMERIC, out);
      }
    }
  } else {
    /* From T on: capture, timeout, singular guard, then pure feedback (paper Eq. 43), held. */
    const sdf_time t_end = T + p->timing.extra_time;
    if (vision && dist < p->gains.capture_tolerance) {
      tracker->mode = SDF_MODE_CAPTURED; /* one store: sdf_rate commands zero from here on */
      (void)zero_output(out, SDF_MODE_CAPTURED, SDF_OK, t);
      out->distance = dist;
      out->sigma_min = sdf_sigma_min(N, tracker->ws_jx, tracker->ws_jy);
      return SDF_OK;
    }
    if (t >= t_end - tracker->t_eps) {
      return enter_safe_hold(tracker, SDF_ERR_TIMEOUT, out);
    }
    sigma = sdf_sigma_min(N, tracker->ws_jx, tracker->ws_jy);
    if (p->gains.singular_threshold > SDF_R(0.0) && sigma < p->gains.singular_threshold) {
      return enter_safe_hold(tracker, SDF_ERR_SINGULAR, out);
    }
    if (vision != 0) {
      sdf_real u[2], v = p->gains.speed;
      const sdf_real v_short = dist * tracker->inv_dt;
      if (v_short < v) {
        v = v_short;
      }
      u[0] = dP[0] / dist * v;
      u[1] = dP[1] / dist * v;
      (void)sdf_solve_rate(N, tracker->ws_jx, tracker->ws_jy, u, p->gains.final_sigma0, p->gains.final_lambda0,
                           nh->corr);
      limit_rates(p->limits.max_rate, N, nh->corr);
      if (!finite_reals(nh->corr, (size_t)N)) {
        return enter_safe_hold(tracker, SDF_ERR_NUMERIC, out);
      }
    } else {
      zero_reals(nh->corr, N); /* degraded: wait for the target at zero rate */
    }
    nh->length = dT < t_end - t ? dT : t_end - t;
    nh->mode = SDF_MODE_FEEDBACK;
  }

  /* Publish the new hold: every store to it before the one store of `active`, the mode after. */
  SDF_COMPILER_BARRIER();
  *(volatile int32_t *)&tracker->active = next;
  SDF_COMPILER_BARRIER();
  tracker->mode = nh->mode;
  tracker->t_next = t + nh->length;

  zero_reals(out->rate, SDF_MAX_FULL_JOINTS);
  command_at(tracker, nh, t, out->rate);
  for (j = 0; j < m->n_links - 1 && j < SDF_MAX_FULL_JOINTS; ++j) {
    if (!SDF_FINITE_REAL(out->rate[j])) {
      return enter_safe_hold(tracker, SDF_ERR_NUMERIC, out);
    }
  }
  out->mode = tracker->mode;
  out->status = (int32_t)result;
  out->t_next = tracker->t_next;
  out->sigma_min = sigma;
  out->distance = dist;
  return result;
}

sdf_status sdf_rate(const sdf_tracker *tracker, double t, sdf_real rate[]) {
  const sdf_plan *p;
  const sdf_hold *hd;
  int32_t joints, mode;
  if (tracker == NULL || rate == NULL) {
    return SDF_ERR_NULL;
  }
  if (tracker->magic != SDF_TRACKER_MAGIC || tracker->plan == NULL) {
    return SDF_ERR_NOT_INITIALISED;
  }
  p = tracker->plan;
  joints = p->model.n_links - 1;
  zero_reals(rate, joints);
  /* One read of the published mode and hold (docs/flight.md §4.2): an sdf_step that preempts this
   * call writes the other buffer. */
  mode = *(const volatile int32_t *)&tracker->mode;
  hd = &tracker->holds[*(const volatile int32_t *)&tracker->active == 1 ? 1 : 0];
  if (mode == (int32_t)SDF_MODE_SAFE_HOLD) {
    return SDF_ERR_SAFE_HOLD;
  }
  if (mode == (int32_t)SDF_MODE_CAPTURED) {
    return SDF_OK;
  }
  if (hd->mode == 0) {
    return SDF_ERR_NO_SAMPLE;
  }
  if (!(t >= hd->t_k - tracker->t_eps && t <= hd->t_k + p->timing.max_hold + tracker->t_eps)) {
    return SDF_ERR_TIME_RANGE;
  }
  command_at(tracker, hd, t, rate);
  /* A command that is not finite (knots too close for the plan's rates to be representable) is
   * never written: zero rate. The tracker is const here; sdf_step latches the safe hold when its
   * own sample's command is not finite. */
  if (!finite_reals(rate, (size_t)joints)) {
    zero_reals(rate, joints);
    return SDF_ERR_NUMERIC;
  }
  return SDF_OK;
}
