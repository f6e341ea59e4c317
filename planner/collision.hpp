// symdock — collision geometry of the symmetric structure: capsule links against static circles and
// convex polygons, and self-collision between non-adjacent links (docs/physics.md §9).
//
// Frame: the reference frame of the symmetric model (docs/physics.md §2-§3). Under symmetric motion it does not
// rotate, so obstacles are static sets and the whole geometry is a function of q (size N).
// Link k of the WHOLE chain (k = 0..n-1, the paper's link k+1) is the capsule of the segment
// P_k P_{k+1} (fullChainPoints(): P_0 = end A, P_n = end B = mirror of end A) with radius
// problem.chain.links[k].radius. Units: metres, radians.
//
// Pairs, in a FIXED order (the constraint layout per knot of the trajectory optimiser):
//   1. link-obstacle pairs, link-major: pair = k * numObstacles + o   (k = 0..n-1, o = 0..n_obs-1);
//   2. self pairs (k, k') with k' - k >= 2, in lexicographic order, MODULO THE MIRROR SYMMETRY:
//      the pair (k, k') and its mirror image (n-1-k', n-1-k) have exactly the same segment distance
//      (end B mirrors end A), so only the lexicographically smaller one is kept (duplicate
//      constraints with identical gradients would break the NLP's constraint qualification). Its
//      radius sum is the larger of the two pairs' radius sums (conservative for a real chain whose
//      mirrored links have different radii).
//
// Signed clearance of a pair [m] = distance between the capsule surfaces = d - r_a - r_b, where d
// is the distance between the two core sets (segment / segment, segment / disc centre, segment /
// convex polygon). When the core sets intersect, d is replaced by MINUS their penetration depth:
// the smallest translation that separates them (the distance of the origin to the boundary of the
// Minkowski difference, computed by the separating-axis theorem over the segment normal(s) and the
// polygon edge normals). It is 0 at first contact, so the clearance is continuous everywhere and
// 1-Lipschitz in the position of the geometry; it is piecewise smooth.
//
// Gradients (numPairs x N): each piece is n^T (dW_1/dq - dW_2/dq), with W_1, W_2 the witness points
// (closest points, or an endpoint / a vertex and its foot on the other segment's line in the
// penetrating case) at fixed interpolation parameters (envelope theorem) and n the unit separation
// direction. A point (1 - t) P_k + t P_{k+1} on link k has dW/dq = (1 - t) J_k + t J_{k+1} with the
// joint-point Jacobians J_k = dP_k/dq: J_0 = J_v (Eq. 11); P_k = P_{k-1} - l_k (cos phi_k, sin phi_k)
// with phi_k = sum_{j>=k} c_j q_j (Eq. 7 corrected); mirror P_{n-k} = (-X_k, Y_k), J_{n-k} =
// diag(-1, 1) J_k. At the measure-zero sets where the pieces switch (several pairs of witnesses,
// parallel segments, d = 0 exactly) the gradient is one of the one-sided gradients.
//
// Motion bound (used by the sampling planner's motion validator): every point of the structure
// moves by at most  Lambda(dq) = sum_j lever_arm_j |dq_j|,  lever_arm_j = c_j sum_{i<=j} l_i, for a
// straight joint change dq. Proof: every point of the half chain is P_0 - sum_{i<=k} l_i e_i (+ a
// fraction of the next link) with P_0 = (l* + sum l_i cos phi_i, sum M_i l_i sin phi_i), so
// |d point / d phi_i| <= l_i max(sqrt(sin^2 + M_i^2 cos^2), (1 - M_i)|cos|) <= l_i (0 <= M_i <= 1);
// mirrored points move alike, and |d phi_i| <= sum_{j>=i} c_j |dq_j|; integrate along the segment.
// Hence an obstacle clearance changes by at most Lambda(dq) and a self clearance by at most
// 2 Lambda(dq).
//
// Broad phase (postureClearance, clearanceSummary, pointClearances: the smallest clearances, not
// every pair's): a balanced binary tree over runs of consecutive links whose leaves hold up to 4
// links, each node with the axis-aligned bounding box of its links' core segments in the current
// posture (the union of its links' boxes, exact in floating point) and the largest capsule radius
// of its links and their mirror links. A node pair (or a node and an obstacle's core box), and
// inside two leaves a link pair, is skipped when its boxes are disjoint and their gap, less the
// largest radius sum of its pairs and a slack of 1e-9 m (far above the rounding of the boxes and
// of the exact distances), exceeds the smallest clearance found so far: every pair under it then
// has a larger clearance (the box gap is a lower bound of the core distance, and disjoint boxes
// mean disjoint cores, so no pair under it penetrates). Every other pair is evaluated exactly. The
// result is the one of the all-pairs loop, value and pair: ties go to the lower pair index, the
// first in the fixed order. The last minimising pairs are kept in CollisionData and evaluated
// first (along a motion they change rarely, and a small first bound skips the most). A model
// restricted to some pairs (restrictedTo) has no tree and loops over its pairs.
//
// Hot paths (pairClearances, postureClearance, clearanceSummary) do not allocate: the workspace is
// CollisionData (one per thread or knot); the gradient matrix must have the right size (it is
// resized, i.e. allocated, only when its size is wrong).
#pragma once

