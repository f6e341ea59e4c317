// symdock — the Lagrangian Hessian of the collocation transcription (planner/collocation.hpp):
//   H = sigma grad^2 f + sum_r lambda_r grad^2 g_r,  lower triangle, each entry once.
//
// Where each second derivative comes from:
//   defects (docs/physics.md §10, the file comment of collocation.hpp): closed form. They are bilinear in T and
//     (qd, u): with dh = 1 / (K - 1), h = T dh,
//       Dq: d2/dT dqd_k = d2/dT dqd_k+1 = -dh/2;  HS also d2/dT du_k = -T dh^2/6 = -d2/dT du_k+1,
//           d2/dT^2 = -dh^2/6 (u_k - u_k+1);   Dv: d2/dT du_k = d2/dT du_k+1 = -dh/2.
//   terminal rows: closed form from the symmetric forward kinematics (docs/physics.md §3-§4, Eqs. 7-11),
//     X = l* + sum_j l_j cos phi_j, Y = sum_j M_j l_j sin phi_j, phi_j = sum_{i>=j} c_i q_i:
//       d2X/dq_i dq_k = -c_i c_k sum_{j<=min(i,k)} l_j cos phi_j,
//       d2Y/dq_i dq_k = -c_i c_k sum_{j<=min(i,k)} M_j l_j sin phi_j,
//     the velocity v = J_v(q) qd (Eq. 11):  d2v/dqd_i dq_k = d2p/dq_i dq_k and, with
//     phidot_j = sum_{i>=j} c_i qd_i,
//       d2v_X/dq_k dq_m =  c_k c_m sum_{j<=min(k,m)} l_j sin phi_j phidot_j,
//       d2v_Y/dq_k dq_m = -c_k c_m sum_{j<=min(k,m)} M_j l_j cos phi_j phidot_j;
//     alignment cos(phi_1 - alpha): -cos(phi_1 - alpha) c_i c_k; v_n, v_t are linear in v;
//     |v_rel|^2: 2 (dv^T dv + v_rel . d2v).  O(N^2) with prefix sums.
//   impact objective without a docking axis, |P|^2 = (|v_rel|^2 - g z^2) / a^2 (collocation.cpp,
//     plasticImpulse): closed form from the same prefix sums, with d2 I_c / dq2 by central
//     differences of the analytic gradient of I_c (structureInertia, 2N evaluations of O(N));
//     with a docking axis, (p / p_ref)^2 (p = v_n / w with the inertia I_c and the lever arm):
//     central differences of its analytic gradient over the terminal node's 2N variables (4N
//     gradient evaluations of O(N) each).
//   rows of the rates between the knots, qd_k + h u_k / 2: the one cross term dh / 2 in (u_k, T).
//   clearance and torque rows: central differences of the analytic first derivatives in the
//     sample's local variables (q for clearance, 2N directions; (q, qd) for torque, 4N
//     evaluations: tau is linear in u, so d2/du2 = 0 and the u columns follow by symmetry), mapped
//     to the decision variables through the sample's linear-in-x, affine-in-T map (nodes: identity;
//     midpoints: the Hermite / trapezoidal midpoint state). The clearance is only piecewise smooth
//     (docs/physics.md §9, planner/collision.hpp): at a switch of witnesses the difference straddles the kink;
//     Ipopt needs the curvature only for its step, the KKT conditions use the exact gradients.
//     Only the active pairs are evaluated (a copy of the collision model restricted to them).
//     The clearance curvature is OFF by default (CollocationOptions::clearance_curvature): its
//     midpoint blocks are dense in (q_k, q_k+1, qd_k, qd_k+1), (4N)^2 / 2 entries each, and their
//     differences cost 2N clearance evaluations per sample, more than the iterations they save on
//     the shipped problems (the same T and statuses either way; docs/benchmarks.md).
// Step of the central differences: 6e-6 (1 + |z|) (about the cube root of the machine epsilon:
// truncation and rounding errors balance near 1e-11 relative); 1e-8 (1 + |z|) for the impact
// objective with a docking axis (kObjectiveFdStep below). tests/test_collocation_hessian.cpp
// checks every part against differences of jacobianValues() / objectiveGradient().
#include "planner/collocation.hpp"

