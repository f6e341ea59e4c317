#include "dynamics/symmetric_dynamics.hpp"

#include <numbers>

namespace symdock {

SymmetricDynamics::SymmetricDynamics(const SymmetricModel& m)
    : model(m), chain(m.symmetricChain()), n(m.n_links), N(m.N) {
  // S_q = 1 c^T - S E: psi_k = psi_1 - sum_{j<k} theta_j with psi_1 = pi + phi_1 = pi + c^T q.
  const MatX E = symmetricSelection(n);
  S_q = MatX::Zero(n, N);
  RowVecX prefix = RowVecX::Zero(N);  // sum_{j<k} row_j(E)
  for (int k = 0; k < n; ++k) {
    S_q.row(k) = model.c.transpose() - prefix;
    if (k < n - 1) prefix += E.row(k);
  }
}

SymmetricDynamicsData::SymmetricDynamicsData(const SymmetricDynamics& dyn)
    : psi(VecX::Zero(dyn.n)), psid(VecX::Zero(dyn.n)), psidd(VecX::Zero(dyn.n)), cos_psi(VecX::Zero(dyn.n)),
      sin_psi(VecX::Zero(dyn.n)), C(MatX::Zero(dyn.n, dyn.n)), S(MatX::Zero(dyn.n, dyn.n)),
      H(MatX::Zero(dyn.n, dyn.n)), Q(VecX::Zero(dyn.n)), tau_full(VecX::Zero(dyn.n - 1)),
      dQ_dpsi(MatX::Zero(dyn.n, dyn.n)), dQ_dpsid(MatX::Zero(dyn.n, dyn.n)), prefix(MatX::Zero(dyn.N, dyn.n)) {}

void symmetricAngles(const SymmetricDynamics& dyn, SymmetricDynamicsData& data, const RefVecConst& q,
                     const RefVecConst& qdot, const RefVecConst& qddot) {
  checkSize("symmetricAngles: q", q.size(), dyn.N);
  checkSize("symmetricAngles: qdot", qdot.size(), dyn.N);
  checkSize("symmetricAngles: qddot", qddot.size(), dyn.N);
  data.psi.noalias() = dyn.S_q * q;
  data.psi.array() += std::numbers::pi;
  data.psid.noalias() = dyn.S_q * qdot;
  data.psidd.noalias() = dyn.S_q * qddot;
}

namespace {

// Q = H psiddot + c (docs/physics.md §7) with C, S, H left in data; returns sum_k Q_k.
double generalisedForces(const SymmetricDynamics& dyn, SymmetricDynamicsData& d) {
  const int n = dyn.n;
  const MatX& W = dyn.chain.W;
  d.cos_psi = d.psi.array().cos();
  d.sin_psi = d.psi.array().sin();
  double total = 0.0;
  for (int k = 0; k < n; ++k) {
    double Qk = 0.0;
    for (int m = 0; m < n; ++m) {
      const double c = d.cos_psi(k) * d.cos_psi(m) + d.sin_psi(k) * d.sin_psi(m);  // cos(psi_k - psi_m)
      const double s = d.sin_psi(k) * d.cos_psi(m) - d.cos_psi(k) * d.sin_psi(m);  // sin(psi_k - psi_m)
      d.C(k, m) = c;
      d.S(k, m) = s;
      d.H(k, m) = W(k, m) * c + (k == m ? dyn.chain.I(k) : 0.0);
      Qk += d.H(k, m) * d.psidd(m) + W(k, m) * s * d.psid(m) * d.psid(m);
    }
    d.Q(k) = Qk;
    total += Qk;
  }
  double acc = 0.0;  // tau_j = sum_{i<=j} Q_i
  for (int j = 0; j < n - 1; ++j) {
    acc += d.Q(j);
    d.tau_full(j) = acc;
  }
  return total;
}

// out = P X S_q with P the N x n prefix-sum matrix (rows 0..N-1 of the cumulative sums of X).
void prefixProduct(const SymmetricDynamics& dyn, SymmetricDynamicsData& d, const MatX& X, RefMat out) {
  d.prefix.row(0) = X.row(0);
  for (int j = 1; j < dyn.N; ++j) d.prefix.row(j) = d.prefix.row(j - 1) + X.row(j);
  out.noalias() = d.prefix * dyn.S_q;
}

}  // namespace

double symmetricTorques(const SymmetricDynamics& dyn, SymmetricDynamicsData& data, const RefVecConst& q,
                        const RefVecConst& qdot, const RefVecConst& qddot, RefVec tau) {
  checkSize("symmetricTorques: tau", tau.size(), dyn.N);
  symmetricAngles(dyn, data, q, qdot, qddot);
  const double residual = generalisedForces(dyn, data);
  tau = data.tau_full.head(dyn.N);
  return residual;
}

void symmetricTorqueDerivatives(const SymmetricDynamics& dyn, SymmetricDynamicsData& data, const RefVecConst& q,
                                const RefVecConst& qdot, const RefVecConst& qddot, RefVec tau, RefMat dtau_dq,
                                RefMat dtau_dqdot, RefMat dtau_dqddot) {
  const int n = dyn.n, N = dyn.N;
  checkSize("symmetricTorqueDerivatives: dtau_dq rows", dtau_dq.rows(), N);
  checkSize("symmetricTorqueDerivatives: dtau_dq cols", dtau_dq.cols(), N);
  checkSize("symmetricTorqueDerivatives: dtau_dqdot rows", dtau_dqdot.rows(), N);
  checkSize("symmetricTorqueDerivatives: dtau_dqdot cols", dtau_dqdot.cols(), N);
  checkSize("symmetricTorqueDerivatives: dtau_dqddot rows", dtau_dqddot.rows(), N);
  checkSize("symmetricTorqueDerivatives: dtau_dqddot cols", dtau_dqddot.cols(), N);
  symmetricTorques(dyn, data, q, qdot, qddot, tau);
  const MatX& W = dyn.chain.W;
  for (int k = 0; k < n; ++k) {
    double diag = 0.0;
    for (int m = 0; m < n; ++m) {
      data.dQ_dpsid(k, m) = 2.0 * W(k, m) * data.S(k, m) * data.psid(m);
      if (m == k) continue;
      const double v = W(k, m) * (data.S(k, m) * data.psidd(m) - data.C(k, m) * data.psid(m) * data.psid(m));
      data.dQ_dpsi(k, m) = v;
      diag -= v;
    }
    data.dQ_dpsi(k, k) = diag;
  }
  prefixProduct(dyn, data, data.dQ_dpsi, dtau_dq);
  prefixProduct(dyn, data, data.dQ_dpsid, dtau_dqdot);
  prefixProduct(dyn, data, data.H, dtau_dqddot);
}

}  // namespace symdock
