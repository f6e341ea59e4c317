// symdock — inverse kinematics of the symmetric model: end A (and optionally the end link's
// outward angle phi_1) -> symmetric joint vector q.  docs/physics.md §2-§5, §9 (paper Eqs. 2, 5-17).
//
// Frame: the reference frame of docs/physics.md §2 (origin at the CoM, Y = symmetry axis). Units: metres and
// radians. Vectors are 0-based: q(i-1) is the paper's theta_i, phi(i-1) is phi_i.
//
// Angle conventions (docs/physics.md §3, Eqs. 7-9 corrected): phi_i = sum_{j>=i} c_j q_j with c_j = 1 for
// j < N and c_N = 1/2 (even n) or 1 (odd n). A posture (the chain's shape in the reference frame)
// is the vector phi modulo 2 pi per component. Consequently
//   - q_i (i < N) has period 2 pi: q_i and q_i + 2 pi give the same posture;
//   - q_N has period 2 pi / c_N: 2 pi for odd chains, but 4 pi for even chains. In an even chain
//     q_N and q_N + 2 pi give phi_j + pi for EVERY j, i.e. end A at (-X, -Y): a different posture
//     (physically the same joint angle, but the measured reference frame of docs/physics.md §2 turns by pi
//     because its X axis is P_{N+1} -> P_{N-1} = 2 l_N cos phi_N e_X). So q_N must NOT be wrapped
//     into (-pi, pi] in an even chain; its canonical range is (-2 pi, 2 pi], i.e. q_N = 2 phi_N
//     with phi_N in (-pi, pi]. q_N lies in (-pi, pi] exactly when |phi_N| <= pi/2, the postures in
//     which the measured frame agrees with the model frame (docs/physics.md §5: |theta_N| < 180 deg keeps
//     |phi_N| < 90 deg).
#pragma once

#include "kinematics/symmetric_model.hpp"
#include "kinematics/types.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace symdock {

/// Joint vector q (size N) of the half-chain angles phi (size N), canonical form:
///   q_i = wrapAngle(phi_i - phi_{i+1}) for i < N (period 2 pi, wrapping keeps the posture);
///   q_N = phi_N / c_N with phi_N first wrapped into (-pi, pi]: odd chains q_N in (-pi, pi],
///   even chains q_N = 2 wrapAngle(phi_N) in (-2 pi, 2 pi] (NOT wrapped further, see above).
/// The result reproduces phi modulo 2 pi per component, i.e. the same posture and end A.
/// Throws std::invalid_argument on a size mismatch.
void jointsFromPhi(const SymmetricModel& model, const RefVecConst& phi, RefVec q);

/// Half-chain angles phi_i = wrapAngle(sum_{j>=i} c_j q_j) (size N), Eq. 7 corrected.
/// Inverse of jointsFromPhi(): phiFromJoints(jointsFromPhi(phi)) = wrapAngle(phi) componentwise,
/// and jointsFromPhi(phiFromJoints(q)) is q reduced into its canonical range (period 2 pi per
/// joint, 4 pi for q_N of an even chain). Throws std::invalid_argument on a size mismatch.
void phiFromJoints(const SymmetricModel& model, const RefVecConst& q, RefVec phi);

/// Posture distance of two joint vectors [rad]: max_i |q_i - r_i| with each difference reduced
/// modulo the joint's posture period (2 pi, or 4 pi for q_N of an even chain). Zero exactly when
/// q and r describe the same posture. Throws std::invalid_argument on a size mismatch.
double jointDistance(const SymmetricModel& model, const RefVecConst& q, const RefVecConst& r);

/// Options of the numerical solver.
struct IkOptions {
  /// Joint limits on q [rad], both empty (no limits) or both of size N with lower <= upper;
  /// entries may be +-infinity. Every returned q satisfies lower <= q <= upper exactly.
  VecX lower, upper;
  /// First starting point and the point the null-space term pulls towards (size N). Empty: start
  /// from a bent default posture (0.5 rad per joint, moved into the limits; q = 0 is singular,
  /// docs/physics.md §6) and pull towards the limits' centre (no pull without limits).
  VecX seed;
  int max_iterations = 200;  ///< per attempt; every trial step counts (accepted or not)
  /// Success when error <= tolerance [m]. error = |p_A(q) - target|, or with end_angle
  /// sqrt(|p_A(q) - target|^2 + (L wrapAngle(phi_1(q) - end_angle))^2) with L = sum_i l_i [m].
  double tolerance = 1e-10;
  int restarts = 32;  ///< random restarts after the first attempt (uniform inside the limits)
  std::uint64_t rng_seed = 1;  ///< std::mt19937_64 seed: same seed, same result
  /// phi_1 constraint: the end link's outward angle [rad] (docking-axis alignment, docs/physics.md §9).
  /// Adds the row c^T (Eq. 17) to the task: pose Jacobian [J_v; c^T] (3 x N, Eq. 14).
  std::optional<double> end_angle;
};

