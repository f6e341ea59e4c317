// symdock — inverse dynamics of SYMMETRIC motion: the joint torques that make the exactly symmetric
// chain of a SymmetricModel follow q(t), and their exact first derivatives. docs/physics.md §7 applied to the
// symmetric motion of §2; used by the planner's torque limits (docs/physics.md §9).
//
// Reduction. Under symmetric motion of the symmetric chain the reference frame does not rotate
// (docs/physics.md §2), so the absolute link angles are an AFFINE function of the symmetric joint vector q:
//   psi_i = phi_i + pi (i = 1..N: phi_i is the outward direction P_i -> P_{i-1}, link i runs
//   P_{i-1} -> P_i),  psi_k = psi_1 - sum_{j<k} theta_j,  theta = E q (fullJoints()), phi_1 = c^T q,
// i.e. psi = pi 1 + S_q q with the constant n x N matrix S_q = 1 c^T - S E (S_kj = 1 for j < k).
// Hence psidot = S_q qdot, psiddot = S_q qddot, and Lagrange's equations of the true free-floating
// chain (docs/physics.md §7, CoM fixed) give the generalised forces that realise the motion,
//   Q_k = sum_m H_km psiddot_m + sum_m W_km sin(psi_k - psi_m) psidot_m^2,
//   H_km = W_km cos(psi_k - psi_m) + delta_km I_k.
// With Q_k = tau_k - tau_{k-1} (tau_0 = tau_n = 0; dynamics/multibody.hpp generalizedForces()), the
// joint torques are the prefix sums tau_j = sum_{i<=j} Q_i. sum_k Q_k = dL/dt = 0 for symmetric
// motion (zero angular momentum throughout), so tau_n = 0 holds identically: no torque is needed
// anywhere but at the joints, as it must be for a free-floating body. By the mirror symmetry the
// torques of mirrored joints are equal, tau_{n-j} = tau_j, so tau_1..tau_N (the "symmetric torques",
// joint N is the middle joint of an even chain) are all the distinct values.
//
// Derivatives (exact, dense N x N blocks; the planner's collocation rows use them):
//   dQ_k/dpsiddot_m = H_km,  dQ_k/dpsidot_m = 2 W_km sin(psi_k - psi_m) psidot_m,
//   dQ_k/dpsi_m = W_km [sin(psi_k - psi_m) psiddot_m - cos(psi_k - psi_m) psidot_m^2]  (m != k),
//   dQ_k/dpsi_k = -sum_{m != k} dQ_k/dpsi_m  (Q depends on angle differences only),
// and dtau/dq = P (dQ/dpsi) S_q with P the N x n prefix-sum matrix (likewise for qdot, qddot).
// Cost O(n^2) for tau, O(n^2 N) with derivatives; no allocation once the Data exists.
#pragma once

#include "dynamics/multibody.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/types.hpp"

namespace symdock {

/// Constant model: the exactly symmetric chain of a SymmetricModel and the affine map q -> psi.
struct SymmetricDynamics {
  explicit SymmetricDynamics(const SymmetricModel& model);

  SymmetricModel model;
  FloatingChain chain;  ///< of model.symmetricChain()
  MatX S_q;             ///< n x N: psi = pi 1 + S_q q
  int n = 0;            ///< links
  int N = 0;            ///< symmetric joints
};

/// Preallocated workspace: one per thread.
struct SymmetricDynamicsData {
  explicit SymmetricDynamicsData(const SymmetricDynamics& dyn);

  VecX psi, psid, psidd;   ///< absolute angles, rates, accelerations (size n)
  VecX cos_psi, sin_psi;
  MatX C, S;               ///< cos / sin (psi_k - psi_m) (n x n)
  MatX H;                  ///< mass matrix (n x n) [kg m^2]
  VecX Q;                  ///< generalised forces (size n) [N m]
  VecX tau_full;           ///< all joint torques tau_1..tau_{n-1} (symmetricTorques fills it) [N m]
  MatX dQ_dpsi, dQ_dpsid;  ///< n x n
  MatX prefix;             ///< N x n scratch: P X
};

/// psi, psidot, psiddot of the symmetric motion (q, qdot, qddot) into data (no dynamics).
void symmetricAngles(const SymmetricDynamics& dyn, SymmetricDynamicsData& data, const RefVecConst& q,
                     const RefVecConst& qdot, const RefVecConst& qddot);

/// The symmetric torques tau_1..tau_N (size N) that realise (q, qdot, qddot) on the true dynamics of
/// the symmetric chain; data.tau_full receives all n - 1 joint torques and data.Q the generalised
/// forces. O(n^2). Returns tau_n = sum_k Q_k, the residual torque on nothing (0 to round-off: a check).
double symmetricTorques(const SymmetricDynamics& dyn, SymmetricDynamicsData& data, const RefVecConst& q,
                        const RefVecConst& qdot, const RefVecConst& qddot, RefVec tau);

/// symmetricTorques() plus the exact Jacobians dtau/dq, dtau/dqdot, dtau/dqddot (each N x N).
void symmetricTorqueDerivatives(const SymmetricDynamics& dyn, SymmetricDynamicsData& data, const RefVecConst& q,
                                const RefVecConst& qdot, const RefVecConst& qddot, RefVec tau, RefMat dtau_dq,
                                RefMat dtau_dqdot, RefMat dtau_dqddot);

}  // namespace symdock
