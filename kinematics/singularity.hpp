// symdock — singularities of the symmetric position Jacobian J_v = [J_X; J_Y] (2 x N).
// docs/physics.md §6 (paper Eqs. 34-39, with the corrections of docs/physics.md).
//
// det(J_v J_v^T) = |J_X|^2 |J_Y|^2 - (J_X . J_Y)^2 (Eq. 35 corrected: inner product) vanishes iff
// w_x J_X + w_y J_Y = 0 for some unit w, i.e. (Eq. 11) w_y M_i cos phi_i = w_x sin phi_i for all i:
//   * J_X = 0: all phi_i in {0, pi} (Eq. 37; Eq. 39 with lambda = +-inf),
//   * J_Y = 0: all phi_i = +-pi/2 for the links with M_i > 0 (Eq. 38; Eq. 39 with lambda = 0),
//   * otherwise M_i cos phi_i = lambda sin phi_i with one common lambda = w_x / w_y (Eq. 39).
// On every branch (cos phi_i, sin phi_i) = sigma_i (lambda, M_i) / r_i with sigma_i = +-1. The
// singular posture is on the workspace boundary iff all sigma_i are equal (for M_i > 0: all
// sin phi_i of one sign): then w is the outward normal and w . p_A is maximal. A mixed sign
// pattern is a fold whose image lies strictly inside the workspace (straight-line resolved-rate
// motion can stall there). w is also the direction in which end A cannot move to first order.
//
// N = 1 (2 or 3 links): J_v is 2 x 1, so every posture is singular, and with one link every
// posture is on the (elliptic) boundary curve: there is no fold, foldPatterns() is empty.
#pragma once

#include "kinematics/symmetric_model.hpp"
#include "kinematics/types.hpp"

#include <cstddef>
#include <vector>

namespace symdock {

enum class SingularityKind {
  Regular,            ///< sigma_min(J_v) > tol * l
  StretchedBoundary,  ///< J_X = 0, all phi_i = 0 (or all pi): a tip X = l* +- a, Y = 0 (Eq. 37)
  StretchedInterior,  ///< J_X = 0, phi_i mixed 0 / pi: folded, Y = 0, |X - l*| < a (inside)
  VerticalBoundary,   ///< J_Y = 0, all sin phi_i = +1 (or all -1) on links with M_i > 0: the top
                      ///< (X, Y) = (l*, +-b), or a point of the flat top (Eq. 38)
  VerticalInterior,   ///< J_Y = 0 with mixed +-pi/2: X = l*, |Y| < b (inside)
  BoundaryBranch,     ///< Eq. 39, 0 < |lambda| < inf, all sigma_i equal: end A on the boundary
  InteriorFold,       ///< Eq. 39, mixed sigma_i: end A strictly inside the workspace
};

const char* toString(SingularityKind kind);
inline bool isSingular(SingularityKind kind) { return kind != SingularityKind::Regular; }
/// True for the singular kinds whose end A lies on the workspace boundary.
inline bool isOnBoundary(SingularityKind kind) {
  return kind == SingularityKind::StretchedBoundary || kind == SingularityKind::VerticalBoundary ||
         kind == SingularityKind::BoundaryBranch;
}

struct SingularityInfo {
  SingularityKind kind = SingularityKind::Regular;
  double det = 0.0;        ///< det(J_v J_v^T) [m^4] (Eq. 35 corrected), computed without cancellation
  double sigma_min = 0.0;  ///< smallest singular value of J_v [m/rad]
  /// Eq. 39 multiplier lambda = w_x / w_y of the unit left singular vector w of sigma_min (w_y >= 0),
  /// +inf when w_y = 0. For a singular posture it is the branch parameter of singularPosture();
  /// for a regular one it only describes the direction of least end A mobility.
  double lambda = 0.0;
};

/// Classifies the posture q (size N): singular iff sigma_min(J_v) <= tol * l (l = total length);
/// J_X = 0 (resp. J_Y = 0) iff |J_X| <= tol * l (resp. |J_Y|). Links whose branch direction
/// (w_x, w_y M_i) is shorter than 1e-8 (M_i = 0 at lambda ~ 0: they may point anywhere) do not
/// take part in the boundary test. O(N), no allocation (two passes over the links).
/// Throws std::invalid_argument on a size mismatch.
SingularityInfo classifySingularity(const SymmetricModel& model, const RefVecConst& q, double tol = 1e-9);
/// The same from a workspace filled by computeJacobian() (or forwardKinematics()): uses its phi.
SingularityInfo classifySingularity(const SymmetricModel& model, const SymmetricData& data, double tol = 1e-9);

/// A posture on the singular branch of Eq. 39 with multiplier lambda (any real, or +-inf):
/// phi_i = atan2(M_i, lambda) for unflipped links, + pi for flipped ones (M_i <= kFlatTopM taken
/// as 0; lambda = 0 then gives phi_i = 0), then q_i = phi_i - phi_{i+1} (i < N) and
/// q_N = phi_N / c_N (Eqs. 5-9). Angles phi_i and q_i (i < N) are wrapped to (-pi, pi]; for an
/// even chain q_N = 2 phi_N lies in (-2 pi, 2 pi]: wrapping it would shift phi_N by pi and leave the
/// branch. All unflipped, lambda over R: the upper boundary (lambda >= 0 the right half); all
/// flipped: the lower one. Throws std::invalid_argument for a size mismatch or a NaN lambda.
void singularPosture(const SymmetricModel& model, double lambda, const std::vector<bool>& flipped, RefVec q);

/// End A positions [m] (2 x samples) along the branch `flipped` of Eq. 39 for
/// lambda = tan(t), t = -pi/2 + pi (k + 1/2) / samples, k = 0..samples-1 (lambda over R).
/// Equals endA(singularPosture(lambda, flipped)). For a mixed pattern this is the interior fold
/// image. Throws std::invalid_argument for samples < 1 or a size mismatch.
Points2 foldImage(const SymmetricModel& model, const std::vector<bool>& flipped, int samples);

/// Mixed sign patterns (flipped[i] for link i+1), canonical modulo the global flip (flipped[0] is
/// false, not all false). When 2^(N-1) - 1 <= max_patterns: all of them, in the order of the binary
/// number (flipped[1] the lowest bit). Otherwise a deterministic subset, at most max_patterns long:
/// the contiguous blocks of flipped links within links 2..N — first the single-link flips of links
/// 2..N, then links 2..N (which is link 1 flipped alone), then the blocks of length 2, 3, ..., N-2
/// in increasing start. N = 1 has no fold: empty.
std::vector<std::vector<bool>> foldPatterns(const SymmetricModel& model, std::size_t max_patterns = 64);

}  // namespace symdock
