// symdock — stage 3 of the planner (docs/physics.md §12): fly an optimised joint trajectory on the
// TRUE asymmetric free-floating chain (dynamics/simulation.hpp) with the flight computer's
// sampled-data tracker, and report whether it docks, collision-free, within the capture window. The
// law, its constants and their reasons: docs/physics.md §12 "The tracker" and docs/flight.md §3 (the
// error from the encoders and the camera §3.2, the terminal ramp and the arrival correction §3.3,
// what validation computes outside the tracker §3.5).
//
// Frames. The simulation's inertial frame is the planning frame (origin at the system CoM, axes along
// the reference frame at t = 0, sampling.hpp), so the planned end A position p_A(q(t)) and the target
// are inertial quantities. The true chain starts at the problem's initial joints theta(0) (possibly
// asymmetric) at rest, psi_1 = initialBaseAngle(chain, theta(0), 0), as simulateDocking() does.
// Tracker: the C flight tracker (flight/, the only implementation of the law) on the plan
// makeFlightPlanData(problem, plan, options) builds, with dT = problem.control.sampling_time. At each
// sample t_k FlightTracker::step gets sensorInput of the true state (the encoders theta + b,
// b = control.encoder_bias; the camera vector target_rel = R(psi_1)^T (P_T - P_0)); between samples
// the joints follow FlightTracker::rate (sdf_rate) as a smooth schedule. The sampling clock's hold is
// dT (1 + x_k), x_k the jitter of control.sampling_jitter (problems/sampling_jitter.hpp), cut at T;
// the tracker's own holds are nominal. The truth, the clearance, the contact state and every metric
// use the true state. The tracker's commands are scaled down uniformly to joints.max_rate.
// Statuses. Captured: |P_T(t_k) - P_0| < control.capture_tolerance AT A SAMPLE t_k >= T (the plan
// makes contact at T: an earlier sample inside the tolerance ball is the approach). Singular:
// sigma_min(J_v,sym(q)) below singular_threshold at a sample t_k >= T (before T the damped feedback
// stays bounded on the singular set). Timeout: T + extra_time reached without capture, or any other
// safe hold of the tracker (encoders outside the joint limits widened by FlightOptions.encoder_margin,
// a non-finite command), with a message naming its status.
// Contact at the capture sample (docs/physics.md §12 "Contact at the capture sample"): v_n, v_t and
// the impulse p = v_n / w of the collocation's contact model (collocation.hpp), on the TRUE structure.
// Clearance along the true motion (docs/physics.md §12 "Clearance of the true chain"): the true
// chain's clearances (pointClearances) at every sample and substeps - 1 points inside each hold;
// min_clearance is their minimum. max_model_deviation is delta = max_k |P_k,true - P_k,sym(q)|, how
// far the true joint points are from the symmetric geometry of their symmetric posture q (frame
// rotation and mirror asymmetry included).
#pragma once

#include "dynamics/controllers.hpp"
#include "dynamics/simulation.hpp"
#include "kinematics/types.hpp"
#include "planner/flight_io.hpp"
#include "planner/trajectory.hpp"
#include "problems/deadline.hpp"
#include "problems/problem.hpp"

#include <functional>
#include <algorithm>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace symdock {

struct FlightPlanData;  // planner/flight_tracker.hpp
class FlightTracker;    // planner/flight_tracker.hpp