#include "planner/collocation_work.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace symdock {

namespace {
using MapVecConst = Eigen::Map<const VecX>;
constexpr double kFdStep = 6e-6;
// The step for the impact objective with a docking axis: at 1e-8 the rounding error is ~1e-8
// relative of the gradient (its differences are of the smooth p = v_n / w).
constexpr double kObjectiveFdStep = 1e-8;
double fdStep(double z) { return kFdStep * (1.0 + std::abs(z)); }
}  // namespace

CollocationProblem::HessianWork::HessianWork(int N, int max_local, const CollisionModel* active_model)
    : H(MatX::Zero(max_local, max_local)), G(VecX::Zero(max_local)), Gp(VecX::Zero(max_local)),
      Gm(VecX::Zero(max_local)), t(VecX::Zero(max_local)), Ht(VecX::Zero(max_local)), z(VecX::Zero(max_local)),
      zp(VecX::Zero(max_local)), terms(static_cast<std::size_t>(max_local)), nterms(static_cast<std::size_t>(max_local), 0),
      SXc(VecX::Zero(N)), SYs(VecX::Zero(N)), TXs(VecX::Zero(N)), TYc(VecX::Zero(N)) {
  if (active_model != nullptr) {
    active = std::make_unique<CollisionModel>(*active_model);
    adata = std::make_unique<CollisionData>(*active);
    avalues = VecX::Zero(active->numPairs());
    lam = VecX::Zero(active->numPairs());
    agrad = MatX::Zero(active->numPairs(), N);
  }
}

bool CollocationProblem::hasTerminalBlock() const {
  return row_pos_ >= 0 || row_align_ >= 0 || row_vn_ >= 0 || row_speed_ >= 0 ||
         problem_.planning.objective == PlanningSpec::Objective::Impact;
}

