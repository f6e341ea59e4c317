// symdock — simulation of the free-floating chain: kinematic drive and torque drive.  docs/physics.md §7.
//
// Kinematic drive: the joints follow the commanded rates exactly; the attitude follows from the
//   conservation of angular momentum, psidot = 1 w - S thetadot with 1^T H psidot = L0 (L0 = 0
//   normally). State y = psi (n). Default integrator: ARKODE's explicit Runge-Kutta (Dormand-Prince
//   5(4), non-stiff), rtol 1e-12.
// Torque drive: Lagrange's equations H psiddot + c = Q(tau) with joint servos. State
//   y = [psi (n), psidot (n), theta_ref (n-1), W (1)], size 3n: theta_ref integrates the commanded
//   rates (the position servo's reference), W = integral of tau . thetadot (the work of the joint
//   torques, so that T(t) - T(0) = W(t)). Default integrator: CVODES' BDF (stiff servos), rtol 1e-10.
//
// Commands are joint rates thetadot_ref (size n-1, rad/s): held constant between samples by
// advance() (zero-order hold: the integrator is restarted at every change of the command), or a
// smooth schedule thetadot(t) replayed by replay(). Events are scalar functions g whose sign changes
// are located by the integrator's root finding; the simulation stops there.
#pragma once

#include "dynamics/cvodes.hpp"
#include "dynamics/erk.hpp"
#include "dynamics/multibody.hpp"
#include "kinematics/chain.hpp"
#include "kinematics/types.hpp"

#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace symdock {

enum class Drive { Kinematic, Torque };
/// "kinematic", "torque".
const char* toString(Drive drive);
/// Inverse of toString(); std::nullopt for any other spelling.
std::optional<Drive> parseDrive(std::string_view name);
enum class ServoMode {
  Rate,      ///< tau = kp (thetadot_ref - thetadot)                                   kp [N m s/rad]
  Position,  ///< tau = kp (theta_ref - theta) + kd (thetadot_ref - thetadot)     kp [N m/rad], kd [N m s/rad]
};
/// Auto: RungeKutta (kinematic), BDF (torque). RungeKutta: ARKODE's explicit Dormand-Prince 5(4)
/// (erk.hpp; non-stiff drives only); Adams, Bdf: CVODES' (cvodes.hpp).
enum class IntegrationMethod { Auto, Adams, Bdf, RungeKutta };

/// Default servo time constant tau_s [s]. The default gains are scaled with the posture-independent
/// inertia scale J = FloatingChain::inertia_scale = trace(H) (>= lambda_max(H)):
///   rate servo      kp = J / tau_s,
///   position servo  kp = J / tau_s^2, kd = 2 J / tau_s (critically damped at omega_n = 1/tau_s
///                   for a joint of effective inertia J).
/// A joint of effective inertia m_eff then has the rate-servo time constant tau_s m_eff / J. This is
/// a design rule, not a bound for every mode; on the tested chains (n = 2..12) the measured rate lag
/// corresponds to ~1e-3 s for tau_s = 1e-2 s, and the lag scales with 1/kp. The fastest closed-loop
/// modes (~kp / I_min) make the servo stiff: use BDF (the default for the torque drive).
inline constexpr double kDefaultServoTimeConstant = 0.01;

struct ServoOptions {
  ServoMode mode = ServoMode::Rate;
  std::optional<double> kp;          ///< default from the inertia scale (see kDefaultServoTimeConstant)
  std::optional<double> kd;          ///< position mode only
  std::optional<double> max_torque;  ///< |tau_j| <= max_torque [N m] (saturation) when given
  double time_constant = kDefaultServoTimeConstant;  ///< tau_s of the default gains [s]
};

/// g(t, psi, psidot, data) with data = computeVelocities(psi, psidot) (points, CoMs, p_A, v_A).
/// A sign change of g (either direction) is an event.
using EventFunction =
    std::function<double(double t, const RefVecConst& psi, const RefVecConst& psidot, const FloatingData& data)>;

/// g(t, psi): an event of the posture alone; the simulator evaluates no velocities for it.
using PostureEventFunction = std::function<double(double t, const RefVecConst& psi)>;

/// Joint-rate schedule: writes thetadot(t) (size n-1) for the simulation time t. Must not allocate.
using RateSchedule = std::function<void(double t, RefVec thetadot)>;

/// Piecewise-constant joint rates: rates.col(i) on [times[i], times[i+1]); before times[0] the
/// first column, from the last time on the last column. Times strictly increasing.
struct PiecewiseConstantRates {
  std::vector<double> times;  ///< segment starts, size K
  MatX rates;                 ///< (n-1) x K
  void validate(int n_joints) const;
  RateSchedule schedule() const;      ///< a copy-capturing callable
  std::vector<double> breakpoints() const { return times; }
};

