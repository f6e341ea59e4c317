#include "dynamics/multibody.hpp"

#include <bit>
#include <cmath>
#include <cstdint>

namespace symdock {

FloatingChain::FloatingChain(const ChainModel& chain_in) : chain(chain_in) {
  const ChainCoefficients coeff(chain);  // validates
  n = chain.numLinks();
  l = coeff.l;
  m = coeff.m;
  I = coeff.I;
  a = coeff.a;
  b = coeff.b;
  A = coeff.A;
  total_mass = coeff.total_mass;
  // W = diag(l) A^T diag(m) A diag(l)   (docs/physics.md §7)
  W = l.asDiagonal() * (A.transpose() * m.asDiagonal() * A) * l.asDiagonal();
  inertia_scale = W.trace() + I.sum();
}

namespace {

/// The same bits (memcmp's equality, without the call).
bool sameBits(const double* a, const double* b, Eigen::Index n) {
  for (Eigen::Index k = 0; k < n; ++k) {
    if (std::bit_cast<std::uint64_t>(a[k]) != std::bit_cast<std::uint64_t>(b[k])) return false;
  }
  return true;
}

/// cos_psi and sin_psi of `psi`, unless they already are (FloatingData::trig_psi): the same bits.
inline void updateTrig(FloatingData& data, const RefVecConst& psi) {
  const Eigen::Index n = psi.size();
  const double* x = psi.data();
  double* cached = data.trig_psi.data();
  if (data.trig_valid && sameBits(cached, x, n)) return;
  double *c = data.cos_psi.data(), *s = data.sin_psi.data();
  for (Eigen::Index k = 0; k < n; ++k) {
    ::sincos(x[k], &s[k], &c[k]);
    cached[k] = x[k];  // preallocated (size n): no allocation
  }
  data.trig_valid = true;
}

}  // namespace

FloatingData::FloatingData(const FloatingChain& model)
    : cos_psi(VecX::Zero(model.n)),
      sin_psi(VecX::Zero(model.n)),
      trig_psi(VecX::Zero(model.n)),
      points(Points2::Zero(2, model.n + 1)),
      centres(Points2::Zero(2, model.n)),
      point_vel(Points2::Zero(2, model.n + 1)),
      centre_vel(Points2::Zero(2, model.n)),
      H(MatX::Zero(model.n, model.n)),
      h(VecX::Zero(model.n)),
      c(VecX::Zero(model.n)),
      Q(VecX::Zero(model.n)),
      tmp_n(VecX::Zero(model.n)),
      tmp_j(VecX::Zero(model.n - 1)),
      G(MatX::Zero(model.n, model.n - 1)),
      S(MatX::Zero(model.n, model.n - 1)),
      D(Points2::Zero(2, model.n)),
      llt(model.n) {}

void computePositions(const FloatingChain& model, FloatingData& data, const RefVecConst& psi) {
  const int n = model.n;
  checkSize("computePositions: psi", psi.size(), n);
  updateTrig(data, psi);
  // Plain loops over the column-major 2 x (n+1) and 2 x n arrays (the rhs of every flight runs
  // this): each coordinate the same expression, in the same order, as the vector form.
  const double *l = model.l.data(), *b = model.b.data(), *a = model.a.data();
  const double *c = data.cos_psi.data(), *s = data.sin_psi.data();
  double *P = data.points.data(), *R = data.centres.data();
  double x0 = 0.0, y0 = 0.0;
  for (int k = 0; k < n; ++k) {  // P_0 = -sum_k b_k l_k e_k   (docs/physics.md §7)
    const double bl = b[k] * l[k];
    x0 -= bl * c[k];
    y0 -= bl * s[k];
  }
  P[0] = x0;
  P[1] = y0;
  for (int k = 0; k < n; ++k) {
    P[2 * k + 2] = P[2 * k] + l[k] * c[k];
    P[2 * k + 3] = P[2 * k + 1] + l[k] * s[k];
    R[2 * k] = (1.0 - a[k]) * P[2 * k] + a[k] * P[2 * k + 2];
    R[2 * k + 1] = (1.0 - a[k]) * P[2 * k + 1] + a[k] * P[2 * k + 3];
  }
  data.p_A = Vec2(x0, y0);
}

void computeVelocities(const FloatingChain& model, FloatingData& data, const RefVecConst& psi,
                       const RefVecConst& psidot) {
  const int n = model.n;
  checkSize("computeVelocities: psidot", psidot.size(), n);
  computePositions(model, data, psi);
  // dP_0/dt = -sum_k b_k l_k e_k^perp psidot_k, then link by link (d e_k/dt = e_k^perp psidot_k).
  Vec2 v0 = Vec2::Zero();
  for (int k = 0; k < n; ++k) {
    v0 -= model.b(k) * model.l(k) * psidot(k) * Vec2(-data.sin_psi(k), data.cos_psi(k));
  }
  data.point_vel.col(0) = v0;
  for (int k = 0; k < n; ++k) {
    data.point_vel.col(k + 1) =
        data.point_vel.col(k) + model.l(k) * psidot(k) * Vec2(-data.sin_psi(k), data.cos_psi(k));
    data.centre_vel.col(k) = (1.0 - model.a(k)) * data.point_vel.col(k) + model.a(k) * data.point_vel.col(k + 1);
  }
  data.v_A = v0;
}

Vec2 linearMomentum(const FloatingChain& model, const FloatingData& data) {
  Vec2 p = Vec2::Zero();
  for (int i = 0; i < model.n; ++i) p += model.m(i) * data.centre_vel.col(i);
  return p;
}

double angularMomentumFromLinks(const FloatingChain& model, const FloatingData& data, const RefVecConst& psidot) {
  checkSize("angularMomentumFromLinks: psidot", psidot.size(), model.n);
  double L = 0.0;
  for (int i = 0; i < model.n; ++i) {
    const Vec2 r = data.centres.col(i), v = data.centre_vel.col(i);
    L += model.m(i) * (r.x() * v.y() - r.y() * v.x()) + model.I(i) * psidot(i);
  }
  return L;
}

double kineticEnergyFromLinks(const FloatingChain& model, const FloatingData& data, const RefVecConst& psidot) {
  checkSize("kineticEnergyFromLinks: psidot", psidot.size(), model.n);
  double T = 0.0;
  for (int i = 0; i < model.n; ++i) {
    T += 0.5 * model.m(i) * data.centre_vel.col(i).squaredNorm() + 0.5 * model.I(i) * psidot(i) * psidot(i);
  }
  return T;
}

void computeMassMatrix(const FloatingChain& model, FloatingData& data, const RefVecConst& psi) {
  const int n = model.n;
  checkSize("computeMassMatrix: psi", psi.size(), n);
  updateTrig(data, psi);
  // H_km = W_km cos(psi_k - psi_m) + delta_km I_k, cos(psi_k - psi_m) = e_k . e_m   (docs/physics.md §7)
  for (int m = 0; m < n; ++m) {
    data.H(m, m) = model.W(m, m) + model.I(m);
    for (int k = m + 1; k < n; ++k) {
      const double ckm = data.cos_psi(k) * data.cos_psi(m) + data.sin_psi(k) * data.sin_psi(m);
      data.H(k, m) = data.H(m, k) = model.W(k, m) * ckm;
    }
  }
}

void computeMomentumRow(const FloatingChain& model, FloatingData& data, const RefVecConst& psi) {
  computePositions(model, data, psi);
  // (1^T H)_m = sum_i m_i r_i x (dr_i/dpsi_m) + I_m with dr_i/dpsi_m = A_im l_m e_m^perp and
  // r x (s e^perp) = s r . e; A_im = B_im - b_m and sum_i m_i r_i = 0 leave
  //   h_m = l_m e_m . (sum_{i>m} m_i r_i + a_m m_m r_m) + I_m.
  const double *l = model.l.data(), *a = model.a.data(), *mass = model.m.data(), *I = model.I.data();
  const double *c = data.cos_psi.data(), *sn = data.sin_psi.data(), *R = data.centres.data();
  double* h = data.h.data();
  double tx = 0.0, ty = 0.0;  // tail = sum_{i>m} m_i r_i
  for (int m = model.n - 1; m >= 0; --m) {
    const double am = a[m] * mass[m];
    const double sx = tx + am * R[2 * m], sy = ty + am * R[2 * m + 1];
    h[m] = l[m] * (c[m] * sx + sn[m] * sy) + I[m];
    tx += mass[m] * R[2 * m];
    ty += mass[m] * R[2 * m + 1];
  }
}

double kineticEnergy(const FloatingChain& model, FloatingData& data, const RefVecConst& psi, const RefVecConst& psidot) {
  checkSize("kineticEnergy: psidot", psidot.size(), model.n);
  computeMassMatrix(model, data, psi);
  data.tmp_n.noalias() = data.H * psidot;
  return 0.5 * psidot.dot(data.tmp_n);
}

double angularMomentum(const FloatingChain& model, FloatingData& data, const RefVecConst& psi, const RefVecConst& psidot) {
  checkSize("angularMomentum: psidot", psidot.size(), model.n);
  computeMomentumRow(model, data, psi);
  return data.h.dot(psidot);
}

void attitudeRates(const FloatingChain& model, FloatingData& data, const RefVecConst& psi,
                   const RefVecConst& thetadot, RefVec psidot, double L) {
  const int n = model.n;
  checkSize("attitudeRates: thetadot", thetadot.size(), n - 1);
  checkSize("attitudeRates: psidot", psidot.size(), n);
  computeMomentumRow(model, data, psi);
  // psi_k = psi_1 - sum_{j<k} theta_j  =>  psidot = 1 w - S thetadot; h^T psidot = L fixes w.
  const double *td = thetadot.data(), *h = data.h.data();
  double *tmp = data.tmp_n.data(), *out = psidot.data();
  double s = 0.0, hs = 0.0, h1 = 0.0;
  for (int k = 0; k < n; ++k) {
    if (k > 0) s += td[k - 1];
    tmp[k] = s;
    hs += h[k] * s;
    h1 += h[k];
  }
  const double w = (L + hs) / h1;  // h1 = 1^T H 1 > 0: the inertia about the CoM
  for (int k = 0; k < n; ++k) out[k] = w - tmp[k];
}

void attitudeMatrixTextbook(const FloatingChain& model, FloatingData& data, const RefVecConst& psi) {
  const int n = model.n;
  computeMassMatrix(model, data, psi);
  data.S.setZero();
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < k && j < n - 1; ++j) data.S(k, j) = 1.0;
  data.h.noalias() = data.H.rowwise().sum();  // h = H 1
  const double h1 = data.h.sum();
  data.tmp_j.noalias() = data.S.transpose() * data.h;  // (h^T S)^T
  data.G.rowwise() = data.tmp_j.transpose() / h1;      // 1 h^T S / (h^T 1)
  data.G -= data.S;
}

