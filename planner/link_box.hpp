// symdock — boxes in link-angle space and their position tests, the evaluator shared by both
// searches of the certified lower bound (planner/lower_bound.hpp, tests 1-4 of the distance
// method; SPEC §2 Eqs. 2, 7, 11, §7 goal set). A box is [flo_, fhi_] in phi = (phi_1..phi_N),
// phi_i = sum_{j>=i} c_j q_j, i.e. c_j q_j = phi_j - phi_{j+1} (phi_{N+1} = 0): endA and J_v are
// sums of per-link terms, so every link-angle uncertainty enters once (in joint boxes it would
// accumulate along the chain). The joint bounds jlo_, jhi_ (set by the caller: a cube C(d), or the
// reach at a time) enter through the chain consistency. Every test is outward-rounded
// (planner/interval.hpp): a box holding a goal posture is never excluded.
// Internal to the planner; the members are public for the velocity tests of planner/lower_bound.cpp,
// which read the centre data of phiSetup().
#pragma once

#include "kinematics/symmetric_model.hpp"
#include "kinematics/types.hpp"
#include "planner/interval.hpp"

#include <array>
#include <optional>
#include <vector>

namespace symdock::lb {

inline double norm2(double x, double y) { return std::sqrt(x * x + y * y); }

class LinkBox {
 public:
  /// Target set S + [-tol, tol]^2, S = p_mid + [-1, 1] half_segment; the axis condition phi_1 in
  /// axis + [-axis_tolerance, axis_tolerance] + 2 pi Z when axis is given (and the tolerance < pi).
  LinkBox(const SymmetricModel& model, const VecX& q0, const Vec2& p_mid, const Vec2& half_segment, double tolerance,
          const std::optional<double>& axis, double axis_tolerance);

  /// The root box par_lo_, par_hi_: the chain sums of the joint bounds jlo_, jhi_ (outward).
  void rootBox();
  /// Loads [lo, hi] into flo_, fhi_ and runs testBox().
  bool loadAndTest(const double* lo, const double* hi);
  /// The position tests of flo_, fhi_ with contraction, repeated while the box shrinks by >= 20 %
  /// (at most position_passes_ times): phiContract(), phiPosition(); then phiSetup() of the
  /// result. False: no goal posture in it.
  bool testBox();
  void storeBox(double* lo, double* hi) const;  ///< flo_, fhi_ into [lo, hi]
  int widestLink() const;                      ///< the split: the widest link angle (-1: a point)
  static bool tinyBox(int N, const double* lo, const double* hi);  ///< narrower than 1e-11 relative
  /// q = the posture at the centre of the link-angle box [lo, hi].
  void centrePosture(const double* lo, const double* hi, VecX& q) const;

  /// Bounds consistency of the chain c_j q_j = phi_j - phi_{j+1}, q_j in [jlo_, jhi_] (forward and
  /// backward), and the axis slabs on phi_1 (one slab: contraction). False: empty.
  bool phiContract();
  /// Centre fc_, radii fr_, sin/cos at the centre and their ranges, J_v(c) (Jcx_, Jcy_), endA(c)
  /// (spA_), the joint displacement intervals Dc_ +- Dr_, and the enclosure Jm_ +- Jr_ of J_v.
  void phiSetup();
  /// The natural interval extension of endA, the exact per-link support function along 6
  /// Frank-Wolfe directions, and the centred linear form (zonotope directions; contracts the box).
  /// False: no goal posture in the box. phiSetup() first.
  bool phiPosition();
  /// After a change of p_mid_, s_ (moving target window): the target magnitude for the margins.
  void updateTarget();

  const SymmetricModel& model_;
  int N_;
  VecX q0_;
  Vec2 p_mid_, s_;  ///< target segment: mid point and half segment
  double tol_p_;    ///< position tolerance e
  bool has_axis_ = false;
  double alpha_ = 0.0, atol_ = 0.0;
  double scale_ = 0.0, target_mag_ = 0.0;  ///< |l*| + sum (l_i + |M_i l_i|); |target| (the margins)
  std::vector<double> flo_, fhi_;          ///< the box
  std::vector<double> jlo_, jhi_, jDlo_, jDhi_;  ///< joint bounds; the displacement bounds q - q0
  std::vector<double> par_lo_, par_hi_;    ///< rootBox(); also scratch of the callers
  // phiSetup():
  std::vector<double> fc_, fr_, fslo_, fshi_, fclo_, fchi_, Dc_, Dr_;
  std::vector<double> eca_, esa_, ecb_, esb_;  ///< cos, sin at the (inflated) ends of every link-angle interval
  std::vector<double> scos_, ssin_, Jcx_, Jcy_, smid_, srad_, cmid_, crad_, Jmx_, Jmy_, Jrx_, Jry_;
  Vec2 spA_ = Vec2::Zero();  ///< endA at the box centre
  int phi_fw_rounds_ = 6;    ///< Frank-Wolfe directions of the support test
  int position_passes_ = 4;  ///< testBox(): at most this many contract-and-test passes

 private:
  std::vector<double> w_old_, ylo_, yhi_;
  std::vector<std::array<double, 3>> dirs_;  ///< directions of the centred linear form
};

}  // namespace symdock::lb