struct IkResult {
  bool success = false;  ///< error <= tolerance
  VecX q;                ///< best joint vector found (size N; inside the limits; finite)
  double error = 0.0;    ///< see IkOptions::tolerance [m]; on failure the distance left
  int iterations = 0;    ///< total trial steps over all attempts
};

/// All solutions of the N = 2 problem p_A(q) = target in closed form (docs/physics.md §3, Eq. 2):
/// u = X - l* = l_1 cos phi_1 + l_2 cos phi_2, Y = M_1 l_1 sin phi_1 + M_2 l_2 sin phi_2.
/// Eliminating phi_1 (or phi_2 when M_2 > M_1, so that the eliminated angle has M_e > 0) gives
/// ((u - l_k cos phi_k)/l_e)^2 + ((Y - M_k l_k sin phi_k)/(M_e l_e))^2 = 1, a quartic in
/// t = tan(phi_k / 2); phi_k = pi (t = inf) is checked separately. Every root is polished by
/// Newton steps on the original equations and kept when its residual is <= 1e-10 m (scaled by
/// max(1, l_1 + l_2)). Returns the distinct solutions (posture distance > 1e-6 rad) in canonical
/// form (see jointsFromPhi), sorted lexicographically: generically 0, 2 or 4 of them.
/// Degenerate models: one of M_1, M_2 zero is handled by the choice of elimination; both zero
/// (Y_0 = 0 identically, a continuum of solutions when Y = 0) falls back to
/// inverseKinematicsBranches(model, target, IkOptions{}).
/// Throws std::invalid_argument when N != 2 or the target is not finite.
std::vector<VecX> inverseKinematicsAll(const SymmetricModel& model, const Vec2& target);

/// Numerical inverse kinematics for any N >= 1: Levenberg-Marquardt (Nielsen's damping update) on
/// the end A residual (plus L times the wrapped phi_1 residual when end_angle is set), minimum-norm
/// steps J^T (J J^T + mu I)^{-1} r through the eigen-decomposition of J J^T (damping handles
/// singular J, docs/physics.md §6), a null-space term (I - J^+ J) k (q_pref - q) towards the seed or the
/// limits' centre, joint limits by an active set plus projection, a step cap of 1 rad, and seeded
/// random restarts. Without limits, the returned q is canonical (see jointsFromPhi). With limits it
/// prefers solutions well inside them: it stops at the first solution whose margin to the nearest
/// limit is >= 5% of that joint's range, otherwise returns the solution with the largest margin.
/// Failure (unreachable target, iteration limit) is success = false with the best q found and its
/// error; it never throws for an unreachable target. Throws std::invalid_argument for an invalid
/// target or options (sizes, lower > upper, tolerance <= 0, max_iterations < 1, restarts < 0).
/// The workspace is allocated once per call; the iteration loop does not allocate.
IkResult inverseKinematics(const SymmetricModel& model, const Vec2& target,
                           const IkOptions& options = {});

/// Up to max_solutions distinct solutions (posture distance > 1e-6 rad) inside the limits and
/// satisfying end_angle if set, for the planner's goal region (docs/physics.md §9). For N = 2 (non-degenerate
/// model) it first includes every closed-form branch of inverseKinematicsAll() that fits into the
/// limits (each joint shifted by its posture period if needed) and meets end_angle within the
/// tolerance; then it adds the solutions of 1 + restarts numerical attempts (the seed or default
/// start first, then random starts). Order: closed-form branches, then numerical solutions in the
/// order found. Throws like inverseKinematics().
std::vector<VecX> inverseKinematicsBranches(const SymmetricModel& model, const Vec2& target,
                                            const IkOptions& options,
                                            std::size_t max_solutions = 16);

}  // namespace symdock
