// symdock — boxes in link-angle space and their position tests, the evaluator shared by both
// searches of the certified lower bound (planner/bound/lower_bound.hpp; docs/physics.md §3 Eqs. 2
// and 7, §4 Eq. 11, §11.4 the distance bound). A box is [lo, hi] in phi = (phi_1..phi_N),
// phi_i = sum_{j>=i} c_j q_j, i.e. c_j q_j = phi_j - phi_{j+1} (phi_{N+1} = 0): endA and J_v are
// sums of per-link terms, so every link-angle uncertainty enters once (in joint boxes it would
// accumulate along the chain). The joint bounds (set by the caller: a cube C(d), or the reach at a
// time) enter through the chain consistency. Every test is outward-rounded
// (planner/bound/interval.hpp): a box holding a goal posture is never excluded.
// Internal to the bound (not installed).
#pragma once

#include "kinematics/symmetric_model.hpp"
#include "kinematics/types.hpp"
#include "planner/bound/interval.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

namespace symdock::lb {

inline double norm2(double x, double y) { return std::sqrt(x * x + y * y); }

/// Where end A must be: S + [-e, e]^2 with S the segment mid + [-1, 1] half (a point for a static
/// target; a moving target's positions over an arrival window), and, when an axis is given (with a
/// tolerance < pi), phi_1 in axis + [-axis_tolerance, axis_tolerance] + 2 pi Z.
class GoalTarget {
 public:
  GoalTarget(const Vec2& mid, const Vec2& half, double tolerance, const std::optional<double>& axis,
             double axis_tolerance);

  const Vec2& mid() const { return mid_; }
  const Vec2& half() const { return half_; }
  double tolerance() const { return tolerance_; }  ///< e [m]
  bool hasAxis() const { return has_axis_; }
  double axis() const { return axis_; }            ///< alpha [rad] (0 without an axis)
  double axisTolerance() const { return axis_tolerance_; }
  /// |mid| + |half| (1-norms) + e: the target's magnitude in the rounding margins [m].
  double magnitude() const { return magnitude_; }
  /// A new segment (a moving target's arrival window).
  void setSegment(const Vec2& mid, const Vec2& half);

  /// p - (the nearest point of the segment) [m].
  Vec2 residual(const Vec2& p) const;
  /// Distance (inf-norm) of p from S + [-e, e]^2 [m] (0 inside).
  double positionError(const Vec2& p) const;

 private:
  Vec2 mid_, half_;
  double tolerance_;
  bool has_axis_;
  double axis_, axis_tolerance_;
  double magnitude_ = 0.0;
};

/// What LinkBox::test() leaves for the velocity tests of the contact search: the box's centre and
/// radii, the trigonometry at the centre, J_v there and its enclosure over the box, endA at the
/// centre and the joint displacements q - q0 as centre +- radius. Per link or joint, size N.
struct BoxCentre {
  std::vector<double> phi, radius;      ///< centre c_i and (inflated) radius r_i of every link angle
  std::vector<double> cos_c, sin_c;     ///< cos c_i, sin c_i
  std::vector<double> Jx, Jy;           ///< J_v(c), the two rows
  std::vector<double> Jmid_x, Jmid_y;   ///< enclosure of J_v over the box: mid +- rad
  std::vector<double> Jrad_x, Jrad_y;
  std::vector<double> D_mid, D_rad;     ///< joint displacements q_j - q0_j: mid +- rad
  Vec2 endA = Vec2::Zero();             ///< endA(c)
};

class LinkBox {
 public:
  LinkBox(const SymmetricModel& model, const VecX& q0, const GoalTarget& target);

  const SymmetricModel& model() const { return model_; }
  int dimension() const { return N_; }
  const VecX& start() const { return q0_; }  ///< q0
  /// |l*| + sum (l_i + |M_i l_i|): the chain's magnitude in the rounding margins [m].
  double scale() const { return scale_; }
  const GoalTarget& target() const { return target_; }
  void setTargetSegment(const Vec2& mid, const Vec2& half) { target_.setSegment(mid, half); }

  /// The joint bounds q_j in [lo, hi] the chain consistency enforces.
  void setJointBounds(int j, double lo, double hi);
  double jointLower(int j) const { return jlo_[static_cast<std::size_t>(j)]; }
  double jointUpper(int j) const { return jhi_[static_cast<std::size_t>(j)]; }
  /// The root box: the chain sums of the joint bounds (outward), into lo, hi (size N).
  void rootBox(double* lo, double* hi) const;

  /// The position tests: Frank-Wolfe support directions (test 3 of the distance method; 0: none)
  /// and contract-and-test passes of test() (at least 1).
  void setPositionTests(int support_directions, int passes);
  int supportDirections() const { return support_directions_; }
  int positionPasses() const { return passes_; }

  /// Loads [lo, hi] as the box (no test).
  void load(const double* lo, const double* hi);
  /// The position tests of the box with contraction, repeated while the box shrinks by >= 20 %
  /// (at most positionPasses() times): chain consistency, then the position tests; then the centre
  /// data of the result. False: no goal posture in it.
  bool test();
  bool loadAndTest(const double* lo, const double* hi) {
    load(lo, hi);
    return test();
  }
  void store(double* lo, double* hi) const;  ///< the box into [lo, hi]
  double lower(int i) const { return flo_[static_cast<std::size_t>(i)]; }
  double upper(int i) const { return fhi_[static_cast<std::size_t>(i)]; }
  int widestLink() const;                    ///< the split: the widest link angle (-1: a point)
  /// The centre data of the last test() that got that far (the box contracted by it).
  const BoxCentre& centre() const { return centre_; }

  static bool tinyBox(int N, const double* lo, const double* hi);  ///< narrower than 1e-11 relative
  /// q = the posture at the centre of the link-angle box [lo, hi].
  void centrePosture(const double* lo, const double* hi, VecX& q) const;

 private:
  /// Bounds consistency of the chain c_j q_j = phi_j - phi_{j+1}, q_j in the joint bounds (forward
  /// and backward), and the axis slabs on phi_1 (one slab: contraction). False: empty.
  bool contract();
  /// centre_ and the per-link trigonometric ranges of the box.
  void setUp();
  /// The natural interval extension of endA, the exact per-link support function along the
  /// Frank-Wolfe directions, and the centred linear form (zonotope directions; contracts the box).
  /// False: no goal posture in the box. setUp() first.
  bool position();

  const SymmetricModel& model_;
  int N_;
  VecX q0_;
  GoalTarget target_;
  double scale_ = 0.0;
  int support_directions_ = 6;
  int passes_ = 4;
  std::vector<double> flo_, fhi_;  ///< the box
  std::vector<double> jlo_, jhi_;  ///< the joint bounds
  BoxCentre centre_;
  // setUp(): the per-link ranges over the box (the position tests) and scratch.
  std::vector<double> cos_lo_, cos_hi_, sin_lo_, sin_hi_;
  std::vector<double> cos_a_, sin_a_, cos_b_, sin_b_;  ///< at the (inflated) ends of every link-angle interval
  std::vector<double> smid_, srad_, cmid_, crad_;
  std::vector<double> w_old_, ylo_, yhi_;
  std::vector<std::array<double, 3>> dirs_;  ///< directions of the centred linear form
  std::vector<double> term_a_, term_lo_, term_hi_;  ///< position(): one direction's terms a_i, [min, max] a_i y_i
  // setUp(): the bits of (centre, radius) the trigonometry of each link was computed for.
  std::vector<std::uint64_t> trig_key_c_, trig_key_r_;
  std::vector<unsigned char> trig_valid_;
};

}  // namespace symdock::lb
