// symdock — the real (possibly asymmetric) planar chain and its geometry.  docs/physics.md §1, §2, §7.
//
// Conventions (docs/physics.md §1): links 1..n from end A (the docking end) to end B, joints P_0..P_n, link i
// from P_{i-1} to P_i, psi_k the inertial angle of P_{k-1} -> P_k, joint angle
// theta_j = psi_j - psi_{j+1} (j = 1..n-1). Vectors here are 0-based: psi(k-1) is psi_k.
#pragma once

#include "kinematics/types.hpp"

#include <vector>

namespace symdock {

/// One rigid link.
struct Link {
  double length = 0.0;      ///< l_i [m], > 0
  double mass = 0.0;        ///< m_i [kg], > 0
  double inertia = 0.0;     ///< I_i centroidal [kg m^2], > 0
  double com_from_a = 0.5;  ///< a_i in [0,1]: r_i = (1 - a_i) P_{i-1} + a_i P_i
  double radius = 0.0;      ///< capsule radius for collision checks [m], >= 0
};

/// The whole chain. Constant model; geometry functions are free functions below.
struct ChainModel {
  std::vector<Link> links;

  int numLinks() const { return static_cast<int>(links.size()); }
  int numJoints() const { return numLinks() - 1; }
  double totalMass() const;
  double totalLength() const;
};

/// Throws std::invalid_argument when a link has a non-finite or non-positive length, mass or
/// inertia, a com_from_a outside [0,1], a negative radius, or the chain has fewer than 2 links.
void validate(const ChainModel& chain);

/// Coefficients that express every point of the chain with its CoM at the origin as a linear
/// combination of l_k e_k, e_k = (cos psi_k, sin psi_k).  docs/physics.md §7:
///   mu = m / M, B_ik = 1 (k < i), a_i (k = i), 0 (k > i), b = mu^T B,
///   P_0 = -sum_k b_k l_k e_k,  P_j = P_0 + sum_{k<=j} l_k e_k,  r_i = sum_k A_ik l_k e_k, A = B - 1 b^T.
struct ChainCoefficients {
  explicit ChainCoefficients(const ChainModel& chain);
  VecX b;  ///< size n: P_0 = -sum_k b_k l_k e_k
  MatX A;  ///< n x n: r_i = sum_k A_ik l_k e_k
  VecX l, m, I, a;
  double total_mass;
};

/// Absolute angles psi (size n) from the first link's angle psi_1 and joint angles theta (n-1).
void absoluteAngles(double psi1, const RefVecConst& theta, RefVec psi);
/// Joint angles theta (size n-1) from absolute angles psi (size n).
void jointAngles(const RefVecConst& psi, RefVec theta);

/// Joint positions P_0..P_n (2 x (n+1)) in the inertial frame with the system CoM at the origin.
void jointPositions(const ChainModel& chain, const RefVecConst& psi, Points2& points);
/// Link centres of mass r_1..r_n (2 x n) for joint positions from jointPositions().
void linkCentres(const ChainModel& chain, const Points2& points, Points2& centres);
/// Mass-weighted mean of the link CoMs: the system CoM of a posture given by its joint positions.
Vec2 centreOfMass(const ChainModel& chain, const Points2& points);

/// The measured reference frame of docs/physics.md §2 from joint positions (any frame): origin = CoM of the
/// mass model, X axis parallel to P_{N+1} -> P_{N-1} (even n) or P_{N+1} -> P_N (odd n).
struct ReferenceFrame {
  Vec2 origin;
  double angle;  ///< rotation of the frame's X axis from the inertial X axis [rad]
  Mat2 R() const { return rotation(angle); }
  /// Inertial -> frame coordinates.
  Vec2 toFrame(const Vec2& p_W) const { return R().transpose() * (p_W - origin); }
  /// Frame -> inertial coordinates.
  Vec2 toWorld(const Vec2& p_F) const { return origin + R() * p_F; }
};
ReferenceFrame measuredFrame(const ChainModel& chain, const Points2& points);

/// Symmetric joint vector q (size N) from the full joint vector (n-1): mirrored joints averaged
/// (docs/physics.md §2). For odd n the two middle joints N and N+1 are averaged into q_N.
void symmetricJoints(int n_links, const RefVecConst& theta, RefVec q);
/// Full joint vector (n-1) of the symmetric motion q (size N): theta_{n-j} = theta_j (docs/physics.md §2).
void fullJoints(int n_links, const RefVecConst& q, RefVec theta);
/// Number of symmetric joints N for n links (n = 2N or 2N+1).
inline int halfCount(int n_links) { return n_links / 2; }

}  // namespace symdock
