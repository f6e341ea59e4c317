// symdock — the contact model (docs/physics.md §9): the closing and sliding
// speeds of end A against the target and the impulse of the docking impact, for a posture of the
// true (possibly asymmetric) chain.
//
//   v_rel = v_A - v_T; with a docking axis alpha, n = (cos alpha, sin alpha), v_n = v_rel . n,
//   v_t = |v_rel . perp(n)|; without one n = v_rel / |v_rel| (n = (1, 0) at rest), v_n = |v_rel|,
//   v_t = 0. The impact is an impulse p n at end A; with the joints locked by their servos the
//   structure is one rigid body of mass M and inertia I_c about its CoM r_c, and the target a point
//   mass m_T (infinite by default), so p = v_n / w with
//     w = 1/M + d^2/I_c + 1/m_T,  d = |(P_0 - r_c) x n|,  I_c = sum_i (I_i + m_i |r_i - r_c|^2).
// The collocation (planner/collocation.hpp) evaluates the same formula, with its derivatives, on
// the symmetric model; its tests check it against this function.
#pragma once

#include "kinematics/chain.hpp"
#include "kinematics/types.hpp"
#include "problems/problem.hpp"

namespace symdock {

/// Contact state at the instant of contact.
struct ContactState {
  double normal_speed = 0.0;            ///< v_n = v_rel . n [m/s] (positive: closing)
  double tangential_speed = 0.0;        ///< |v_rel . perp(n)| [m/s]
  double relative_speed = 0.0;          ///< |v_rel| [m/s]
  double impulse = 0.0;                 ///< p = v_n / w [N s]
  double effective_inverse_mass = 0.0;  ///< w [1/kg]
  double inertia = 0.0;                 ///< I_c [kg m^2]
  double lever_arm = 0.0;               ///< d [m]
};

/// The contact state of `chain` at the joint points P (2 x (n+1), P_0 = end A, any frame whose
/// origin need not be the CoM) with end A moving at v_a against `target` (its velocity, docking
/// axis and mass). Throws std::invalid_argument when P does not have n + 1 columns.
ContactState contactState(const ChainModel& chain, const TargetSpec& target, const Points2& P, const Vec2& v_a);

}  // namespace symdock