struct ValidationOptions {
  double gain = 0.5;          ///< feedback gain per sample: K = gain / dT [1/s], in (0, 2)
  double extra_time = -1.0;   ///< pure-feedback time after T [s]; negative: max(2 s, 10 dT) (feedbackTimeAfterT)
  int substeps = 8;           ///< clearance checks per hold (>= 1)
  double singular_threshold = -1.0;  ///< [m/rad], guard after T; negative: kDefaultSingularFraction * total length
  /// Damping of the feedback within the plan: sigma_0 = lambda_0 = feedback_damping * total length [m/rad] (> 0).
  double feedback_damping = 0.04;
  bool terminal_ramp = true;  ///< the final hold's correction ramps to zero at T (docs/flight.md §3.3)
  /// With terminal_ramp: the ramp ends on the arrival correction instead of zero: the onboard plan's
  /// gains.terminal_ramp is 2 (docs/flight.md §3.3).
  bool arrival_correction = true;
  /// The speed of the Eq. 43 feedback after T (the onboard plan's gains.speed) [m/s]; <= 0:
  /// control.speed V_e. A robust plan caps it at its planned window's upper side (docs/physics.md §14.3).
  double feedback_speed = 0.0;
  SimulatorOptions simulator;        ///< drive (kinematic default, or torque), tolerances; events are replaced
  /// Also record the true joint angles and rates and the tracker's mode at every trace point
  /// (ValidationResult::theta, thetadot, mode; Python's PlanResult.validation_trace). Off by
  /// default: the campaigns and the robust certificate fly thousands of flights. It changes no
  /// other result.
  bool record_joints = false;
};

/// The pure-feedback time after T a flight with `options` gets [s]: options.extra_time, or
/// max(2 s, 10 dT) when it is negative (the onboard plan's timing.extra_time).
inline double feedbackTimeAfterT(const ValidationOptions& options, double sampling_time) {
  return options.extra_time >= 0.0 ? options.extra_time : std::max(2.0, 10.0 * sampling_time);
}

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
  /// With ValidationOptions::record_joints (else empty), along the trace: the true joint angles and
  /// joint rates (n-1 each) [rad], [rad/s], and the tracker's mode (a FlightMode value) of the hold
  /// the point belongs to (at a sample: the mode its sdf_step returned).
  std::vector<VecX> theta, thetadot;
  std::vector<int> mode;
  /// The tracker's log: one row per sdf_step call (its input and output; tracker_log.csv, trackerLogCsv).
  std::vector<TrackerLogRow> tracker_log;
};

/// Flies `plan` (dimension N of the problem's symmetric model, non-empty) on the true chain; see the
/// file comment. Throws std::invalid_argument for an empty/mismatched trajectory or invalid options,
/// and BudgetError (InterruptedError for its stop flag: throwExpired) when `deadline` expires during
/// the flight (checked at every sample).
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

/// What a caller of validatePlanWith injects into the flight at each sample.
struct ValidationHooks {
  /// The validity flags (kFlightValidEncoders | kFlightValidVision) of sample k (0, 1, ...) at
  /// time t: a vision dropout or an encoder fault (docs/flight.md §4); empty: every sample valid.
  /// A sample without kFlightValidVision also gets a NaN target_rel (the camera's garbage).
  std::function<unsigned(int sample, double t)> valid;
};

/// The same flight with `tracker`, a FlightTracker initialised on `onboard` and not yet stepped:
/// the host's C tracker (what validatePlan makes) or another build of it, such as the float build
/// (tests/flight) or the processor-in-the-loop tracker on an emulated flight processor
/// (handoff/pil.hpp). `hooks` (default: none) change the measurements the tracker is given.
ValidationResult validatePlanWith(const DockingProblem& truth, const FlightPlanData& onboard, const Trajectory& plan,
                                  FlightTracker& tracker, const ValidationOptions& options = {},
                                  const Deadline& deadline = {}, const ValidationHooks& hooks = {});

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
/// controller's). Throws std::invalid_argument for invalid inputs, and BudgetError (InterruptedError
/// for its stop flag) when `deadline` expires during the flight (checked at every sample).
/// `limited`: the limited variant of the law (ResolvedRateComparison::limited).
ResolvedRateComparison compareResolvedRate(const DockingProblem& problem, const SimulatorOptions& simulator = {},
                                           const Deadline& deadline = {}, bool limited = false);

}  // namespace symdock
