// symdock — the symmetric model of a (nearly) mirror-symmetric chain under symmetric motion.
// docs/physics.md §2-§4 (paper Eqs. 2-17). Model is constant; SymmetricData is a preallocated workspace; the
// algorithms are free functions that do not allocate.
//
// Frame: the reference frame of docs/physics.md §2 (origin at the CoM, Y = symmetry axis, end A at X > 0).
// Indices: vectors are 0-based, so q(i-1) is the paper's theta_i and phi(i-1) is phi_i.
#pragma once

#include "kinematics/chain.hpp"
#include "kinematics/types.hpp"

namespace symdock {

/// Largest relative difference between mirrored links, per quantity (0 for a symmetric chain).
struct Asymmetry {
  double length = 0.0;   ///< max |l_i - l_{n+1-i}| / mean
  double mass = 0.0;     ///< max |m_i - m_{n+1-i}| / mean
  double inertia = 0.0;  ///< max |I_i - I_{n+1-i}| / mean
  double com = 0.0;      ///< max |a_i - (1 - a_{n+1-i})| (fraction of the link length); odd: |a_mid - 1/2| too
};

struct SymmetricModel {
  int n_links = 0;  ///< n = 2N or 2N+1
  int N = 0;        ///< number of controlled joints
  Parity parity = Parity::Even;

  VecX l, m, I;  ///< half chain i = 1..N, mirrored pairs averaged [m, kg, kg m^2]
  VecX s;        ///< CoM ratio of half link i measured from its OUTER end (docs/physics.md §2)
  double l_mid = 0.0, m_mid = 0.0, I_mid = 0.0;  ///< odd chains: the middle link N+1

  double total_mass = 0.0;    ///< M [kg]
  double total_length = 0.0;  ///< l [m]
  double l_star = 0.0;        ///< l* = 0 (even), l_{N+1}/2 (odd)   (Eq. 3)
  VecX rho;                   ///< rho_i = 2 m_i / M                 (Eq. 1)
  VecX M;                     ///< M_i = 1 - sum_{j<=i} rho_j + s_i rho_i  (Eq. 4)
  VecX c;                     ///< c_i = 1 (i < N), c_N = 1/2 (even) or 1 (odd)  (Eqs. 8-9)
  VecX Ml;                    ///< M_i l_i [m]
  Asymmetry asymmetry;        ///< of the chain the model was made from

