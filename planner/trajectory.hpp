// symdock — time-parameterised joint trajectories of the symmetric joint vector q(t) (docs/physics.md §9-§10).
//
// Two types:
//   Trajectory   — knot values (t_k, q_k, qdot_k, qddot_k) plus an interpolation rule; this is what
//                  the collocation planner returns (planner/collocation.hpp).
//   PathProfile  — the warm-start time parameterisation of a joint-space waypoint path (the OMPL
//                  stage's output): a trapezoidal velocity profile along the path's arc length.
// Units: seconds, radians, rad/s, rad/s^2. Vectors are 0-based: q(i-1) is the paper's theta_i.
//
// Exact peaks (Trajectory::peaks, docs/physics.md §10: |q_dot| and |q_ddot| within their limits on the whole
// trajectory, not only at the knots). Per interval [t_k, t_k+1] of length h, s = (t - t_k) / h:
//   CubicHermite: qddot is linear in s, so |qddot| peaks at an end (one-sided values
//     a_k+ = 6 (q_k+1 - q_k) / h^2 - (4 qd_k + 2 qd_k+1) / h, a_k+1- = -6 (q_k+1 - q_k) / h^2 + (2 qd_k + 4 qd_k+1) / h);
//     qdot is quadratic, so |qdot| peaks at an end or at s* = a_k+ / (a_k+ - a_k+1-) when qddot
//     changes sign inside; q is cubic, with extremes at the ends or where the quadratic qdot vanishes.
//   Quadratic: qddot = (qd_k+1 - qd_k) / h constant, qdot linear (peaks at the knots), q extremes at
//     the ends or at tau = -qd_k / qddot.
// Time scaling (Trajectory::timeScaled): q_s(t) = q(t / s): knot times s t_k, qdot_k / s,
// qddot_k / s^2. Both interpolants commute with it exactly (the Hermite tangents qdot_k h are
// unchanged), so peaks scale by 1 / s and 1 / s^2; positions do not move.
#pragma once

#include "kinematics/types.hpp"

#include <vector>

namespace symdock {

/// Interpolation between knots, matching the collocation scheme that produced the knots.
enum class Interpolation {
  /// Hermite-Simpson: q is the cubic Hermite spline through (q_k, qdot_k); qdot and qddot are its
  /// first and second derivatives (q in C^1, qdot continuous, qddot piecewise linear). For a
  /// converged Hermite-Simpson solution with piecewise-linear control this spline IS the exact
  /// double-integrator trajectory and its second derivative equals the control u_k at the knots.
  CubicHermite,
  /// Trapezoidal: q(tau) = q_k + qdot_k tau + (qdot_{k+1} - qdot_k) tau^2 / (2 h): q piecewise
  /// quadratic (continuous where the trapezoidal defect vanishes), qdot piecewise linear and
  /// continuous, qddot piecewise constant (qdot_{k+1} - qdot_k) / h (Betts, ch. 4.7).
  Quadratic,
};

const char* toString(Interpolation i);

/// Exact extreme values of a trajectory's interpolant over [0, T], per joint (each size N; file comment).
struct TrajectoryPeaks {
  VecX rate;          ///< max_t |qdot_j(t)| [rad/s]
  VecX rate_time;     ///< a time where it is reached [s]
  VecX accel;         ///< max_t |qddot_j(t)|, one-sided values at the knots [rad/s^2]
  VecX accel_time;    ///< [s]
  VecX position_min;  ///< min_t q_j(t) [rad]
  VecX position_max;  ///< max_t q_j(t) [rad]
  double maxRate() const { return rate.size() ? rate.maxCoeff() : 0.0; }
  double maxAccel() const { return accel.size() ? accel.maxCoeff() : 0.0; }
};

struct SymmetricDynamics;

/// A joint trajectory on [0, T]. Evaluation outside [0, T] clamps t (the structure is at rest or
/// coasting is not modelled: callers should not rely on extrapolation).
class Trajectory {
 public:
  Trajectory() = default;
  /// \param times  K >= 2 strictly increasing knot times, times(0) = 0 [s]
  /// \param q, qdot, qddot  N x K knot values [rad, rad/s, rad/s^2]; qddot is stored for reference
  ///        (the control of the transcription); evaluation uses q and qdot only (see Interpolation).
  /// Throws std::invalid_argument on inconsistent sizes or non-increasing times.
  Trajectory(VecX times, MatX q, MatX qdot, MatX qddot, Interpolation interpolation);

  bool empty() const { return times_.size() == 0; }
  int dimension() const { return static_cast<int>(q_.rows()); }  ///< N
  int numKnots() const { return static_cast<int>(times_.size()); }
  double duration() const { return empty() ? 0.0 : times_(times_.size() - 1); }  ///< T [s]
  Interpolation interpolation() const { return interpolation_; }
  const VecX& times() const { return times_; }
  const MatX& knotPositions() const { return q_; }
  const MatX& knotVelocities() const { return qdot_; }
  const MatX& knotAccelerations() const { return qddot_; }