void CollocationProblem::terminalHessian(const double* x, double sigma, const double* lambda) {
  HessianWork& S = *hess_;
  Work& W = *work_;
  const int N = N_;
  S.H.topLeftCorner(2 * N, 2 * N).setZero();
  const MapVecConst q(x + qIndex(K_ - 1, 0), N), qd(x + qdIndex(K_ - 1, 0), N);
  terminalKinematicsAt(q, qd);
  const SymmetricData& d = W.term;
  double sxc = 0, sys = 0, txs = 0, tyc = 0;
  for (int j = 0; j < N; ++j) {
    sxc += model_.l(j) * d.cos_phi(j);
    sys += model_.Ml(j) * d.sin_phi(j);
    txs += model_.l(j) * d.sin_phi(j) * W.phidot(j);
    tyc += model_.Ml(j) * d.cos_phi(j) * W.phidot(j);
    S.SXc(j) = sxc;
    S.SYs(j) = sys;
    S.TXs(j) = txs;
    S.TYc(j) = tyc;
  }
  const double lx = row_pos_ >= 0 ? lambda[row_pos_] : 0.0, ly = row_pos_ >= 0 ? lambda[row_pos_ + 1] : 0.0;
  const double la = row_align_ >= 0 ? -lambda[row_align_] * std::cos(d.phi(0) - axis_) : 0.0;
  // Axis rows: v_n = n . v_rel, v_t = perp(n) . v_rel -> weight vector w2 on d2v.
  Vec2 w2 = Vec2::Zero();
  if (row_vn_ >= 0) w2 += lambda[row_vn_] * W.n;
  if (row_vt_ >= 0) w2 += lambda[row_vt_] * perp(W.n);
  // No axis: |v_rel|^2 / s2.
  const double ls = row_speed_ >= 0 ? 2.0 * lambda[row_speed_] / speedRowScale() : 0.0;
  for (int i = 0; i < N; ++i) {
    for (int k = 0; k <= i; ++k) {
      const int mn = k;  // min(i, k)
      const double cc = model_.c(i) * model_.c(k);
      const double d2X = -cc * S.SXc(mn), d2Y = -cc * S.SYs(mn);
      const double d2vX = cc * S.TXs(mn), d2vY = -cc * S.TYc(mn);
      double qq = lx * d2X + ly * d2Y + la * cc + w2.x() * d2vX + w2.y() * d2vY;
      double vq_ik = w2.x() * d2X + w2.y() * d2Y;  // d2/dqd_i dq_k (and by symmetry d2/dqd_k dq_i)
      double vq_ki = vq_ik;
      double vv = 0.0;
      if (ls != 0.0) {
        const Vec2 dv_i = W.dvdq.col(i), dv_k = W.dvdq.col(k), J_i = d.J_v.col(i), J_k = d.J_v.col(k);
        qq += ls * (dv_i.dot(dv_k) + W.vrel.x() * d2vX + W.vrel.y() * d2vY);
        const double curv = W.vrel.x() * d2X + W.vrel.y() * d2Y;
        vq_ik += ls * (J_i.dot(dv_k) + curv);
        vq_ki += ls * (J_k.dot(dv_i) + curv);
        vv = ls * J_i.dot(J_k);
      }
      S.H(i, k) = S.H(k, i) = qq;
      S.H(N + i, k) = S.H(k, N + i) = vq_ik;
      S.H(N + k, i) = S.H(i, N + k) = vq_ki;
      S.H(N + i, N + k) = S.H(N + k, N + i) = vv;
    }
  }
  if (problem_.planning.objective != PlanningSpec::Objective::Impact || sigma == 0.0) return;
  const double p_ref = problem_.target.capture_speed_max * model_.total_mass;
  if (!has_axis_) {
    plasticImpulseHessian(q, options_.impact_objective_scale * sigma / (p_ref * p_ref));
    return;
  }
  // sigma d2f: central differences of the analytic gradient of f over (q, qd) of node K-1.
  S.z.head(N) = q;
  S.z.segment(N, N) = qd;
  auto gradient = [&](VecX& out) {
    terminalKinematicsAt(S.zp.head(N), S.zp.segment(N, N));
    const double scale = options_.impact_objective_scale * 2.0 * W.p / (p_ref * p_ref);
    out.head(N) = scale * W.dp_dq;
    out.segment(N, N) = scale * W.dp_dqd;
  };
  for (int c = 0; c < 2 * N; ++c) {
    const double e = kObjectiveFdStep * (1.0 + std::abs(S.z(c)));
    S.zp.head(2 * N) = S.z.head(2 * N);
    S.zp(c) += e;
    gradient(S.Gp);
    S.zp(c) -= 2.0 * e;
    gradient(S.Gm);
    for (int r = 0; r < 2 * N; ++r) {  // symmetrised: half of column c to (r, c), half to (c, r)
      const double v = 0.25 * sigma * (S.Gp(r) - S.Gm(r)) / e;
      S.H(r, c) += v;
      S.H(c, r) += v;
    }
  }
}

