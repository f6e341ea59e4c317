// symdock — stage 3 of the planner (docs/physics.md §12): fly an optimised joint trajectory on the
// TRUE asymmetric free-floating chain (dynamics/simulation.hpp) with a sampled-data tracker, and
// report whether it docks, collision-free, within the capture window.
//
// Frames. The simulation's inertial frame has its origin at the system CoM and its axes along the
// reference frame at t = 0 (initial frame angle 0: the frame the planner plans in, sampling.hpp),
// so the planned end A position p_A(q(t)) of the symmetric model and the target are directly
// inertial quantities. The initial state is the problem's initial joints theta(0) (possibly
// asymmetric) at rest, psi_1 = initialBaseAngle(chain, theta(0), 0) — as simulateDocking() does.
//
// Tracker: the C flight tracker (flight/, docs/flight.md §3; the only implementation of the law),
// on the plan makeFlightPlanData(problem, plan, options) builds, sampled data with dT =
// problem.control.sampling_time. At each sample t_k the flight computer's measurements of the true
// state (sensorInput: the encoders theta + b, b = control.encoder_bias, a constant offset per joint,
// none by default; the camera vector target_rel = R(psi_1)^T (P_T - P_0)) go to FlightTracker::step,
// and between samples the joints follow FlightTracker::rate (sdf_rate) as a smooth schedule. The
// truth, the clearance, the contact state and every metric use the true state. The tracker forms
// q = symmetricJoints(theta + b) (mirrored joints averaged, so the estimate is off by the mean of the
// mirrored biases) and the camera vector in its reference frame dP = R(phi_1(q) + pi) target_rel;
// the sampling clock's hold
//   is dT (1 + x_k), x_k the per-sample jitter of control.sampling_jitter (problems/sampling_jitter.hpp,
//   x_k = 0 by default); while t_k < T (the plan's duration), the hold is h = min(dT (1 + x_k), T - t_k)
//   (a remainder below 1e-3 dT joins it: the last sample is at T exactly, with or without jitter) and
//   the joints are driven over [t_k, t_k + h) by
//     qdot(t) = qdot_ff(t) + K J_v,sym(q(t_k))^+ e   (the correction held: zero-order hold),
//     qdot_ff(t) = qdot_plan(t), the planned rate replayed as a smooth schedule (Simulator::replay,
//               the plan's knot times as breakpoints). The feedback is sampled; the feed-forward is
//               the precomputed open-loop plan. Why not the zero-order-held average
//               (q_plan(t_k + h) - q_plan(t_k)) / h: it reaches the planned positions but not the
//               planned ARRIVAL VELOCITY, which is what the capture window and the impulse are
//               about. Measured (kinematic drive): obstacles_12_link (time) plans v_n = 0, v_t =
//               0.005 m/s; the held average arrived with v_n = -0.011, v_t = 0.034 m/s (outside the
//               window); five_link_odd 0.050 m/s for a planned 0.030 m/s;
//     J_v,sym(q)^+ is the variable-damping least-squares inverse J^T (J J^T + lambda^2 I)^{-1} with
//               lambda^2 = (1 - (sigma/sigma_0)^2) lambda_0^2 below sigma_0 = lambda_0 = feedback_damping l
//               (l the total length; undamped above sigma_0; Nakamura & Hanafusa). A planned path may
//               cross the singular set of J_v (sampling.hpp, docs/physics.md §9), where sigma_min -> 0; with
//               sigma_0 = lambda_0 the gain of the inverse, sigma / (sigma^2 + lambda^2), is sigma /
//               lambda_0^2 <= 1 / lambda_0 below sigma_0 and 1 / sigma <= 1 / lambda_0 above, so the
//               feedback rate is bounded everywhere: |K J^+ e| <= K |e| / lambda_0 (continuous at
//               sigma_0). The default 0.04 l (0.048 m/rad for Table 1) keeps the correction of a 5 mm
//               error below 0.13 rad/s at the fold and leaves postures with sigma_min >= 0.04 l
//               (measured: the Table 1 plan's smallest is 0.2 m/rad) undamped;
//     e = dP - d_plan(t_k), d_plan = P_T(t) - p_A(q_plan(t)) (docs/flight.md §3.2: the plan's end A
//               minus the true one as the camera sees it; it differs from the inertial p_A,plan - P_0
//               by at most |alpha| |d_plan|, alpha the frame rotation, which is unobservable
//               onboard and vanishes as the plan arrives), K = gain / dT with gain = 0.5 by default (half the
//               position error removed per full hold: a dead-beat gain of 1 would overshoot under
//               the frame rotation and model mismatch; 0.5 keeps the loop well damped). K uses the
//               nominal dT, neither the (possibly much shorter) last hold h nor the jittered one (the
//               tracker does not know its jitter): gain / h would turn a small error into a large
//               arrival velocity at contact;
//   Terminal hold (terminal_ramp, default on): over the last hold [t_k, T] the correction is not
//     held but ramped down, corr(t) = 2 (1 - (t - t_k) / h) corr_k: the same displacement as the
//     held correction, and zero correction rate at T. With arrival_correction (default on) the ramp
//     ends on the arrival correction a instead, corr(t) + (1 - 2 (1 - (t - t_k) / h)) a, whose
//     displacement over the hold is zero: a is the joint rate that gives end A, at the posture
//     predicted for T, the planned arrival velocity (docs/flight.md §3.3, docs/physics.md §12). A held correction arrives at contact as an
//     extra end A velocity of K e_k (about 1.25 / s x a few mm = several mm/s: more than a whole
//     soft-docking window of 1 mm/s); ramped, the contact velocity is the plan's, up to the mismatch
//     of the true chain (asymmetry, frame rotation) in the feed-forward. The position error is
//     still corrected, so the sample at T lands within the tolerance; its normal component shifts
//     the contact instant, not the closing speed;
//   from T on (zero-order hold), pure feedback toward the target (paper Eq. 43): qdot = J_v^+ u, u = dP/|dP| v,
//     v = min(V_e, |dP| / dT), dP the camera vector (|dP| = |P_T(t_k) - P_0|), for at most extra_time seconds (holds
//     min(dT (1 + x_k), T + extra_time - t_k));
//   thetadot = fullJoints(qdot), scaled down uniformly when max |thetadot_j| > joints.max_rate.
//   Jitter: the sampling clock's holds are jittered, the tracker's are its own (nominal dT): it
//   decides the terminal ramp on t_k + dT >= T (docs/flight.md §3.3), so with control.sampling_jitter
//   the last hold before T may be flown held instead of ramped, or ramped over the nominal length;
//   without jitter the clock's holds end exactly at the tracker's t_next.
//   Any other safe hold of the tracker (encoders outside the joint limits widened by
//   FlightOptions.encoder_margin, a non-finite command) ends the flight as a Timeout whose message
//   names the status.
// Capture: |P_T(t_k) - P_0| < control.capture_tolerance AT A SAMPLE t_k >= T (the docs/physics.md §8 sample
// criterion; the plan arrives, i.e. makes contact, at T: an earlier sample inside the tolerance ball
// is the approach, not the contact — an impact-minimal plan creeps the last millimetres). Singular:
// sigma_min(J_v,sym(q)) below singular_threshold at a sample t_k >= T (the pure-feedback phase; before
// T the planned trajectory may cross the singular set and the damped feedback stays bounded there).
// Timeout: T + extra_time reached without capture.
//
// Contact (at the capture sample; the end A velocity is that of the held command arriving there):
//   v_rel = v_A - v_T, n = docking axis (cos alpha, sin alpha) in the inertial frame, or v_rel/|v_rel|
//   without an axis (then v_n = |v_rel|, v_t = 0); v_n = v_rel . n, v_t = |v_rel . perp(n)|;
//   impulse p = v_n / w, w = 1/M + d^2/I_c + 1/m_T — the impulse model of the collocation contact
//   (collocation.hpp), evaluated on the TRUE structure: I_c = sum_i (I_i + m_i |r_i - r_c|^2) over
//   the true link CoMs, d = |(P_0 - r_c) x n| (r_c the system CoM).
//
// Clearance along the true motion (docs/physics.md §12). The obstacles are static in the inertial
// frame. At every sample and substeps-1 points inside each hold, the true joint points give the
// true chain's clearances (pointClearances: its capsules against the obstacles, and every
// non-adjacent pair of links with its mirror image, since the true chain is not symmetric). The
// reported min_clearance is their minimum over the checked instants. max_model_deviation is
// delta = max_k |P_k,true - P_k,sym(q)|, how far the true joint points are from the symmetric
// geometry of their symmetric posture q (frame rotation and mirror asymmetry included).
#pragma once