#include "kinematics/symmetric_model.hpp"
#include "kinematics/types.hpp"
#include "problems/problem.hpp"

#include <string>
#include <vector>

namespace symdock {

/// One clearance pair of the fixed layout (see the file comment).
struct CollisionPair {
  enum class Kind { LinkObstacle, SelfLinks };
  Kind kind = Kind::LinkObstacle;
  int link = 0;         ///< link k (0-based, whole chain)
  int other = 0;        ///< obstacle index (LinkObstacle) or the second link k' >= k + 2 (SelfLinks)
  double radius = 0.0;  ///< radius sum subtracted from the core distance [m] (link + disc radius, or the
                        ///< larger of the two mirror pairs' link radius sums)
};

/// Axis-aligned box [x0, x1] x [y0, y1] in the reference frame [m] (broad phase, file comment).
struct BoundingBox2 {
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
};

/// A node of the broad phase's tree: the links [lo, hi) (file comment "Broad phase"); a leaf holds
/// up to 4 links.
struct LinkTreeNode {
  int lo = 0, hi = 0;
  int left = -1, right = -1;  ///< children (nodes after this one in CollisionModel::tree), -1: a leaf
  double radius = 0.0;        ///< the largest radius of the links and of their mirror links [m]
};

/// Constant collision model of a problem.
struct CollisionModel {
  /// Symmetric model of problem.chain, per-link radii, obstacles, clearance = problem.planning.clearance.
  /// Throws std::invalid_argument for an invalid chain or an obstacle with fewer than 3 polygon
  /// vertices / a non-positive circle radius.
  explicit CollisionModel(const DockingProblem& problem);
  /// The same from its parts (tests, other callers).
  CollisionModel(const ChainModel& chain, std::vector<Obstacle> obstacles, double clearance);

  SymmetricModel model;
  VecX radius;                       ///< size n: capsule radius of link k [m]
  std::vector<Obstacle> obstacles;   ///< static, reference frame
  double clearance = 0.0;            ///< required clearance [m]
  std::vector<CollisionPair> pairs;  ///< the fixed layout
  VecX lever_arm;                    ///< size N: c_j sum_{i<=j} l_i [m], see "Motion bound"
  int num_obstacle_pairs = 0;        ///< n * obstacles.size(); self pairs follow
  /// Broad phase (file comment): the tree in pre-order (root 0; empty in a restricted model), the
  /// obstacles' core boxes (a circle's centre, a polygon's vertices), the radius every pair with
  /// obstacle o adds to its link's (the circle's radius, 0 for a polygon), and where each link's
  /// self pairs start: pair (k, k') is number num_obstacle_pairs + self_row_begin[k] + k' - k - 2
  /// (the layout keeps (k, k') with k' >= k + 2 and k + k' <= n - 1).
  std::vector<LinkTreeNode> tree;
  std::vector<double> link_radius;  ///< per link: the larger of its radius and its mirror link's [m]
  std::vector<BoundingBox2> obstacle_box;
  std::vector<double> obstacle_extra_radius;
  std::vector<int> self_row_begin;
  int layout_pairs = 0;  ///< numPairs() of the full layout

