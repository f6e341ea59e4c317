/* symdock flight — the symmetric model's kinematics and rate solve (docs/physics.md §2-§4), the
 * same formulas as kinematics/symmetric_model.cpp in the same order of operations. */
#include <stdbool.h>

#include "sdf_internal.h"

void sdf_symmetric_joints(const sdf_model *model, const sdf_real theta[], sdf_real q[]) {
  const int32_t n = model->n_links, N = model->n_joints;
  int32_t j;
  /* q_j = (theta_j + theta_{n-j}) / 2; for odd n the two middle joints are averaged into q_N. */
  for (j = 1; j <= N && j <= SDF_MAX_JOINTS; ++j) {
    q[j - 1] = SDF_R(0.5) * (theta[j - 1] + theta[n - j - 1]);
  }
}

void sdf_forward_kinematics(const sdf_model *model, const sdf_real q[], sdf_real p_a[2], sdf_real j_x[],
                            sdf_real j_y[], sdf_real *cos_phi1, sdf_real *sin_phi1) {
  const int32_t N = model->n_joints;
  const bool jac = (j_x != NULL) && (j_y != NULL);
  sdf_real acc = SDF_R(0.0), X = model->l_star, Y = SDF_R(0.0), ci = SDF_R(1.0), si = SDF_R(0.0);
  sdf_real sx = SDF_R(0.0), sy = SDF_R(0.0);
  int32_t i;
  /* phi_i = sum_{j>=i} c_j q_j (Eq. 7 corrected), end A by Eq. 2; sin and cos parked in J_v. */
  for (i = N - 1; i >= 0 && i < SDF_MAX_JOINTS; --i) {
    acc += model->c[i] * q[i];
    ci = SDF_COS(acc);
    si = SDF_SIN(acc);
    X += model->length[i] * ci;
    Y += (model->mass_factor[i] * model->length[i]) * si;
    if (jac) {
      j_x[i] = si;
      j_y[i] = ci;
    }
  }
  p_a[0] = X;
  p_a[1] = Y;
  if (cos_phi1 != NULL) {
    *cos_phi1 = ci;
  }
  if (sin_phi1 != NULL) {
    *sin_phi1 = si;
  }
  if (!jac) {
    return;
  }
  /* Eq. 11: J_Xi = -c_i sum_{j<=i} l_j sin phi_j, J_Yi = c_i sum_{j<=i} M_j l_j cos phi_j. */
  for (i = 0; i < N && i < SDF_MAX_JOINTS; ++i) {
    sx += model->length[i] * j_x[i];
    sy += (model->mass_factor[i] * model->length[i]) * j_y[i];
    j_x[i] = -model->c[i] * sx;
    j_y[i] = model->c[i] * sy;
  }
}

/* The Gram matrix J J^T = [g11 g12; g12 g22]. */
static void gram(int32_t n, const sdf_real j_x[], const sdf_real j_y[], sdf_real *g11, sdf_real *g22, sdf_real *g12) {
  sdf_real a = SDF_R(0.0), b = SDF_R(0.0), c = SDF_R(0.0);
  int32_t i;
  for (i = 0; i < n && i < SDF_MAX_JOINTS; ++i) {
    a += j_x[i] * j_x[i];
    b += j_y[i] * j_y[i];
    c += j_x[i] * j_y[i];
  }
  *g11 = a;
  *g22 = b;
  *g12 = c;
}

/* Singular values of J from its Gram matrix (docs/physics.md §4). */
static void singular_values(int32_t n, sdf_real g11, sdf_real g22, sdf_real g12, sdf_real *s_min, sdf_real *s_max) {
  const sdf_real mean = SDF_R(0.5) * (g11 + g22);
  const sdf_real rad = sdf_hypot2(SDF_R(0.5) * (g11 - g22), g12);
  const sdf_real hi = mean + rad, lo = mean - rad;
  *s_max = SDF_SQRT(hi > SDF_R(0.0) ? hi : SDF_R(0.0));
  *s_min = n == 1 ? *s_max : SDF_SQRT(lo > SDF_R(0.0) ? lo : SDF_R(0.0));
}

sdf_real sdf_sigma_min(int32_t n, const sdf_real j_x[], const sdf_real j_y[]) {
  sdf_real g11, g22, g12, s_min, s_max;
  gram(n, j_x, j_y, &g11, &g22, &g12);
  if (n == 1) {
    return SDF_SQRT(g11 + g22);
  }
  singular_values(n, g11, g22, g12, &s_min, &s_max);
  return s_min;
}

sdf_real sdf_solve_rate(int32_t n, const sdf_real j_x[], const sdf_real j_y[], const sdf_real v[2], sdf_real sigma0,
                        sdf_real lambda0, sdf_real qd[]) {
  sdf_real g11, g22, g12, s_min, s_max, lambda2 = SDF_R(0.0), a11, a22, det, w1, w2;
  int32_t i;
  gram(n, j_x, j_y, &g11, &g22, &g12);
  singular_values(n, g11, g22, g12, &s_min, &s_max);
  if (s_min < sigma0) {
    const sdf_real r = s_min / sigma0;
    lambda2 = (SDF_R(1.0) - r * r) * lambda0 * lambda0;
  }
  if (n == 1 && sdf_same_real(lambda2, SDF_R(0.0))) { /* least squares (J^T J)^{-1} J^T v */
    const sdf_real jj = g11 + g22;
    qd[0] = jj > SDF_R(0.0) ? (j_x[0] * v[0] + j_y[0] * v[1]) / jj : SDF_R(0.0);
    return s_min;
  }
  a11 = g11 + lambda2;
  a22 = g22 + lambda2;
  det = a11 * a22 - g12 * g12;
  if (!(det > SDF_R(0.0))) {
    for (i = 0; i < n && i < SDF_MAX_JOINTS; ++i) {
      qd[i] = SDF_R(0.0);
    }
    return s_min;
  }
  w1 = (a22 * v[0] - g12 * v[1]) / det;
  w2 = (-g12 * v[0] + a11 * v[1]) / det;
  for (i = 0; i < n && i < SDF_MAX_JOINTS; ++i) {
    qd[i] = j_x[i] * w1 + j_y[i] * w2;
  }
  return s_min;
}