void CollocationProblem::plasticImpulseHessian(const RefVecConst& q, double scale) {
  HessianWork& S = *hess_;
  Work& W = *work_;
  const int N = N_;
  // d2 I_c / dq2: central differences of the analytic gradient (structureInertia) on a scratch
  // posture, so the terminal quantities in W stay those at q.
  S.zp.head(N) = q;
  for (int c = 0; c < N; ++c) {
    const double e = fdStep(q(c));
    S.zp(c) = q(c) + e;
    computeJacobian(model_, W.fd_term, S.zp.head(N));
    structureInertia(model_, W.fd_term, W.gIp.data());
    S.zp(c) = q(c) - e;
    computeJacobian(model_, W.fd_term, S.zp.head(N));
    structureInertia(model_, W.fd_term, W.gIm.data());
    S.zp(c) = q(c);
    for (int i = 0; i < N; ++i) W.HI(i, c) = (W.gIp(i) - W.gIm(i)) / (2.0 * e);
  }
  // |P|^2 a^2 = |v|^2 - g z^2 (collocation.cpp, plasticImpulse): with y = (q, qd),
  //   d2 = 2 (dv^T dv + v . d2v) - 2 g dz dz^T - 2 z g d2z - 2 z (dz dg^T + dg dz^T) - z^2 d2g,
  //   d2g = g_I d2I + g_rho d2rho + g_II dI dI^T + g_Irho (dI drho^T + drho dI^T) + g_rhorho drho drho^T.
  // Second derivatives of p_A, v, z and rho from the prefix sums of terminalHessian(); qd enters
  // v linearly, rho and I_c not at all.
  const double a = W.imp_a, z = W.imp_z, g = W.imp_g, D = W.imp_D, rho = W.imp_rho, Ic = W.Ic;
  const double D4 = D * D * D * D;
  const double gI = W.imp_gI, grho = W.imp_grho;
  const double gII = -2.0 * a * a * (rho - 2.0 * a * Ic) / D4, gIr = 6.0 * a * a * Ic / D4,
               grr = (8.0 * a * Ic + 2.0 * rho) / D4;
  const SymmetricData& d = W.term;
  const Vec2& v = W.vrel;
  const double X = d.p_A.x(), Y = d.p_A.y();
  const double f = scale / (a * a);
  for (int i = 0; i < N; ++i) {
    const double dIi = W.grad_I(i), dri = W.drho_dq(i), dgi = gI * dIi + grho * dri;
    for (int k = 0; k <= i; ++k) {
      const double cc = model_.c(i) * model_.c(k);
      const double d2X = -cc * S.SXc(k), d2Y = -cc * S.SYs(k);
      const double d2vX = cc * S.TXs(k), d2vY = -cc * S.TYc(k);
      const double dIk = W.grad_I(k), drk = W.drho_dq(k), dgk = gI * dIk + grho * drk;
      // (q_i, q_k)
      {
        const double d2rho = 2.0 * (d.J_v.col(i).dot(d.J_v.col(k)) + X * d2X + Y * d2Y);
        const double d2z = d2X * v.y() + d.J_v(0, i) * W.dvdq(1, k) + d.J_v(0, k) * W.dvdq(1, i) + X * d2vY -
                           d2Y * v.x() - d.J_v(1, i) * W.dvdq(0, k) - d.J_v(1, k) * W.dvdq(0, i) - Y * d2vX;
        const double d2g = gI * W.HI(i, k) + grho * d2rho + gII * dIi * dIk + gIr * (dIi * drk + dri * dIk) +
                           grr * dri * drk;
        const double val = 2.0 * (W.dvdq.col(i).dot(W.dvdq.col(k)) + v.x() * d2vX + v.y() * d2vY) -
                           2.0 * g * W.dz_dq(i) * W.dz_dq(k) - 2.0 * z * g * d2z -
                           2.0 * z * (W.dz_dq(i) * dgk + dgi * W.dz_dq(k)) - z * z * d2g;
        S.H(i, k) += f * val;
        if (i != k) S.H(k, i) += f * val;
      }
      // (qd_a, q_b) for (a, b) = (i, k) and (k, i): d2v = d2p_ab, d2rho = d2I = 0.
      auto mixed = [&](int ia, int ib, double dgb) {
        const double d2z = d.J_v(0, ib) * d.J_v(1, ia) + X * d2Y - d.J_v(1, ib) * d.J_v(0, ia) - Y * d2X;
        const double val = 2.0 * (d.J_v.col(ia).dot(W.dvdq.col(ib)) + v.x() * d2X + v.y() * d2Y) -
                           2.0 * g * W.dz_dqd(ia) * W.dz_dq(ib) - 2.0 * z * g * d2z - 2.0 * z * W.dz_dqd(ia) * dgb;
        S.H(N + ia, ib) += f * val;
        S.H(ib, N + ia) += f * val;
      };
      mixed(i, k, dgk);
      if (i != k) mixed(k, i, dgi);
      // (qd_i, qd_k): v linear in qd, z linear in qd.
      const double vv = 2.0 * d.J_v.col(i).dot(d.J_v.col(k)) - 2.0 * g * W.dz_dqd(i) * W.dz_dqd(k);
      S.H(N + i, N + k) += f * vv;
      if (i != k) S.H(N + k, N + i) += f * vv;
    }
  }
}

