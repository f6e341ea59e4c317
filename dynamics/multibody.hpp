// symdock — true free-floating planar multibody dynamics of the (asymmetric) chain.  docs/physics.md §7.
//
// Configuration: the n absolute angles psi (psi(k-1) = psi_k, docs/physics.md §1), the system CoM fixed at the
// inertial origin (no external forces, zero linear momentum). Joint angles theta_j = psi_j - psi_{j+1}.
// Every point is a linear combination of l_k e_k, e_k = (cos psi_k, sin psi_k) (ChainCoefficients):
//   P_0 = -sum_k b_k l_k e_k,  P_j = P_0 + sum_{k<=j} l_k e_k,  r_i = sum_k A_ik l_k e_k.
// Kinetic energy T = 1/2 psidot^T H psidot with
//   H_km = W_km cos(psi_k - psi_m) + delta_km I_k,  W = diag(l) A^T diag(m) A diag(l),
// angular momentum about the CoM L = 1^T H psidot.
//
// Model (FloatingChain) is constant, FloatingData is the preallocated workspace; the algorithms are
// free functions that do not allocate once their outputs have the right size (symmetricSelection()
// returns a new matrix). The *Textbook versions are O(n^2) references for tests and benchmarks.
// Units: m, kg, kg m^2, rad, s; frames: inertial (origin at the CoM) unless stated.
#pragma once

#include "kinematics/chain.hpp"
#include "kinematics/types.hpp"

#include <Eigen/Cholesky>

namespace symdock {

/// Constant model of the free-floating chain (docs/physics.md §7).
struct FloatingChain {
  explicit FloatingChain(const ChainModel& chain);

  ChainModel chain;  ///< the chain it was built from (validated)
  int n = 0;         ///< number of links
  VecX l, m, I, a;   ///< link lengths, masses, centroidal inertias, CoM ratios from the A-side end
  VecX b;            ///< P_0 = -sum_k b_k l_k e_k
  MatX A;            ///< r_i = sum_k A_ik l_k e_k
  MatX W;            ///< W = diag(l) A^T diag(m) A diag(l)  [kg m^2]
  double total_mass = 0.0;
  /// trace(H) = sum_k (W_kk + I_k), independent of the posture; an upper bound of the largest
  /// eigenvalue of H (H is positive definite), used as the inertia scale of the default servo gains.
  double inertia_scale = 0.0;  ///< [kg m^2]

  int numJoints() const { return n - 1; }
};

/// Preallocated workspace of the multibody algorithms: one per thread / integrator.
struct FloatingData {
  explicit FloatingData(const FloatingChain& model);

  VecX cos_psi, sin_psi;  ///< e_k = (cos psi_k, sin psi_k)
  /// The psi that cos_psi and sin_psi are of (when trig_valid): the positions, mass matrix and bias
  /// forces of one state share them (computed once per posture, without allocating).
  VecX trig_psi;
  bool trig_valid = false;
  Points2 points;         ///< P_0..P_n (2 x (n+1))            [m]
  Points2 centres;        ///< link CoMs r_1..r_n (2 x n)        [m]
  Points2 point_vel;      ///< dP_j/dt (2 x (n+1))               [m/s]
  Points2 centre_vel;     ///< dr_i/dt (2 x n)                   [m/s]
  Vec2 p_A = Vec2::Zero();  ///< end A position P_0             [m]
  Vec2 v_A = Vec2::Zero();  ///< end A velocity                 [m/s]

