// symdock — sampled-data resolved-rate docking controllers (paper Eq. 43) flown on the TRUE
// asymmetric free-floating chain (Simulator).  docs/physics.md §8 (and §2 for the measured frame, §7 for the
// dynamics).
//
// Sampled data with zero-order hold. Every dT seconds (DockingTask::sampling_time):
//   1. measure (inertial frame, origin at the CoM): the joint points P_0..P_n and the target P_T,
//      each coordinate with optional Gaussian noise N(0, noise.std^2) (std::mt19937_64 seeded with
//      noise.seed: the same seed gives the same run); joint angles from the encoders, theta + b with
//      the constant encoder bias b (DockingTask::encoder_bias; none by default). The bias reaches
//      only what the controller computes from the encoders (q = symmetricJoints(theta + b) and the
//      frame's orientation for the symmetric controller, psi_2..psi_n for the others); the vision
//      points, the truth and every reported metric are unbiased. The joint servos of the torque
//      drive are not biased: a servo whose reference starts at its own encoder reading and
//      integrates the commanded rates sees a constant offset cancel in theta_ref - theta;
//   2. dP = P_T - P_E (P_E = sensed P_0). Capture: |dP| < capture_tolerance AT A SAMPLE. This is the
//      declared capture criterion (docs/physics.md §8); there is no continuous capture event, so `time` is a
//      sample time and the reported final error is the true |P_T - P_A| at that sample;
//   3. v = min(V_e, |dP| / dT), u = dP / |dP| v (inertial, m/s);
//   4. joint rates (DockingController::step):
//        symmetric     R = measuredFrame(chain mass model, sensed points).R() (see modelFrameAngle()
//                      for the even-chain orientation beyond |theta_N| = 180 deg), q = symmetricJoints(theta)
//                      (mirrored joints averaged: asymmetric postures work), J_v of the symmetric model,
//                      qdot = solveRate(J_v, R^T u), thetadot = fullJoints(qdot);
//        conventional  thetadot = J*^+ u, J* the generalized Jacobian of the true chain (psi_1 estimated
//                      from the sensed link 1 direction, psi from the encoders), J^+ = J^T (J J^T)^{-1};
//        semisymmetric J*_sym = J* E, qdot = J*_sym^+ u, thetadot = E qdot (symmetric joint motion);
//      damped least squares (variable damping, RateSolveOptions semantics) below damping_threshold;
//   5. singularity guard: sigma_min of the Jacobian the controller uses (J_v, J* or J*_sym) below
//      singular_threshold at the sample, or a CVODES root of sigma_min(psi(t)) - singular_threshold
//      between samples (an O(n) PostureEventFunction): stop, status Singular;
//   6. joint-rate limit: if max_j |thetadot_j| > max_rate, the whole command is scaled down uniformly
//      (the direction of end A is kept; counted in rate_limited_samples);
//   7. hold the command for h_k = min(dT (1 + x_k), time left), recording the trace every h_k /
//      trace_substeps; x_k is the per-sample sampling-time jitter (DockingTask::sampling_jitter,
//      problems/sampling_jitter.hpp; x_k = 0 by default). The controller itself uses the nominal dT
//      (step 3); the last hold ends exactly at the time limit.
// Time limit reached at a sample without capture: status Timeout.
//
// Frames. The inertial frame has its origin at the system CoM and its axes along the measured
// reference frame of docs/physics.md §2 at t = 0 rotated by initial_frame_angle (normally 0: the problem file's
// "reference frame at t = 0"); the initial psi_1 is chosen so that the reference frame angle
// (modelFrameAngle(), = measuredFrame(...).angle for |theta_N| < 180 deg) equals initial_frame_angle
// at t = 0. The CLI passes the problem's initial.base_attitude as initial_frame_angle. Targets move as P_T(t) = P_T0 + v_T t. Eq. 43 has no target
// feed-forward: a moving target is tracked with the lag |v_T| dT, so capture needs |v_T| dT < tolerance.
//
// Allocation: DockingController::step() and sigmaMin() do not allocate (preallocated workspaces);
// the simulation loop allocates only for the recorded trace and sample log.
#pragma once