/// A joint trajectory theta(t) with its rate thetadot(t) (both size n-1; must not allocate).
struct JointTrajectory {
  std::function<void(double t, RefVec theta)> theta;
  std::function<void(double t, RefVec thetadot)> thetadot;
  std::vector<double> breakpoints;  ///< times where thetadot is discontinuous (integrator restarts)
};

/// The default tolerances. CVODES' Adams and BDF: rtol 1e-10, atol 1e-12. The explicit Runge-Kutta
/// pair: rtol 1e-12, atol 1e-14, which makes its kinematic flights at least as accurate as Adams'
/// at 1e-10 on every Monte Carlo output (docs/physics.md §7 "Integration") at fewer steps.
inline constexpr double kCvodesRtol = 1e-10, kCvodesAtol = 1e-12;
inline constexpr double kRungeKuttaRtol = 1e-12, kRungeKuttaAtol = 1e-14;

struct SimulatorOptions {
  Drive drive = Drive::Kinematic;
  IntegrationMethod method = IntegrationMethod::Auto;
  /// Tolerances; unset: the integrator's (kRungeKuttaRtol / kRungeKuttaAtol, kCvodesRtol / kCvodesAtol).
  std::optional<double> rtol;
  std::optional<double> atol;   ///< on angles [rad], rates [rad/s] and W [J]
  long max_steps = 1000000;     ///< integrator steps per integration call
  double max_step = 0.0;        ///< 0: unlimited [s]
  ServoOptions servo;           ///< torque drive only
  double time_limit = std::numeric_limits<double>::infinity();  ///< [s] absolute simulation time
  std::vector<EventFunction> events;
  /// Events of the posture alone, numbered after `events` (StepStatus::event).
  std::vector<PostureEventFunction> posture_events;
};

enum class SimStatus {
  Reached,    ///< the requested time was reached
  Event,      ///< an event function changed sign; StepStatus::event says which
  TimeLimit,  ///< SimulatorOptions::time_limit was reached
  Failure,    ///< the integrator failed; StepStatus::message says why
};
const char* toString(SimStatus s);

struct StepStatus {
  SimStatus status = SimStatus::Reached;
  double t = 0.0;      ///< time reached [s]
  int event = -1;      ///< index of the first event that fired (SimStatus::Event)
  std::string message;
};

/// Which Trace columns Simulator::replay records (the others stay empty).
enum class TraceColumns {
  All,    ///< every column
  State,  ///< t, psi and psidot
  Angles, ///< t and psi (psidot is not evaluated)
};

/// A recorded trajectory (one entry per output time, the first at the start).
struct Trace {
  std::vector<double> t;
  std::vector<VecX> psi, psidot, theta;
  std::vector<Vec2> p_A, v_A;   ///< end A, inertial [m], [m/s]
  std::vector<double> L, T, W;  ///< angular momentum, kinetic energy, work of the joint torques
  std::vector<Vec2> p;          ///< linear momentum
  StepStatus status;
};

/// The current state and the quantities a trace records of it (Simulator::measure), all from one
/// evaluation of psidot. The vectors keep their storage between calls.
struct StateMeasure {
  VecX psi, psidot, theta;  ///< (n), (n), (n-1) [rad], [rad/s]
  Points2 points;           ///< P_0..P_n [m]
  Vec2 v_A = Vec2::Zero();  ///< end A velocity [m/s]
  Vec2 p = Vec2::Zero();    ///< linear momentum [kg m/s]
  double L = 0.0, T = 0.0, W = 0.0;  ///< angular momentum, kinetic energy, work of the joint torques
};

class Simulator {
 public:
  explicit Simulator(const ChainModel& chain, SimulatorOptions options = {});
  /// Leaves its integrator to the thread's next simulator of the same state size and method.
  ~Simulator();
  Simulator(const Simulator&) = delete;  // the integrator's callbacks hold `this`
  Simulator& operator=(const Simulator&) = delete;
  Simulator(Simulator&&) = delete;
  Simulator& operator=(Simulator&&) = delete;

  const FloatingChain& model() const { return model_; }
  const SimulatorOptions& options() const { return options_; }
  Drive drive() const { return options_.drive; }
  int numLinks() const { return model_.n; }
  double kp() const { return kp_; }  ///< servo gains in use (torque drive)
  double kd() const { return kd_; }

  /// Starts at (psi0, psidot0) at time t0. Angular momentum L0 = 1^T H psidot0 is kept by both
  /// drives; the held command becomes thetadot0 = theta-rates of psidot0; theta_ref = theta(psi0); W = 0.
  void reset(const RefVecConst& psi0, const RefVecConst& psidot0, double t0 = 0.0);
  /// Starts at rest-momentum (L = 0) from the first link's angle, joint angles and joint rates.
  void resetFromJoints(double psi1, const RefVecConst& theta0, const RefVecConst& thetadot0, double t0 = 0.0);
  /// Replaces the event functions (the integrator's root functions); the posture events stay.
  void setEvents(std::vector<EventFunction> events);