template <class Sink>
void CollocationProblem::hessianPass(const double* x, double sigma, const double* lambda, Sink&& sink) {
  HessianWork& S = *hess_;
  Work& W = *work_;
  const int N = N_;
  const double T = x[0], dh = 1.0 / (K_ - 1), h = T * dh;
  const bool hs = options_.scheme == CollocationScheme::HermiteSimpson;
  auto emit = [&](int a, int b, double v) { a >= b ? sink(a, b, v) : sink(b, a, v); };

  // 1. Defects.
  double tt = 0.0;
  for (int k = 0; k < K_ - 1; ++k) {
    for (int j = 0; j < N; ++j) {
      const double lq = lambda[2 * N * k + j], lv = lambda[2 * N * k + N + j];
      emit(qdIndex(k, j), kTimeIndex, -0.5 * dh * lq);
      emit(qdIndex(k + 1, j), kTimeIndex, -0.5 * dh * lq);
      emit(uIndex(k, j), kTimeIndex, -0.5 * dh * lv - (hs ? T * dh * dh / 6.0 * lq : 0.0));
      emit(uIndex(k + 1, j), kTimeIndex, -0.5 * dh * lv + (hs ? T * dh * dh / 6.0 * lq : 0.0));
      if (hs) tt -= dh * dh / 6.0 * (x[uIndex(k, j)] - x[uIndex(k + 1, j)]) * lq;
    }
  }
  emit(kTimeIndex, kTimeIndex, tt);

  // A block: local Hessian S.H (m x m), local gradient S.G, terms; emits J^T H J + sum_i G_i d2z_i.
  auto emitBlock = [&](int m, bool with_time) {
    for (int i = 0; i < m; ++i) {
      for (int l = 0; l < m; ++l) {
        const double Hil = S.H(i, l);
        for (int a = 0; a < S.nterms[i]; ++a) {
          const HessianWork::Term& ta = S.terms[i][a];
          for (int b = 0; b < S.nterms[l]; ++b) {
            const HessianWork::Term& tb = S.terms[l][b];
            if (ta.g >= tb.g) sink(ta.g, tb.g, ta.a * tb.a * Hil);
          }
        }
      }
    }
    if (!with_time) return;
    for (int i = 0; i < m; ++i) {
      double ti = 0.0;
      for (int a = 0; a < S.nterms[i]; ++a) ti += S.terms[i][a].da * x[S.terms[i][a].g];
      S.t(i) = ti;
    }
    double tHt = 0.0;
    for (int i = 0; i < m; ++i) {
      double s = 0.0;
      for (int l = 0; l < m; ++l) s += S.H(i, l) * S.t(l);
      S.Ht(i) = s;
      tHt += S.t(i) * s;
    }
    for (int i = 0; i < m; ++i) {
      for (int a = 0; a < S.nterms[i]; ++a) {
        const HessianWork::Term& ta = S.terms[i][a];
        sink(ta.g, kTimeIndex, ta.a * S.Ht(i) + S.G(i) * ta.da);
      }
    }
    sink(kTimeIndex, kTimeIndex, tHt);
  };
  auto single = [&](int i, int g) {
    S.nterms[i] = 1;
    S.terms[i][0] = {g, 1.0, 0.0};
  };
  // Midpoint position map of interval k into local indices [0, N): q_c (file comment of collocation.hpp).
  const double ca = hs ? 0.5 : 1.0, cb = hs ? 0.5 : 0.0, cc = hs ? h / 8.0 : 3.0 * h / 8.0, cd = hs ? -h / 8.0 : h / 8.0;
  const double dcc = hs ? dh / 8.0 : 3.0 * dh / 8.0, dcd = hs ? -dh / 8.0 : dh / 8.0;
  auto midpointPositionTerms = [&](int k, int offset) {
    for (int j = 0; j < N; ++j) {
      S.nterms[offset + j] = 4;
      S.terms[offset + j] = {HessianWork::Term{qIndex(k, j), ca, 0.0}, HessianWork::Term{qIndex(k + 1, j), cb, 0.0},
                             HessianWork::Term{qdIndex(k, j), cc, dcc}, HessianWork::Term{qdIndex(k + 1, j), cd, dcd}};
    }
  };

  // 2. Terminal block.
  if (hasTerminalBlock()) {
    terminalHessian(x, sigma, lambda);
    for (int j = 0; j < N; ++j) {
      single(j, qIndex(K_ - 1, j));
      single(N + j, qdIndex(K_ - 1, j));
    }
    emitBlock(2 * N, false);
  }

  // 3. Clearance samples: FD of G(q) = sum_p lambda_p grad c_p(q) over the active pairs.
  const int P = numActivePairs();
  int r = row_clear_;
  auto clearanceGradient = [&](const RefVecConst& qs, VecX& out) {
    pairClearances(*S.active, *S.adata, qs, S.avalues, &S.agrad);
    out.head(N).noalias() = S.agrad.transpose() * S.lam;
  };
  for (int s = 0; s < (options_.clearance_curvature ? n_clear_samples_ : 0); ++s, r += P) {
    const bool node = s < K_ - 1;
    const int k = node ? s + 1 : s - (K_ - 1);
    for (int p = 0; p < P; ++p) S.lam(p) = lambda[r + p];
    if (node) {
      S.z.head(N) = MapVecConst(x + qIndex(k, 0), N);
    } else {
      midpoint(x, k, W.qc);
      S.z.head(N) = W.qc;
    }
    for (int c = 0; c < N; ++c) {
      const double e = fdStep(S.z(c));
      S.zp.head(N) = S.z.head(N);
      S.zp(c) += e;
      clearanceGradient(S.zp.head(N), S.Gp);
      S.zp(c) -= 2.0 * e;
      clearanceGradient(S.zp.head(N), S.Gm);
      for (int i = 0; i < N; ++i) S.H(i, c) = (S.Gp(i) - S.Gm(i)) / (2.0 * e);
    }
    for (int i = 0; i < N; ++i) {
      for (int c = 0; c < i; ++c) S.H(i, c) = S.H(c, i) = 0.5 * (S.H(i, c) + S.H(c, i));
    }
    if (node) {
      for (int j = 0; j < N; ++j) single(j, qIndex(k, j));
      emitBlock(N, false);
    } else {
      clearanceGradient(S.z.head(N), S.G);
      midpointPositionTerms(k, 0);
      emitBlock(N, true);
    }
  }

  // 4. Rates between the knots (collocation.hpp): qd_k + (T / (K - 1)) u_k / 2.
  if (row_rate_ >= 0) {
    int rr = row_rate_;
    for (int k = 0; k < K_ - 1; ++k) {
      for (int j = 0; j < N_; ++j, ++rr) emit(uIndex(k, j), kTimeIndex, 0.5 * dh * lambda[rr]);
    }
  }

  // 5. Torque samples: FD of G(z) = sum_i lambda_i grad tau_i(z) / tau_max over (q, qd).
  if (row_torque_ < 0) return;
  const double inv_tau = 1.0 / torqueBound();
  r = row_torque_;
  auto torqueGradient = [&](VecX& z, VecX& out) {
    symmetricTorqueDerivatives(*dynamics_, *W.tdata, z.head(N), z.segment(N, N), z.segment(2 * N, N), W.tau,
                               W.dtau_dq, W.dtau_dqd, W.dtau_du);
    const MapVecConst lam(lambda + r, N);
    out.head(N).noalias() = inv_tau * (W.dtau_dq.transpose() * lam);
    out.segment(N, N).noalias() = inv_tau * (W.dtau_dqd.transpose() * lam);
    out.segment(2 * N, N).noalias() = inv_tau * (W.dtau_du.transpose() * lam);
  };
  for (int s = 0; s < n_torque_samples_; ++s, r += N) {
    const bool node = s < K_;
    const int k = node ? s : s - K_;
    if (node) {
      S.z.head(N) = MapVecConst(x + qIndex(k, 0), N);
      S.z.segment(N, N) = MapVecConst(x + qdIndex(k, 0), N);
      S.z.segment(2 * N, N) = MapVecConst(x + uIndex(k, 0), N);
    } else {
      midpoint(x, k, W.qc);
      midpointRates(x, k, W.qdc, W.uc);
      S.z.head(N) = W.qc;
      S.z.segment(N, N) = W.qdc;
      S.z.segment(2 * N, N) = W.uc;
    }
    const int m = 3 * N;
    for (int c = 0; c < 2 * N; ++c) {
      const double e = fdStep(S.z(c));
      S.zp.head(m) = S.z.head(m);
      S.zp(c) += e;
      torqueGradient(S.zp, S.Gp);
      S.zp(c) -= 2.0 * e;
      torqueGradient(S.zp, S.Gm);
      for (int i = 0; i < m; ++i) S.H(i, c) = (S.Gp(i) - S.Gm(i)) / (2.0 * e);
    }
    for (int i = 0; i < 2 * N; ++i) {
      for (int c = 0; c < i; ++c) S.H(i, c) = S.H(c, i) = 0.5 * (S.H(i, c) + S.H(c, i));
    }
    for (int i = 2 * N; i < m; ++i) {
      for (int c = 0; c < 2 * N; ++c) S.H(c, i) = S.H(i, c);
      for (int c = 2 * N; c < m; ++c) S.H(i, c) = 0.0;  // tau is linear in u
    }
    if (node) {
      for (int j = 0; j < N; ++j) {
        single(j, qIndex(k, j));
        single(N + j, qdIndex(k, j));
        single(2 * N + j, uIndex(k, j));
      }
      emitBlock(m, false);
    } else {
      torqueGradient(S.z, S.G);
      midpointPositionTerms(k, 0);
      const double e = hs ? h / 8.0 : 0.0, de = hs ? dh / 8.0 : 0.0;
      for (int j = 0; j < N; ++j) {
        S.nterms[N + j] = 4;
        S.terms[N + j] = {HessianWork::Term{qdIndex(k, j), 0.5, 0.0}, HessianWork::Term{qdIndex(k + 1, j), 0.5, 0.0},
                          HessianWork::Term{uIndex(k, j), e, de}, HessianWork::Term{uIndex(k + 1, j), -e, -de}};
        S.nterms[2 * N + j] = 2;
        S.terms[2 * N + j][0] = {uIndex(k, j), 0.5, 0.0};
        S.terms[2 * N + j][1] = {uIndex(k + 1, j), 0.5, 0.0};
      }
      emitBlock(m, true);
    }
  }
}