#include "dynamics/multibody.hpp"
#include "dynamics/simulation.hpp"
#include "kinematics/chain.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/types.hpp"
#include "problems/sampling_jitter.hpp"

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace symdock {

enum class ControllerKind {
  Symmetric,      ///< J_v,sym of the symmetric model in the measured frame (paper Eq. 43)
  Semisymmetric,  ///< generalized Jacobian restricted to symmetric joint motion, J* E
  Conventional,   ///< generalized Jacobian of the true chain (Umetani & Yoshida)
};
/// "symmetric", "semisymmetric", "conventional".
const char* toString(ControllerKind kind);
/// Inverse of toString(); std::nullopt for any other spelling.
std::optional<ControllerKind> parseControllerKind(std::string_view name);

struct ControllerOptions {
  ControllerKind kind = ControllerKind::Symmetric;
  /// Singularity guard on sigma_min of the controller's Jacobian [m/rad]. Negative: the default
  /// kDefaultSingularFraction * total length. 0 disables the guard (then damping keeps the command
  /// finite).
  double singular_threshold = -1.0;
  /// Damped least squares below this sigma_min [m/rad] (variable damping of RateSolveOptions).
  /// Negative: the resolved singular_threshold (so that with the guard active the solve is undamped
  /// wherever the controller runs), or kDefaultSingularFraction * l when the guard is disabled.
  double damping_threshold = -1.0;
  /// Maximum damping lambda [m/rad]. Negative: the resolved damping_threshold.
  double damping = -1.0;
};

/// Default singular threshold as a fraction of the total length: sigma_min < 1e-3 l [m/rad].
inline constexpr double kDefaultSingularFraction = 1e-3;

/// What one controller step saw.
struct ControlStepInfo {
  double sigma_min = 0.0;  ///< smallest singular value of the Jacobian used [m/rad]
  double lambda = 0.0;     ///< damping used (0: undamped)
};

// planarSigmaMin() and solvePlanarRate() (kinematics/symmetric_model.hpp) serve all three controllers.

/// One resolved-rate controller: constant models plus its preallocated workspace.
/// Not thread-safe: one instance per simulation.
class DockingController {
 public:
  /// Throws std::invalid_argument for an invalid chain or non-finite options.
  DockingController(const ChainModel& chain, const ControllerOptions& options = {});

  ControllerKind kind() const { return options_.kind; }
  int numLinks() const { return floating_.n; }
  /// The resolved guard threshold [m/rad] (0: guard disabled).
  double singularThreshold() const { return singular_threshold_; }
  const RateSolveOptions& rateSolveOptions() const { return solve_; }
  const SymmetricModel& symmetricModel() const { return symmetric_; }

  /// One sample of docs/physics.md §8. \param sensed_points P_0..P_n (2 x (n+1)) [m], inertial, as measured
  /// \param theta encoder joint angles (n-1) [rad] \param u wanted end A velocity (inertial) [m/s]
  /// \param thetadot out: joint rate command (n-1) [rad/s], before the rate limit.
  /// No allocation. Throws std::invalid_argument on a size mismatch.
  ControlStepInfo step(const Points2& sensed_points, const RefVecConst& theta, const Vec2& u, RefVec thetadot);

  /// sigma_min of the controller's Jacobian at the true absolute angles psi (n) [m/rad]: the
  /// quantity the singularity guard watches between samples. O(n), no allocation; its own workspace
  /// (independent of step()).
  double sigmaMin(const RefVecConst& psi);

 private:
  ControllerOptions options_;
  ChainModel chain_;
  SymmetricModel symmetric_;
  FloatingChain floating_;
  RateSolveOptions solve_;
  double singular_threshold_ = 0.0;
  // step() workspace
  SymmetricData sym_data_;
  FloatingData float_data_;
  PlanarJacobian J_;
  VecX q_, qdot_, psi_;
  // sigmaMin() workspace
  SymmetricData ev_sym_data_;
  FloatingData ev_float_data_;
  PlanarJacobian ev_J_;
  VecX ev_q_, ev_theta_;
};

/// Measurement noise on the sensed positions (joint points and target).
struct NoiseOptions {
  double std = 0.0;        ///< standard deviation per coordinate [m], >= 0
  std::uint64_t seed = 1;  ///< std::mt19937_64 seed
};

/// What simulateDocking records at each trace point (DockingTrace).
enum class TraceContent {
  Full,      ///< every DockingTrace column
  /// t, psi, theta, points, end_a, end_b and frame_angle: what the campaigns measure (clearance,
  /// joint limits, frame rotation). v_a, command, L, p, T, W and target stay empty, and so
  /// DockingResult's max_angular_momentum and max_linear_momentum are 0 and energy_error empty;
  /// final_end_a_velocity is set either way.
  Geometry,
};

/// The scenario the controller flies (the CLI maps DockingProblem to it).
struct DockingTask {
  VecX initial_joints;              ///< theta(0) (n-1) [rad], any (also asymmetric) posture
  double initial_frame_angle = 0.0; ///< measured frame angle at t = 0 in the inertial frame [rad]
  Vec2 target_position = Vec2::Zero();  ///< P_T0 [m], inertial
  Vec2 target_velocity = Vec2::Zero();  ///< v_T [m/s], inertial
  double sampling_time = 0.4;       ///< dT [s] > 0
  double speed = 0.03;              ///< V_e [m/s] > 0
  double capture_tolerance = 0.005; ///< [m] > 0
  double time_limit = 120.0;        ///< [s] > 0
  double max_rate = std::numeric_limits<double>::infinity();  ///< joint-rate limit [rad/s] > 0
  /// The limited variant of the law (docs/physics.md §8 "Limits"): the change of the commanded rate
  /// per sample is at most max_accel dT (scaled uniformly after the max_rate scaling; the command
  /// starts from rest). Infinite (the paper's law): no such limit. > 0.
  double max_accel = std::numeric_limits<double>::infinity();
  NoiseOptions noise;
  /// Constant encoder bias b (n-1) [rad], or empty (none): the controller reads theta + b (file
  /// comment, step 1). Finite.
  VecX encoder_bias;
  /// Per-sample hold jitter: the hold of sample k is dT (1 + x_k) (file comment, step 7).
  JitterOptions sampling_jitter;
  int trace_substeps = 8;           ///< trace entries per sample (>= 1)
  TraceContent trace = TraceContent::Full;  ///< the columns recorded
  /// Called after every sample with (t [s], |dP| [m]) (e.g. CLI progress). May be empty.
  std::function<void(double t, double error)> on_sample;
};

/// An open-loop replay of constant joint rates.
struct OpenLoopTask {
  VecX initial_joints;              ///< theta(0) (n-1) [rad]
  double initial_frame_angle = 0.0; ///< as in DockingTask [rad]
  VecX rates;                       ///< constant joint rates (n-1) [rad/s]
  double duration = 0.0;            ///< [s] > 0
  double output_interval = 0.05;    ///< trace spacing [s] > 0
  Vec2 target_position = Vec2::Zero();  ///< only for final_error [m]
  Vec2 target_velocity = Vec2::Zero();  ///< [m/s]
  /// Called after every output with its time t [s] (e.g. CLI progress, a budget). May be empty.
  std::function<void(double t)> on_output;
};

enum class DockingStatus {
  Captured,       ///< |dP| < capture_tolerance at a sample
  Singular,       ///< stopped by the singularity guard (at a sample or by the root event)
  Timeout,        ///< time limit reached without capture
  Completed,      ///< open loop: the whole duration was replayed
  SolverFailure,  ///< the integrator failed; DockingResult::message says why
};
/// "captured", "singular", "timeout", "completed", "solver_failure".
const char* toString(DockingStatus status);

/// One controller sample (noise-free quantities are the truth, *_sensed what the controller saw).
struct DockingSample {
  double t = 0.0;                 ///< [s]
  Vec2 end_a = Vec2::Zero();      ///< true P_A [m]
  Vec2 end_a_sensed = Vec2::Zero();
  Vec2 target = Vec2::Zero();     ///< true P_T(t) [m]
  Vec2 target_sensed = Vec2::Zero();
  double error = 0.0;             ///< sensed |dP| [m]
  double speed = 0.0;             ///< commanded v [m/s] (0 at the capture / stop sample)
  bool shortened = false;         ///< v = |dP| / dT < V_e
  bool rate_limited = false;      ///< the command was scaled down by max_rate
  double sigma_min = 0.0;         ///< of the controller's Jacobian [m/rad]
  double hold = 0.0;              ///< duration the command was held [s] (0 at the last sample)
  /// The sample's jitter factor 1 + x_k: hold = dT (1 + x_k) unless cut by the time limit or a stop
  /// (1 without jitter, and at the last sample).
  double hold_factor = 1.0;
  /// J*(psi_k) thetadot_k: the end A velocity the (rate-limited) command gives the true chain under
  /// exact joint tracking, i.e. the kinematic drive's velocity at the start of the hold [m/s].
  /// Compare with the wanted u = dP / |dP| v (zero at the last sample).
  Vec2 achieved_velocity = Vec2::Zero();
  Vec2 wanted_velocity = Vec2::Zero();  ///< u [m/s]
};

/// The recorded trace, one entry per output time (t = 0 first). cmd is the command held over the
/// interval ending at t (zeros at t = 0: the structure starts at rest), v_a the end A velocity then.
struct DockingTrace {
  std::vector<double> t;             ///< [s]
  std::vector<VecX> psi;             ///< absolute angles (n) [rad]
  std::vector<VecX> theta;           ///< joint angles (n-1) [rad]
  std::vector<Points2> points;       ///< P_0..P_n [m]
  std::vector<Vec2> end_a, end_b;    ///< P_0, P_n [m]
  std::vector<Vec2> v_a;             ///< dP_0/dt [m/s]
  std::vector<VecX> command;         ///< joint rate command (n-1) [rad/s]
  std::vector<double> frame_angle;   ///< reference frame angle, modelFrameAngle() of the true points [rad]
  std::vector<double> L;             ///< angular momentum about the CoM [kg m^2/s]
  std::vector<Vec2> p;               ///< linear momentum [kg m/s]
  std::vector<double> T, W;          ///< kinetic energy, work of the joint torques [J]
  std::vector<Vec2> target;          ///< true P_T(t) [m]
  std::size_t size() const { return t.size(); }
};

struct SpeedRatio {
  double mean = 0.0, min = 0.0, max = 0.0;
  int count = 0;  ///< number of full-speed steps averaged (0: no statistic)
};

struct DockingResult {
  DockingStatus status = DockingStatus::Timeout;
  std::string message;
  std::optional<ControllerKind> controller;  ///< empty for the open loop
  Drive drive = Drive::Kinematic;
  double time = 0.0;         ///< capture / stop / end time [s]
  double final_error = 0.0;  ///< true |P_T(time) - P_A(time)| [m]
  int samples = 0;           ///< controller samples taken (including the capture sample)
  /// |P_A(k+1) - P_A(k)| / (dT (1 + x_k)) / V_e (true positions) over the full-length steps
  /// commanded at v = V_e, i.e. the steps before the final shortened approach.
  SpeedRatio speed_ratio;
  double frame_rotation = 0.0;  ///< max |angle(t) - angle(0)| of the reference frame (modelFrameAngle, true points) [rad]
  Vec2 initial_end_a = Vec2::Zero(), final_end_a = Vec2::Zero();  ///< [m]
  Vec2 final_end_a_velocity = Vec2::Zero();  ///< dP_0/dt at `time` (trace.v_a.back() of a full trace) [m/s]
  VecX final_joints;               ///< [rad]
  double final_base_attitude = 0.0;  ///< psi_1(end) - psi_1(0) [rad]
  double max_angular_momentum = 0.0; ///< max |L| over the trace [kg m^2/s]
  double max_linear_momentum = 0.0;  ///< max |p| over the trace [kg m/s]
  std::optional<double> energy_error;  ///< torque drive: max |T - T(0) - W| [J]
  int rate_limited_samples = 0;
  /// Largest max_j |thetadot_j(k) - thetadot_j(k-1)| / dT over the commanded samples (from rest)
  /// [rad/s^2]: the joint acceleration the law asks for, to compare with joints.max_accel.
  double peak_rate_change = 0.0;
  int accel_limited_samples = 0;  ///< samples whose rate change was scaled to max_accel dT
  double min_sigma = std::numeric_limits<double>::infinity();  ///< over the samples [m/rad]
  double singular_threshold = 0.0;   ///< the guard in use [m/rad]
  std::vector<DockingSample> sample_log;
  DockingTrace trace;
};

/// Flies `task` with the controller on the true chain. `simulator` selects the drive, integrator,
/// tolerances and servo (its time_limit and events are replaced). Never throws for an unreachable
/// target (it ends Timeout or Singular); throws std::invalid_argument for invalid inputs.
/// The sensor-error settings of a closed loop, checked once for both loops (simulateDocking and the
/// plan's tracker): encoder_bias empty or `joints` finite values, jitter valid
/// (problems/sampling_jitter.hpp). Throws std::invalid_argument naming `where` (e.g. "DockingTask").
void checkSensorErrors(const std::string& where, const VecX& encoder_bias, const JitterOptions& jitter, Eigen::Index joints);

DockingResult simulateDocking(const ChainModel& chain, const ControllerOptions& controller, const DockingTask& task,
                              const SimulatorOptions& simulator = {});

/// Replays constant joint rates for the duration (status Completed, or SolverFailure).
/// Throws std::invalid_argument for invalid inputs.
DockingResult simulateOpenLoop(const ChainModel& chain, const OpenLoopTask& task, const SimulatorOptions& simulator = {});

/// Angle [rad] of the reference frame the controllers use: the measured frame of docs/physics.md §2
/// (measuredFrame(chain, points).angle) with, for even n, its X axis reversed when
/// cos(q_N / 2) < 0, q = symmetricJoints(theta). docs/physics.md §2 takes X parallel to P_{N+1} -> P_{N-1}, and
/// in the symmetric model P_{N-1} - P_{N+1} = 2 l_N cos(phi_N) e_X, phi_N = q_N / 2: beyond
/// |theta_N| = 180 deg (outside the usual joint limits) that direction points along -X, and the
/// literal measured frame would jump by pi. The correction keeps the frame equal to the symmetric
/// model's frame for every posture. Odd n: the measured frame unchanged. No allocation.
double modelFrameAngle(const ChainModel& chain, const Points2& points, const RefVecConst& q);

/// psi_1 that puts the reference frame (modelFrameAngle) of the posture theta at `frame_angle` [rad].
double initialBaseAngle(const ChainModel& chain, const RefVecConst& theta, double frame_angle = 0.0);

}  // namespace symdock
