// Shared helpers of the flight tests (tests/flight): an sdf_plan of the translation unit's C build
// (double, or float with SDF_HOST_FLOAT_NAMES) with its storage, and a synthetic plan on the Table 1
// chain whose perfect measurements are known in closed form.
#pragma once

#include "kinematics/symmetric_model.hpp"
#include "planner/flight_tracker.hpp"
#include "planner/trajectory.hpp"
#include "problems/problem.hpp"

#include "symdock_flight.h"

#include <cmath>
#include <limits>
#include <memory>
#include <string>

namespace symdock::flight_testing {

/// Unit roundoff of this build's sdf_real.
inline constexpr double kEps = std::numeric_limits<sdf_real>::epsilon();
inline constexpr bool kFloat = SDF_REAL_IS_FLOAT;

inline DockingProblem loadProblemNamed(const std::string& name) {
  return loadProblem(std::string(SYMDOCK_PROBLEMS_DIR) + "/" + name + ".yaml");
}

/// An sdf_plan of this build with owned storage (planner/flight_tracker.hpp), resealable after edits.
struct OwnedPlan : OwnedSdfPlan<sdf_plan, sdf_real> {
  explicit OwnedPlan(FlightPlanData d) : OwnedSdfPlan(std::move(d), SDF_PLAN_SCHEMA) {}
  /// Recomputes both CRCs of `plan` as it is now (after editing the C struct directly).
  void reseal() {
    plan.header_crc = sdf_plan_header_crc(&plan);
    plan.crc = sdf_plan_crc(&plan);
  }
};

/// sdf_model of a SymmetricModel in this build's real type, with its arrays.
struct OwnedModel {
  std::vector<sdf_real> l, M, c;
  sdf_model model{};
  explicit OwnedModel(const SymmetricModel& m) {
    for (int i = 0; i < m.N; ++i) {
      l.push_back(static_cast<sdf_real>(m.l(i)));
      M.push_back(static_cast<sdf_real>(m.M(i)));
      c.push_back(static_cast<sdf_real>(m.c(i)));
    }
    model.n_links = m.n_links;
    model.n_joints = m.N;
    model.parity = m.n_links % 2;
    model.l_star = static_cast<sdf_real>(m.l_star);
    model.total_length = static_cast<sdf_real>(m.total_length);
    model.length = l.data();
    model.mass_factor = M.data();
    model.c = c.data();
  }
  OwnedModel(const OwnedModel&) = delete;
  OwnedModel& operator=(const OwnedModel&) = delete;
};

/// The synthetic case: the Table 1 chain, a cubic-Hermite plan from the initial posture q0 to
/// q1 = q0 + dq over T = 4 s (K = 11 knots, smooth rest-to-motion profile), target = p_A(q1).
struct SyntheticCase {
  DockingProblem problem;
  SymmetricModel model;
  Trajectory trajectory;
  FlightPlanData data;
};

inline SyntheticCase syntheticCase(double T = 4.0, int K = 11) {
  SyntheticCase s;
  s.problem = loadProblemNamed("matunaga_four_link");
  s.model = makeSymmetricModel(s.problem.chain);
  const int N = s.model.N;
  VecX q0(N);
  symmetricJoints(s.model.n_links, s.problem.initial.joints, q0);
  VecX dq(N);
  for (int j = 0; j < N; ++j) dq(j) = (j % 2 == 0 ? 0.35 : -0.25);
  VecX times(K);
  MatX q(N, K), qd(N, K), qdd(N, K);
  for (int k = 0; k < K; ++k) {
    const double t = T * k / (K - 1), s_ = t / T;
    times(k) = k == K - 1 ? T : t;
    // q = q0 + dq (3 s^2 - 2 s^3): at rest at 0, moving... and at rest at T too; add a linear drift so
    // that the arrival rate is non-zero (a contact speed).
    const double shape = 3 * s_ * s_ - 2 * s_ * s_ * s_, dshape = (6 * s_ - 6 * s_ * s_) / T;
    q.col(k) = q0 + dq * (0.8 * shape + 0.2 * s_ * s_);
    qd.col(k) = dq * (0.8 * dshape + 0.2 * 2 * s_ / T);
    qdd.col(k).setZero();
  }
  s.trajectory = Trajectory(times, q, qd, qdd, Interpolation::CubicHermite);
  s.problem.target.position = endA(s.model, s.trajectory.position(T));
  s.data = makeFlightPlanData(s.problem, s.trajectory);
  return s;
}

/// The exact measurements of the symmetric model at q (reference frame = planning frame): encoders
/// fullJoints(q) and the camera vector target_rel = R(phi_1 + pi)^T (P_T - p_A(q)), plus an optional
/// end A offset `dp` (a tracking error in the planning frame: end A sits at p_A(q) + dp).
inline sdf_input perfectInput(const SyntheticCase& s, double t, const VecX& q, const Vec2& dp = Vec2::Zero()) {
  sdf_input in{};
  in.t = t;
  VecX theta(s.model.n_links - 1);
  fullJoints(s.model.n_links, q, theta);
  for (int j = 0; j < theta.size(); ++j) in.theta[j] = static_cast<sdf_real>(theta(j));
  double phi1 = 0.0;
  for (int i = 0; i < s.model.N; ++i) phi1 += s.model.c(i) * q(i);
  const Vec2 target = s.problem.target.position + s.problem.target.velocity * t;
  const Vec2 d = rotation(phi1 + std::numbers::pi).transpose() * (target - endA(s.model, q) - dp);
  in.target_rel[0] = static_cast<sdf_real>(d.x());
  in.target_rel[1] = static_cast<sdf_real>(d.y());
  in.valid = SDF_VALID_ENCODERS | SDF_VALID_VISION;
  return in;
}

}  // namespace symdock::flight_testing