void generalizedJacobian(const FloatingChain& model, FloatingData& data, const RefVecConst& psi, PlanarJacobian& J) {
  const int n = model.n;
  computeMomentumRow(model, data, psi);
  J.resize(2, n - 1);
  // D_k = -b_k l_k e_k^perp; J* = D G = (D 1)(h^T S)/(h^T 1) - D S with suffix sums over k > j.
  Vec2 d_sum = Vec2::Zero();
  double h1 = 0.0;
  for (int k = 0; k < n; ++k) {
    d_sum += -model.b(k) * model.l(k) * Vec2(-data.sin_psi(k), data.cos_psi(k));
    h1 += data.h(k);
  }
  Vec2 d_tail = Vec2::Zero();
  double h_tail = 0.0;
  for (int j = n - 2; j >= 0; --j) {  // column j (0-based) collects k = j+1..n-1
    const int k = j + 1;
    d_tail += -model.b(k) * model.l(k) * Vec2(-data.sin_psi(k), data.cos_psi(k));
    h_tail += data.h(k);
    J.col(j) = d_sum * (h_tail / h1) - d_tail;
  }
}

void generalizedJacobianTextbook(const FloatingChain& model, FloatingData& data, const RefVecConst& psi,
                                 PlanarJacobian& J) {
  attitudeMatrixTextbook(model, data, psi);
  for (int k = 0; k < model.n; ++k) {
    data.D.col(k) = -model.b(k) * model.l(k) * Vec2(-data.sin_psi(k), data.cos_psi(k));
  }
  J.resize(2, model.n - 1);
  J.noalias() = data.D * data.G;
}