  /// q(t), qdot(t), qddot(t) (each size N; any output may be written even if unused).
  /// No allocation. Throws std::logic_error on an empty trajectory, std::invalid_argument on sizes.
  void evaluate(double t, RefVec q, RefVec qdot, RefVec qddot) const;
  VecX position(double t) const;
  VecX velocity(double t) const;
  VecX acceleration(double t) const;

  /// The exact peaks of the interpolant (file comment). Throws std::logic_error when empty.
  TrajectoryPeaks peaks() const;
  /// The same motion slowed uniformly by s >= 1 (file comment): duration s T, rates / s,
  /// accelerations / s^2. Throws std::invalid_argument unless s >= 1 and finite (a faster plan
  /// would leave the limits it was planned within), std::logic_error when empty.
  Trajectory timeScaled(double s) const;

 private:
  VecX times_;
  MatX q_, qdot_, qddot_;
  Interpolation interpolation_ = Interpolation::CubicHermite;
};

/// Warm-start time parameterisation of a waypoint path q_0 (start) .. q_m (goal), m >= 1: the
/// piecewise-linear path in joint space, arc length s (Euclidean in q), traversed rest-to-rest with
/// a trapezoidal (or triangular) velocity profile s(t). The path speed and acceleration limits are
/// the largest ones that keep EVERY segment inside the per-joint limits:
///   sdot_max = min over segments i, joints j of max_rate_j / |d_ij|,
///   sddot_max = min_i min_j max_accel_j / |d_ij|,  d_i the unit direction of segment i,
/// so |qdot_j| <= max_rate_j and |qddot_j| <= max_accel_j hold everywhere except at interior
/// waypoints, where the direction (and so qdot) jumps: a path corner is an impulsive acceleration.
/// That is acceptable for a warm start (the collocation constraints remove it); it is NOT a plan.
class PathProfile {
 public:
  /// Throws std::invalid_argument for an empty path, inconsistent sizes, non-finite values or
  /// non-positive limits. Duplicate consecutive waypoints are skipped; a zero-length path gives a
  /// zero-duration profile.
  PathProfile(const std::vector<VecX>& waypoints, const VecX& max_rate, const VecX& max_accel);

  double duration() const { return duration_; }    ///< [s]
  double length() const { return length_; }        ///< total arc length [rad]
  double maxPathSpeed() const { return v_s_; }     ///< [rad/s] along s
  double maxPathAccel() const { return a_s_; }     ///< [rad/s^2] along s
  /// Exact q(t), qdot(t), qddot(t) of the profile; t is clamped into [0, duration]. At an interior
  /// waypoint the outgoing segment's direction is used. No allocation.
  void evaluate(double t, RefVec q, RefVec qdot, RefVec qddot) const;
  /// The profile sampled at K >= 2 uniform knots as a cubic-Hermite Trajectory (an approximation
  /// at path corners). A zero-duration profile is sampled on [0, min_duration].
  Trajectory sample(int knots, double min_duration = 1e-3) const;

 private:
  void pathAt(double s, double sdot, double sddot, RefVec q, RefVec qdot, RefVec qddot) const;
  std::vector<VecX> points_;
  VecX cum_;  ///< arc length at each waypoint
  double length_ = 0.0, v_s_ = 0.0, a_s_ = 0.0, duration_ = 0.0, t_acc_ = 0.0, t_cruise_ = 0.0, v_peak_ = 0.0;
};

/// Minimum time for one joint (a double integrator |qddot| <= a, |qdot| <= v, v, a > 0) to travel
/// the distance D >= 0 starting at rest and ending with |qdot| <= v_final (0 <= v_final; values
/// above v are treated as v). Bang-bang / trapezoidal closed form:
///   D <= v_final^2 / (2a):  sqrt(2 D / a)                  (accelerate all the way)
///   else, v_p = sqrt(a D + v_final^2 / 2):
///     v_p <= v:  (2 v_p - v_final) / a                     (triangular)
///     v_p >  v:  (2 v - v_final) / a + (D - (2 v^2 - v_final^2) / (2 a)) / v   (trapezoidal)
/// For v_final = 0: 2 sqrt(D/a) and D/v + v/a. Throws std::invalid_argument on invalid input.
double minimumJointTime(double D, double v, double a, double v_final);

/// Largest |tau_j| over all n - 1 joints of the symmetric chain's true free-floating dynamics
/// (dynamics/symmetric_dynamics.hpp, docs/physics.md §7) along the trajectory, at samples_per_interval + 1
/// evenly spaced points of every interval (both ends included) [N m]; 0 for an empty trajectory.
/// No gravity: under timeScaled(s) every torque scales exactly by 1 / s^2.
/// Throws std::invalid_argument for samples_per_interval < 1 or a dimension other than dynamics' N.
double peakTorque(const SymmetricDynamics& dynamics, const Trajectory& trajectory, int samples_per_interval);

}  // namespace symdock