  /// Ellipse semi-axes (docs/physics.md §5, Eq. 40 corrected): a = l/2 - l*, b = sum M_i l_i [m].
  double ellipseA() const { return 0.5 * total_length - l_star; }
  double ellipseB() const { return Ml.sum(); }
  /// The exactly symmetric chain the model describes (radius taken from `radius_source` if given).
  ChainModel symmetricChain(const ChainModel* radius_source = nullptr) const;
};

/// Builds the symmetric model of a real chain by averaging mirrored pairs (docs/physics.md §2).
/// Throws std::invalid_argument on an invalid chain.
SymmetricModel makeSymmetricModel(const ChainModel& chain);

/// Workspace of the symmetric algorithms: one per thread or collocation knot.
struct SymmetricData {
  explicit SymmetricData(const SymmetricModel& model);
  VecX phi;            ///< phi_i = sum_{j>=i} c_j theta_j (docs/physics.md §3, Eq. 7 corrected)
  VecX cos_phi, sin_phi;
  Vec2 p_A = Vec2::Zero();  ///< end A (X_0, Y_0) in the reference frame (Eq. 2) [m]
  PlanarJacobian J_v;       ///< [J_X; J_Y] (Eqs. 11, 15) [m/rad]
};

/// phi, cos/sin phi and end A for the symmetric joint vector q (size N).   Eqs. 2, 5-7.
void forwardKinematics(const SymmetricModel& model, SymmetricData& data, const RefVecConst& q);
/// Forward kinematics plus J_v (O(N), a few flops per link).   Eqs. 10-11.
void computeJacobian(const SymmetricModel& model, SymmetricData& data, const RefVecConst& q);
/// End A of q without a workspace (O(N), no allocation).
Vec2 endA(const SymmetricModel& model, const RefVecConst& q);
/// J_phi = [c_1 ... c_N]: the rate of phi_1, the end link's outward angle.   Eq. 17.
inline const VecX& jacobianPhi(const SymmetricModel& model) { return model.c; }
/// J_p = [J_v; J_phi] (3 x N), Eq. 14. Requires computeJacobian() on data first.
void poseJacobian(const SymmetricModel& model, const SymmetricData& data, PoseJacobian& J_p);

/// det(J_v J_v^T) = |J_X|^2 |J_Y|^2 - (J_X . J_Y)^2 (Eq. 35 corrected). Requires computeJacobian().
double jacobianDeterminant(const SymmetricData& data);
/// N = 2: the signed det J_v (its square is jacobianDeterminant()); the sign tells the side of the
/// fold (docs/physics.md §6). Requires computeJacobian(); throws std::invalid_argument for N != 2.
double squareJacobianDeterminant(const SymmetricData& data);

enum class RateSolveMethod {
  Auto,           ///< exact inverse for N = 2, pseudo-inverse otherwise, damped near singularities
  Exact,          ///< J_v^{-1} (N = 2 only; throws otherwise)
  PseudoInverse,  ///< Moore-Penrose, undamped: J^T (J J^T)^{-1} (N >= 2); (J^T J)^{-1} J^T (N = 1)
  Damped,         ///< J^T (J J^T + lambda^2 I)^{-1} with lambda = RateSolveOptions::damping
};

struct RateSolveOptions {
  RateSolveMethod method = RateSolveMethod::Auto;
  /// Auto: below this smallest singular value of J_v [m/rad] the solve is damped
  /// (variable damping lambda^2 = (1 - (sigma/threshold)^2) damping^2, Nakamura & Hanafusa).
  double sigma_threshold = 1e-3;
  double damping = 1e-2;  ///< lambda [m/rad]
};

struct RateSolveInfo {
  double sigma_min = 0.0;  ///< smallest singular value of J_v [m/rad]
  double sigma_max = 0.0;  ///< largest singular value of J_v [m/rad]
  double lambda = 0.0;     ///< damping used (0 = exact / plain pseudo-inverse)
};

/// Joint rate qdot (size N) for the end A velocity v (reference frame). Requires computeJacobian().
/// N = 1 (2 or 3 links) has one joint: only the component of v along J_v is produced (least squares).
/// Throws std::invalid_argument for Exact with N != 2 or a size mismatch; std::domain_error when an
/// undamped solve meets an exactly singular J_v.
RateSolveInfo solveRate(const SymmetricData& data, const Vec2& v, RefVec qdot,
                        const RateSolveOptions& options = {});
/// The same solve for any 2 x m planar Jacobian (m >= 1): the symmetric J_v, the generalized
/// Jacobian J* (m = n-1) or its symmetric restriction. O(m), no allocation.
RateSolveInfo solvePlanarRate(const PlanarJacobian& J, const Vec2& v, RefVec x, const RateSolveOptions& options = {});
/// Smallest singular value of a 2 x m planar Jacobian (its norm for m = 1) [m/rad]. O(m).
double planarSigmaMin(const PlanarJacobian& J);

/// Joint positions P_0..P_N of the half chain in the reference frame (2 x (N+1)).
void halfChainPoints(const SymmetricModel& model, const RefVecConst& q, Points2& points);
/// Joint positions P_0..P_n of the whole chain in the reference frame (2 x (n+1)); end B mirrors A.
void fullChainPoints(const SymmetricModel& model, const RefVecConst& q, Points2& points);
/// Absolute angles psi (size n) of the whole chain in the symmetric posture q, with the inertial
/// frame equal to the reference frame: psi_k = phi_k + pi for the half chain, then theta (docs/physics.md §1-§3).
void postureAngles(const SymmetricModel& model, const RefVecConst& q, RefVec psi);

}  // namespace symdock