MatX symmetricSelection(int n_links) {
  const int N = halfCount(n_links);
  MatX E = MatX::Zero(n_links - 1, N);
  for (int j = 1; j <= N; ++j) {  // theta_j = q_j, theta_{n-j} = q_j (the same entry when n = 2j)
    E(j - 1, j - 1) = 1.0;
    E(n_links - j - 1, j - 1) = 1.0;
  }
  return E;
}

void symmetricGeneralizedJacobian(const FloatingChain& model, FloatingData& data, const RefVecConst& psi,
                                  PlanarJacobian& J_sym) {
  const int n = model.n, N = halfCount(n);
  // J* E without allocating: column j of J*_sym is J*_j + J*_{n-j} (once when they coincide).
  // Compute J* column by column with the suffix sums of generalizedJacobian().
  computeMomentumRow(model, data, psi);
  Vec2 d_sum = Vec2::Zero();
  double h1 = 0.0;
  for (int k = 0; k < n; ++k) {
    d_sum += -model.b(k) * model.l(k) * Vec2(-data.sin_psi(k), data.cos_psi(k));
    h1 += data.h(k);
  }
  J_sym.resize(2, N);
  J_sym.setZero();
  Vec2 d_tail = Vec2::Zero();
  double h_tail = 0.0;
  for (int j = n - 2; j >= 0; --j) {
    const int k = j + 1;
    d_tail += -model.b(k) * model.l(k) * Vec2(-data.sin_psi(k), data.cos_psi(k));
    h_tail += data.h(k);
    const Vec2 col = d_sum * (h_tail / h1) - d_tail;
    // joint j+1 (1-based) belongs to q_{j+1} if j+1 <= N, else to q_{n-(j+1)}.
    const int q_index = (j + 1 <= N) ? j : n - (j + 1) - 1;
    J_sym.col(q_index) += col;
  }
}

