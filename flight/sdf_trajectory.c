/* symdock flight — evaluation of the plan's joint trajectory, the formulas of
 * planner/trajectory.cpp (Trajectory::evaluate) in the same order of operations. */
#include "sdf_internal.h"

void sdf_trajectory_evaluate(const sdf_trajectory *trajectory, int32_t n, sdf_time t, sdf_real q[], sdf_real qd[]) {
  int32_t K, lo = 0, hi, step, k, j;
  const sdf_time *times;
  sdf_time tc, h_t, tau_t;
  sdf_real h, tau;
  if (n < 1 || n > SDF_MAX_JOINTS) { /* nothing can be written */
    return;
  }
  if (trajectory == NULL || trajectory->knot_t == NULL || trajectory->knot_q == NULL || trajectory->knot_qd == NULL ||
      trajectory->n_knots < 2 || trajectory->n_knots > SDF_MAX_KNOTS || !SDF_FINITE_TIME(t)) {
    for (j = 0; j < n; ++j) { /* an invalid trajectory or time: zeros */
      if (q != NULL) {
        q[j] = SDF_R(0.0);
      }
      if (qd != NULL) {
        qd[j] = SDF_R(0.0);
      }
    }
    return;
  }
  K = trajectory->n_knots;
  hi = K;
  times = trajectory->knot_t;
  tc = t; /* t clamped into [knot_t[0], T] */
  if (tc < times[0]) {
    tc = times[0];
  }
  if (tc > times[K - 1]) {
    tc = times[K - 1];
  }
  /* The interval k with times[k] <= t <= times[k+1]: upper_bound(t) - 1, clamped to [0, K-2]. */
  for (step = 0; step < SDF_SEARCH_STEPS && lo < hi; ++step) {
    const int32_t mid = lo + (hi - lo) / 2;
    if (times[mid] <= tc) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  k = lo - 1;
  if (k < 0) {
    k = 0;
  }
  if (k > K - 2) {
    k = K - 2;
  }
  h_t = times[k + 1] - times[k];
  tau_t = tc - times[k];
  h = (sdf_real)h_t;
  tau = (sdf_real)tau_t;
  if (trajectory->interpolation == SDF_INTERP_CUBIC_HERMITE) {
    const sdf_time s_t = tau_t / h_t;
    const sdf_real s = (sdf_real)s_t, s2 = s * s, s3 = s2 * s;
    const sdf_real h00 = SDF_R(2.0) * s3 - SDF_R(3.0) * s2 + SDF_R(1.0), h10 = s3 - SDF_R(2.0) * s2 + s;
    const sdf_real h01 = SDF_R(-2.0) * s3 + SDF_R(3.0) * s2, h11 = s3 - s2;
    const sdf_real d00 = (SDF_R(6.0) * s2 - SDF_R(6.0) * s) / h, d10 = SDF_R(3.0) * s2 - SDF_R(4.0) * s + SDF_R(1.0);
    const sdf_real d01 = (SDF_R(-6.0) * s2 + SDF_R(6.0) * s) / h, d11 = SDF_R(3.0) * s2 - SDF_R(2.0) * s;
    const sdf_real *q0 = &trajectory->knot_q[(size_t)k * (size_t)n], *q1 = &q0[n];
    const sdf_real *v0 = &trajectory->knot_qd[(size_t)k * (size_t)n], *v1 = &v0[n];
    for (j = 0; j < n && j < SDF_MAX_JOINTS; ++j) {
      if (q != NULL) {
        q[j] = h00 * q0[j] + h10 * (v0[j] * h) + h01 * q1[j] + h11 * (v1[j] * h);
      }
      if (qd != NULL) {
        qd[j] = d00 * q0[j] + d10 * v0[j] + d01 * q1[j] + d11 * v1[j];
      }
    }
  } else {
    const sdf_real *q0 = &trajectory->knot_q[(size_t)k * (size_t)n];
    const sdf_real *v0 = &trajectory->knot_qd[(size_t)k * (size_t)n], *v1 = &v0[n];
    for (j = 0; j < n && j < SDF_MAX_JOINTS; ++j) {
      const sdf_real a = (v1[j] - v0[j]) / h;
      if (q != NULL) {
        q[j] = q0[j] + v0[j] * tau + SDF_R(0.5) * a * tau * tau;
      }
      if (qd != NULL) {
        qd[j] = v0[j] + a * tau;
      }
    }
  }
}