  /// A copy whose pairs are `pair_indices` (ascending indices of this model's pairs), in that
  /// order, without a broad phase: pairClearances() on it gives those pairs' rows of this model's.
  /// Throws std::invalid_argument for an index outside [0, numPairs()) or out of order.
  CollisionModel restrictedTo(const std::vector<int>& pair_indices) const;
  /// The broad phase applies: the full layout with its tree.
  bool hasBroadPhase() const { return !tree.empty() && numPairs() == layout_pairs; }

  int numLinks() const { return model.n_links; }
  /// Number of (link, obstacle) pairs + non-adjacent self pairs (mod mirror) = constraints per knot.
  int numPairs() const { return static_cast<int>(pairs.size()); }
  int numObstaclePairs() const { return num_obstacle_pairs; }
  int numSelfPairs() const { return numPairs() - num_obstacle_pairs; }
};

/// Preallocated workspace of the collision functions: one per thread or knot.
struct CollisionData {
  explicit CollisionData(const CollisionModel& cmodel);
  Points2 points;       ///< P_0..P_n (2 x (n+1)), reference frame [m]
  MatX point_jacobian;  ///< 2(n+1) x N: rows 2k, 2k+1 = dP_k/dq [m/rad] (filled when gradients are asked)
  VecX phi;             ///< phi_i (size N)
  VecX values;          ///< numPairs scratch for postureClearance()
  std::vector<BoundingBox2> boxes;       ///< per tree node, of the last posture (broad phase)
  std::vector<BoundingBox2> link_boxes;  ///< per link, of the last posture (broad phase)
  VecX cos_phi, sin_phi;                 ///< cos, sin of phi (size N), computeChainGeometry()
  int hint_obstacle_pair = -1;      ///< the last minimising pairs, evaluated first (broad phase)
  int hint_self_pair = -1;
  long long exact_pair_evaluations = 0;  ///< pairs evaluated exactly by the functions below, in total
};

/// Fills data.points (and data.point_jacobian when with_jacobian) for q. O(n N). No allocation.
void computeChainGeometry(const CollisionModel& cmodel, CollisionData& data, const RefVecConst& q,
                          bool with_jacobian);

/// Signed clearance of every pair [m] in the fixed order (file comment), and optionally its gradient
/// (numPairs x N, dense rows) [m/rad]. Throws std::invalid_argument on a size mismatch of q or values.
void pairClearances(const CollisionModel& cmodel, CollisionData& data, const RefVecConst& q, RefVec values,
                    MatX* gradient = nullptr);

/// The smallest signed clearance over all pairs [m] (+infinity when there are no pairs), and which
/// pair (-1 when none).
double postureClearance(const CollisionModel& cmodel, CollisionData& data, const RefVecConst& q,
                        int* pair = nullptr);

/// Smallest obstacle clearance and smallest self clearance separately (+infinity / -1 when a group
/// is empty): the motion validator needs both (self clearances change twice as fast).
struct ClearanceSummary {
  double obstacle = 0.0;
  double self = 0.0;
  int obstacle_pair = -1;
  int self_pair = -1;
};
ClearanceSummary clearanceSummary(const CollisionModel& cmodel, CollisionData& data, const RefVecConst& q);
/// The same for any joint points P_0..P_n (2 x (n+1), reference frame) instead of the symmetric
/// geometry of q: the true chain's clearances (docs/physics.md §9, §12). The chain need not be symmetric:
/// each self pair is evaluated with its mirror image, each with its own radius sum. Writes
/// data.points; throws std::invalid_argument for another number of points. No allocation.
ClearanceSummary pointClearances(const CollisionModel& cmodel, CollisionData& data, const Points2& P);

/// Lambda(dq) = sum_j lever_arm_j |dq_j| [m]: bound on the displacement of any point of the structure
/// along the straight joint motion q -> q + dq (file comment). No allocation.
double displacementBound(const CollisionModel& cmodel, const RefVecConst& dq);

/// "link 3 vs obstacle 1" / "link 1 vs link 3 (and mirror link 10 vs link 12)": links numbered
/// 1..n as in docs/physics.md §1, obstacles 1..n_obs in problem-file order. Throws std::out_of_range.
std::string describePair(const CollisionModel& cmodel, int pair);

}  // namespace symdock