#include "dynamics/controllers.hpp"
#include "dynamics/simulation.hpp"
#include "kinematics/types.hpp"
#include "planner/flight_io.hpp"
#include "planner/trajectory.hpp"
#include "problems/deadline.hpp"
#include "problems/problem.hpp"

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace symdock {

struct FlightPlanData;  // planner/flight_tracker.hpp
class FlightTracker;    // planner/flight_tracker.hpp

struct ValidationOptions {
  double gain = 0.5;          ///< feedback gain per sample: K = gain / dT [1/s], in (0, 2)
  double extra_time = -1.0;   ///< pure-feedback time after T [s]; negative: max(2 s, 10 dT)
  int substeps = 8;           ///< clearance checks per hold (>= 1)
  double singular_threshold = -1.0;  ///< [m/rad], guard after T; negative: kDefaultSingularFraction * total length
  /// Damping of the feedback within the plan: sigma_0 = lambda_0 = feedback_damping * total length [m/rad] (> 0).
  double feedback_damping = 0.04;
  bool terminal_ramp = true;  ///< the final hold's correction ramps to zero at T (file comment)
  /// With terminal_ramp: the ramp ends on the arrival correction instead of zero (file comment,
  /// docs/flight.md §3.3): the onboard plan's gains.terminal_ramp is 2.
  bool arrival_correction = true;
  /// The speed of the Eq. 43 feedback after T (the onboard plan's gains.speed) [m/s]; <= 0:
  /// control.speed V_e. A robust plan caps it at its planned window's upper side (docs/physics.md §14.3).
  double feedback_speed = 0.0;
  SimulatorOptions simulator;        ///< drive (kinematic default, or torque), tolerances; events are replaced
};

struct ValidationResult {
  DockingStatus status = DockingStatus::Timeout;  ///< Captured, Timeout, Singular or SolverFailure
  std::string message;
  double time = 0.0;            ///< time of the last sample (the capture sample when captured) [s]
  double final_error = 0.0;     ///< true |P_T - P_0| at that sample [m]
  double normal_speed = 0.0;    ///< v_n at the capture sample [m/s] (0 unless captured)
  double tangential_speed = 0.0;///< |v_t| [m/s]
  double impulse = 0.0;         ///< p = v_n / w [N s]
  double min_clearance = std::numeric_limits<double>::infinity();  ///< the true chain's smallest clearance [m]
  double max_model_deviation = 0.0;  ///< max delta (file comment) [m]
  double frame_rotation = 0.0;  ///< max |angle(t) - angle(0)| of the reference frame from the true points [rad] (unobservable onboard)
  double max_tracking_error = 0.0;  ///< max |p_A,plan(t_k) - P_0| over the samples t_k <= T [m]
  int samples = 0;
  std::vector<double> sample_t;  ///< the sample times t_k [s], one per sample
  int rate_limited_samples = 0; ///< holds in which the tracker's command reached joints.max_rate (uniformly scaled)
  /// Smallest sigma_min(J_v,sym) at the samples [m/rad] (before T: where the path crosses the fold, ~0).
  double min_sigma = std::numeric_limits<double>::infinity();
  int damped_samples = 0;       ///< samples before T whose feedback was damped (sigma_min < sigma_0)
  std::vector<double> t;        ///< trace (samples and substeps)
  std::vector<Vec2> end_a;      ///< true P_0 along the trace [m]
  std::vector<double> base_attitude;  ///< true psi_1 (link 1's absolute angle, inertial) along the trace [rad]
  /// The tracker's log: one row per sdf_step call (its input and output; tracker_log.csv, trackerLogCsv).
  std::vector<TrackerLogRow> tracker_log;
};

/// Flies `plan` (dimension N of the problem's symmetric model, non-empty) on the true chain; see the
/// file comment. Throws std::invalid_argument for an empty/mismatched trajectory or invalid options,
/// and BudgetError when `deadline` expires during the flight (checked at every sample).
ValidationResult validatePlan(const DockingProblem& problem, const Trajectory& plan, const ValidationOptions& options = {},
                              const Deadline& deadline = {});
/// The same flight with the tracker on `onboard`, the plan the flight computer carries (an export's
/// sdf_plan: makeFlightPlanData of the problem that was PLANNED, docs/flight.md §2.2), while `truth`
/// is the world it flies in (a dispersed chain, target and clock: the campaigns and the robust
/// certificate, docs/physics.md §14). validatePlan(problem, plan, options) is this with onboard =
/// makeFlightPlanData(problem, plan, options). Throws std::invalid_argument when `onboard` is not a
/// plan of `plan` on truth's link count.
ValidationResult validatePlan(const DockingProblem& truth, const FlightPlanData& onboard, const Trajectory& plan,
                              const ValidationOptions& options = {}, const Deadline& deadline = {});
/// The same flight with `tracker`, a FlightTracker initialised on `onboard` and not yet stepped:
/// the host's C tracker (what validatePlan makes) or another build of it, such as the
/// processor-in-the-loop tracker on an emulated flight processor (handoff/pil.hpp).
ValidationResult validatePlanWith(const DockingProblem& truth, const FlightPlanData& onboard, const Trajectory& plan,
                                  FlightTracker& tracker, const ValidationOptions& options = {},
                                  const Deadline& deadline = {});

/// The baseline a plan is compared with: the symmetric resolved-rate controller (docs/physics.md §8, Eq. 43),
/// blind to obstacles, flown from the same start on the true chain with the problem's control
/// settings (dockingTask()), and the clearance bound of the file comment along its trace.
struct ResolvedRateComparison {
  DockingStatus status = DockingStatus::Timeout;  ///< of simulateDocking (captured, singular, timeout, ...)
  std::string message;
  double time = 0.0;         ///< capture / stop time [s]
  double final_error = 0.0;  ///< true |P_T - P_A| then [m]
  /// The true chain's smallest clearance over the trace [m] (pointClearances; negative: a collision).
  double min_clearance = std::numeric_limits<double>::infinity();
  std::optional<double> first_unsafe_time;  ///< first trace time with a negative bound [s]
  /// How far its joints went beyond the problem's limits (jointLimitExcursion; the controller does
  /// not know them) [rad]; 0 within the limits.
  double joint_limit_excursion = 0.0;
  /// The limited variant of the law (DockingTask::max_accel = joints.max_accel, docs/physics.md §8
  /// "Limits"), or the paper's law. Both scale their rates to joints.max_rate.
  bool limited = false;
  /// The largest change of the commanded joint rates per sample over dT [rad/s^2] (DockingResult::
  /// peak_rate_change), and whether it stayed within joints.max_accel: the paper's law steps its
  /// rates at every sample, so it usually does not.
  double peak_rate_change = 0.0;
  bool within_accel_limit = true;
  std::vector<double> t;     ///< trace times [s]
  std::vector<Vec2> end_a;   ///< true P_0 along the trace [m]
};

/// Runs the comparison (simulator: drive, servo, tolerances; its events and time limit are the
/// controller's). Throws std::invalid_argument for invalid inputs, and BudgetError when `deadline`
/// expires during the flight (checked at every sample).
/// `limited`: the limited variant of the law (ResolvedRateComparison::limited).
ResolvedRateComparison compareResolvedRate(const DockingProblem& problem, const SimulatorOptions& simulator = {},
                                           const Deadline& deadline = {}, bool limited = false);

}  // namespace symdock