  /// Holds thetadot_command (n-1) for dt seconds (zero-order hold) or until an event / the time limit.
  /// The integrator's last step ends at t + dt.
  StepStatus advance(double dt, const RefVecConst& thetadot_command);
  /// The same when the caller holds the command at least until the absolute time hold_end
  /// (>= t + dt): the integrator steps on towards hold_end and the state at t + dt is its dense
  /// output, so that outputs within one hold cost no steps of their own (docs/physics.md §7
  /// "Integration"). A call with another command restarts from that state.
  StepStatus advance(double dt, const RefVecConst& thetadot_command, double hold_end);
  /// Replays the schedule thetadot(t) for `duration` seconds from now, recording a trace every
  /// output_interval seconds (and at the end, and at an event), each the integrator's dense output.
  /// Breakpoints (absolute times) mark discontinuities of the schedule: steps end there and the
  /// integrator restarts.
  Trace replay(const RateSchedule& thetadot, double duration, double output_interval,
               const std::vector<double>& breakpoints = {}, TraceColumns columns = TraceColumns::All);
  Trace replay(const PiecewiseConstantRates& schedule, double duration, double output_interval);
  /// Sets the joints to trajectory.theta(t) now (psi_1 and L kept; position-servo reference too),
  /// then replays trajectory.thetadot.
  Trace replay(const JointTrajectory& trajectory, double duration, double output_interval);

  // State accessors (inertial frame, CoM at the origin).
  double t() const { return t_; }
  VecX psi() const { return y_.head(model_.n); }
  VecX theta() const;
  VecX psidot() const;
  VecX thetadot() const;
  VecX thetaRef() const;          ///< torque drive: the position servo reference; kinematic: theta
  VecX torque() const;            ///< torque drive: current joint torques; kinematic: throws std::logic_error
  VecX command() const { return command_; }
  const VecX& state() const { return y_; }
  Points2 points() const;         ///< P_0..P_n
  Vec2 endA() const;              ///< P_0 [m]
  Vec2 endAVelocity() const;      ///< [m/s]
  double angularMomentum() const; ///< 1^T H psidot [kg m^2/s]
  Vec2 linearMomentum() const;    ///< sum m_i dr_i/dt [kg m/s]
  double kineticEnergy() const;   ///< [J]
  double work() const;            ///< torque drive: integral of tau . thetadot [J]; kinematic: 0
  /// Everything above at once, psidot evaluated once (the same values as the single accessors; no
  /// allocation once `m` has the chain's sizes).
  void measure(StateMeasure& m) const;
  /// Only m.psi, m.theta and m.points (the posture; psidot is not evaluated, the rest unchanged).
  void measurePosture(StateMeasure& m) const;
  OdeIntegrator::Stats stats() const { return integrator_->stats(); }

 private:
  void rhs(double t, const RefVecConst& y, RefVec ydot);
  void roots(double t, const RefVecConst& y, RefVec g);
  void servoTorque(const RefVecConst& psi, const RefVecConst& psidot, const RefVecConst& theta_ref,
                   const RefVecConst& thetadot_ref, RefVec tau) const;
  void currentRates(double t, RefVec thetadot_ref) const;
  void psidotOf(double t, const RefVecConst& y, RefVec psidot) const;
  /// Integrates to t_target, steps never past t_stop (>= t_target).
  StepStatus integrateTo(double t_target, double t_stop);
  void restart();
  void record(Trace& trace, TraceColumns columns = TraceColumns::All) const;
  void installEvents();

  FloatingChain model_;
  SimulatorOptions options_;
  double kp_ = 0.0, kd_ = 0.0;
  mutable FloatingData rhs_data_, event_data_, query_data_;
  VecX y_;
  double t_ = 0.0;
  double L0_ = 0.0;
  VecX command_;
  RateSchedule schedule_;  // empty: the held command_
  double segment_lo_ = -std::numeric_limits<double>::infinity();  // schedule evaluated at clamp(t, lo, hi)
  double segment_hi_ = std::numeric_limits<double>::infinity();
  mutable VecX rate_buf_, theta_buf_, thetadot_buf_, tau_buf_, psidot_buf_, measure_rates_;
  mutable StateMeasure record_measure_;  // record()'s
  bool needs_restart_ = true;
  double step_stop_ = -std::numeric_limits<double>::infinity();  // the last stop time given to the integrator
  std::unique_ptr<OdeIntegrator> integrator_;
};

}  // namespace symdock