void computeBiasForces(const FloatingChain& model, FloatingData& data, const RefVecConst& psi, const RefVecConst& psidot) {
  const int n = model.n;
  checkSize("computeBiasForces: psi", psi.size(), n);
  checkSize("computeBiasForces: psidot", psidot.size(), n);
  updateTrig(data, psi);
  // c_k = sum_m W_km sin(psi_k - psi_m) psidot_m^2, sin(psi_k - psi_m) = s_k c_m - c_k s_m.
  for (int k = 0; k < n; ++k) {
    double ck = 0.0;
    for (int m = 0; m < n; ++m) {
      if (m == k) continue;
      const double skm = data.sin_psi(k) * data.cos_psi(m) - data.cos_psi(k) * data.sin_psi(m);
      ck += model.W(k, m) * skm * psidot(m) * psidot(m);
    }
    data.c(k) = ck;
  }
}

void generalizedForces(const RefVecConst& tau, RefVec Q) {
  checkSize("generalizedForces: Q", Q.size(), tau.size() + 1);
  const Eigen::Index n = Q.size();
  // power = sum_j tau_j (psidot_j - psidot_{j+1}) = sum_k psidot_k (tau_k - tau_{k-1})
  for (Eigen::Index k = 0; k < n; ++k) {
    Q(k) = (k < n - 1 ? tau(k) : 0.0) - (k > 0 ? tau(k - 1) : 0.0);
  }
}

void forwardDynamics(const FloatingChain& model, FloatingData& data, const RefVecConst& psi, const RefVecConst& psidot,
                     const RefVecConst& tau, RefVec psiddot) {
  const int n = model.n;
  checkSize("forwardDynamics: tau", tau.size(), n - 1);
  checkSize("forwardDynamics: psiddot", psiddot.size(), n);
  computeMassMatrix(model, data, psi);
  computeBiasForces(model, data, psi, psidot);
  generalizedForces(tau, data.Q);
  data.llt.compute(data.H);
  psiddot = data.Q - data.c;
  data.llt.solveInPlace(psiddot);
}

}  // namespace symdock