  MatX H;        ///< mass matrix (n x n)                 [kg m^2]
  VecX h;        ///< momentum row 1^T H (= H 1)          [kg m^2]
  VecX c;        ///< velocity-product (Coriolis/centrifugal) terms  [N m]
  VecX Q;        ///< generalised forces conjugate to psi  [N m]
  VecX tmp_n;    ///< scratch, size n
  VecX tmp_j;    ///< scratch, size n-1
  MatX G;        ///< textbook attitude map (n x (n-1)), psidot = G thetadot
  MatX S;        ///< textbook S (n x (n-1)), S_kj = 1 for j < k (1-based)
  Points2 D;     ///< textbook [-b_k l_k e_k^perp]_k (2 x n)
  Eigen::LLT<MatX> llt;  ///< preallocated Cholesky factorisation of H
};

// ---------------------------------------------------------------------------------------------
// Kinematics (O(n))

/// e_k, joint positions P_0..P_n, link CoMs r_i and p_A for psi (size n).
void computePositions(const FloatingChain& model, FloatingData& data, const RefVecConst& psi);
/// computePositions plus point and CoM velocities and v_A for (psi, psidot).
void computeVelocities(const FloatingChain& model, FloatingData& data, const RefVecConst& psi,
                       const RefVecConst& psidot);

/// Linear momentum p = sum_i m_i dr_i/dt from the link CoM velocities (computeVelocities first).
/// Zero to round-off by construction of the CoM-fixed coordinates: a consistency check. [kg m/s]
Vec2 linearMomentum(const FloatingChain& model, const FloatingData& data);
/// Angular momentum about the CoM from the link states, sum_i m_i r_i x dr_i/dt + I_i psidot_i,
/// independent of H (computeVelocities first). [kg m^2/s]
double angularMomentumFromLinks(const FloatingChain& model, const FloatingData& data, const RefVecConst& psidot);
/// Kinetic energy from the link states, sum_i 1/2 m_i |dr_i/dt|^2 + 1/2 I_i psidot_i^2
/// (computeVelocities first). [J]
double kineticEnergyFromLinks(const FloatingChain& model, const FloatingData& data, const RefVecConst& psidot);

// ---------------------------------------------------------------------------------------------
// Mass matrix and momentum

/// H(psi) into data.H, O(n^2).   docs/physics.md §7.
void computeMassMatrix(const FloatingChain& model, FloatingData& data, const RefVecConst& psi);
/// The momentum row h = 1^T H into data.h in O(n) without forming H:
///   h_m = l_m e_m . (sum_{i>m} m_i r_i + a_m m_m r_m) + I_m   (uses sum_i m_i r_i = 0).
/// Also leaves computePositions() results in data.
void computeMomentumRow(const FloatingChain& model, FloatingData& data, const RefVecConst& psi);
/// T = 1/2 psidot^T H psidot (forms H). [J]
double kineticEnergy(const FloatingChain& model, FloatingData& data, const RefVecConst& psi, const RefVecConst& psidot);
/// L = 1^T H psidot about the CoM, O(n). [kg m^2/s]
double angularMomentum(const FloatingChain& model, FloatingData& data, const RefVecConst& psi, const RefVecConst& psidot);

// ---------------------------------------------------------------------------------------------
// Kinematic drive: the momentum map and the generalized Jacobian

/// Absolute rates for joint rates thetadot (n-1) and angular momentum L (0 for the zero-momentum
/// map, docs/physics.md §7): psidot = 1 w - S thetadot, w = (L + h^T S thetadot) / (h^T 1), S_kj = 1 for j < k.
/// O(n). psidot = G(psi) thetadot when L = 0.
void attitudeRates(const FloatingChain& model, FloatingData& data, const RefVecConst& psi,
                   const RefVecConst& thetadot, RefVec psidot, double L = 0.0);
/// Textbook O(n^2) attitude map: forms H, h = H 1, S and G = 1 h^T S / (h^T 1) - S into data.G.
void attitudeMatrixTextbook(const FloatingChain& model, FloatingData& data, const RefVecConst& psi);

/// Generalized Jacobian (Umetani & Yoshida; docs/physics.md §7): v_A = J*(psi) thetadot,
/// J* = [-b_k l_k e_k^perp]_k G (2 x (n-1)). O(n) with suffix sums. Inertial frame [m/rad].
void generalizedJacobian(const FloatingChain& model, FloatingData& data, const RefVecConst& psi, PlanarJacobian& J);
/// The same by the textbook O(n^2) route (forms H, G and D explicitly).
void generalizedJacobianTextbook(const FloatingChain& model, FloatingData& data, const RefVecConst& psi,
                                 PlanarJacobian& J);

/// E ((n-1) x N): the full joint vector of the symmetric motion q, theta = E q
/// (theta_j = q_j, theta_{n-j} = q_j; docs/physics.md §2). Same map as fullJoints().
MatX symmetricSelection(int n_links);
/// J*_sym = J* E (2 x N): the generalized Jacobian restricted to symmetric joint motion
/// (docs/physics.md §8 "semisymmetric"), O(n). Inertial frame [m/rad].
void symmetricGeneralizedJacobian(const FloatingChain& model, FloatingData& data, const RefVecConst& psi,
                                  PlanarJacobian& J_sym);

// ---------------------------------------------------------------------------------------------
// Torque drive: Lagrange's equations H psiddot + c = Q

/// c_k = sum_m W_km sin(psi_k - psi_m) psidot_m^2 into data.c, O(n^2).
/// (From d/dt(H psidot) - dT/dpsi: the terms in psidot_k psidot_m cancel.)
void computeBiasForces(const FloatingChain& model, FloatingData& data, const RefVecConst& psi, const RefVecConst& psidot);
/// Generalised forces of joint torques tau (n-1), tau_j conjugate to theta_j (power tau . thetadot):
/// Q_k = tau_k - tau_{k-1}, tau_0 = tau_n = 0, i.e. +tau_j on link j and -tau_j on link j+1.
void generalizedForces(const RefVecConst& tau, RefVec Q);
/// psiddot from H psiddot = Q(tau) - c, with a preallocated Cholesky factorisation (O(n^3), no
/// allocation). Leaves H, c, Q in data.
void forwardDynamics(const FloatingChain& model, FloatingData& data, const RefVecConst& psi, const RefVecConst& psidot,
                     const RefVecConst& tau, RefVec psiddot);

}  // namespace symdock