void CollocationProblem::buildHessianStructure() {
  const int max_local = std::max(2 * N_, row_torque_ >= 0 ? 3 * N_ : N_);
  std::unique_ptr<CollisionModel> active;
  if (numActivePairs() > 0) active = std::make_unique<CollisionModel>(collision_->restrictedTo(active_pairs_));
  hess_ = std::make_unique<HessianWork>(N_, max_local, active.get());
  // Pattern pass at the initial guess with unit multipliers; the structure does not depend on values.
  std::vector<std::pair<int, int>> emitted;
  const std::vector<double> ones(static_cast<std::size_t>(n_con_), 1.0);
  hessianPass(x0_.data(), 1.0, ones.data(), [&](int r, int c, double) { emitted.emplace_back(r, c); });
  std::vector<std::pair<int, int>> unique = emitted;
  std::sort(unique.begin(), unique.end());
  unique.erase(std::unique(unique.begin(), unique.end()), unique.end());
  HessianWork& S = *hess_;
  S.rows.reserve(unique.size());
  S.cols.reserve(unique.size());
  for (const auto& [r, c] : unique) {
    S.rows.push_back(r);
    S.cols.push_back(c);
  }
  S.slot.reserve(emitted.size());
  for (const auto& e : emitted) {
    S.slot.push_back(static_cast<int>(std::lower_bound(unique.begin(), unique.end(), e) - unique.begin()));
  }
}

const std::vector<int>& CollocationProblem::hessianRows() {
  if (!hess_) buildHessianStructure();
  return hess_->rows;
}

const std::vector<int>& CollocationProblem::hessianCols() {
  if (!hess_) buildHessianStructure();
  return hess_->cols;
}

void CollocationProblem::hessianValues(const double* x, double sigma, const double* lambda, double* values) {
  if (!hess_) buildHessianStructure();
  const HessianWork& S = *hess_;
  std::fill(values, values + S.rows.size(), 0.0);
  std::size_t i = 0;
  const int* slot = S.slot.data();
  hessianPass(x, sigma, lambda, [&](int, int, double v) { values[slot[i++]] += v; });
}

}  // namespace symdock
