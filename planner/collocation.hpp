// symdock — direct collocation transcription of the docking trajectory problem (docs/physics.md §10).
// It knows nothing of any NLP solver (planner/ipopt_solver.hpp is the thin adapter).
//
// The problem (docs/physics.md §9, §10 "Continuous problem"): the symmetric joint vector q(t) in R^N,
// t in [0, T], free final time T; state x = (q, qdot), control u = qddot, PIECEWISE LINEAR in time;
// from rest at q_start; the joint limits, |qdot_j| <= max_rate, |u_j| <= max_accel; end A at the
// (moving) target at T, with the docking axis's alignment and the capture-speed rows; clearance
// (planner/collision.hpp, every pair >= planning.clearance); the symmetric chain's true-dynamics
// torques (dynamics/symmetric_dynamics.hpp) within (1 - torque_headroom) max_torque when
// joints.max_torque is given. Without a docking axis the whole relative velocity counts as normal:
// v_n = |v_rel| (smoothed: sqrt(|v_rel|^2 + 1e-12)), v_t = 0, n = v_rel / v_n.
// Objectives (docs/physics.md §9 "Objectives"): Time f = T; Impact f = s_f [(p / p_ref)^2 +
// impact_time_weight T / planning.time_limit], s_f = impact_objective_scale, p_ref = v_max M, p the
// impulse p = v_n / w along the docking axis, or without one the impulse |P| of a plastic capture,
// which has the same minimisers (docs/physics.md §10 "The impact objective without a docking axis").
// Transcription (CollocationScheme; docs/physics.md §10 "Knots and scheme"): K nodes, h = T / (K - 1);
// compressed Hermite-Simpson (default: exact for this double integrator, its cubic Hermite spline is
// the trajectory) or trapezoidal (Interpolation::Quadratic), with the same Jacobian pattern. The
// midpoint rows use the scheme's midpoint state (q_c, qd_c, u_c of docs/physics.md §10).
//
// Decision vector z (size 1 + 3 N K), node k = 0..K-1, joint j = 0..N-1 (docs/physics.md §10
// "Decision vector"):
//   z[0]                   = T [s]
//   z[1 + 3 N k + j]       = q_{k,j}      [rad]
//   z[1 + 3 N k + N + j]   = qdot_{k,j}   [rad/s]
//   z[1 + 3 N k + 2 N + j] = u_{k,j}      [rad/s^2]
// q_0 = q_start and qdot_0 = 0 are equal lower/upper variable bounds; so are q_{K-1} = posture and
// qdot_{K-1} = 0 with the terminal_posture / terminal_rest options.
// Constraint rows g, fixed per problem, options and warm start, in this order (their bounds and the
// Jacobian's fixed pattern, emitted in row order: docs/physics.md §10 "Constraint rows"):
//   1. defects: for k = 0..K-2, Dq_k (N rows), Dv_k (N rows);
//   2. terminal rows at node K-1 (omitted parts are not rows at all): position (2 rows, unless
//      terminal_posture), alignment (1 row, docking axis, unless terminal_posture), and unless
//      terminal_rest the speed rows: with an axis v_n and v_t (1 row each), without one
//      |v_rel|^2 / v_s^2 (1 row), v_s = target.capture_speed_max (scaling, speedRowScale());
//   3. clearance: nodes 1..K-1, then (midpoint_clearance) midpoints 0..K-2; within a sample the active
//      pairs in the CollisionModel order;
//   4. rates between the knots (HermiteSimpson and rate_rows): for k = 0..K-2, the joints j = 1..N;
//   5. torque (max_torque given and torque_constraints): nodes 0..K-1, then (torque_midpoints)
//      midpoints 0..K-2; within a sample tau_1..tau_N / tau_max, tau_max = (1 - torque_headroom) max_torque.
// Rates between the knots (docs/physics.md §10 "Rates between the knots"): the row on the middle
// Bezier control point B_kj = qd_k,j + h u_k,j / 2 of the Hermite spline's quadratic rate, in
// [-max_rate, max_rate], bounds |qdot| <= max_rate on the whole interval with the knot bounds.
// Between the samples of the clearance and torque rows nothing is enforced: a converged result is
// re-checked at clearance_check_samples per interval with ALL pairs (OptimizationResult::min_clearance)
// and for its peak torque (peak_torque), and downgraded to Failed when it collides or its peak exceeds
// tau_max by more than torque_tolerance (relative).
// Infinite bounds are +-infinity (the adapter maps them to its own "infinity").
#pragma once

#include "dynamics/contact.hpp"
#include "dynamics/symmetric_dynamics.hpp"
#include "kinematics/symmetric_model.hpp"
#include "kinematics/types.hpp"
#include "planner/collision.hpp"
#include "planner/trajectory.hpp"
#include "problems/problem.hpp"

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace symdock {

enum class CollocationScheme { HermiteSimpson, Trapezoidal };
const char* toString(CollocationScheme s);

struct CollocationOptions {
  int nodes = 31;  ///< K >= 3
  CollocationScheme scheme = CollocationScheme::HermiteSimpson;
  bool clearance_constraints = true;  ///< clearance rows for the CollisionModel pairs
  bool midpoint_clearance = true;     ///< also at the interval midpoints
  /// Pair selection (fixed per solve): keep a pair only when its clearance along the warm start
  /// (nodes and midpoints) drops below this distance [m]; +infinity keeps every pair.
  double pair_activation_distance = std::numeric_limits<double>::infinity();
  /// Self pairs scale with the links: a self pair is kept only when its warm-start clearance drops
  /// below min(pair_activation_distance, pair_activation_self_fraction x its shorter link's length).
  /// A chain of short links has every pair (k, k+2) within a few centimetres yet far from touching
  /// (it must fold through ~150 deg): an absolute distance keeps nearly every pair of a long chain
  /// of short rods (too many Jacobian nonzeros to converge within the CPU limit), a fraction of the
  /// link length only the few that can touch.
  /// +infinity: off (obstacle pairs always use pair_activation_distance alone).
  double pair_activation_self_fraction = std::numeric_limits<double>::infinity();
  /// Joint-space terminal condition q(T) = posture (size N) INSTEAD of the end-A position and
  /// axis rows (tests with closed-form answers; a planner that fixed the goal branch).
  std::optional<VecX> terminal_posture;
  /// qdot(T) = 0 (rest-to-rest) instead of the capture-speed rows.
  bool terminal_rest = false;
  /// The speed rows' window [v_min, v_max] [m/s] instead of target.capture_speed: the planned window,
  /// a margin inside the user's (plan.hpp). The impulse scale p_ref and the tangential row keep
  /// the target's own values (and so does the lower bound on T, planner/bound/time_bound.hpp).
  std::optional<Vec2> capture_window;
  /// Include the clearance rows' curvature in the Lagrangian Hessian (differences of their analytic
  /// gradients, planner/collocation_hessian.cpp). Off by default: cheaper at equal or fewer
  /// iterations on the shipped problems (file comment there); the rows' gradients are exact either way.
  bool clearance_curvature = false;
  double impact_time_weight = 0.1;  ///< see the file comment
  /// The impact objective is multiplied by this constant (the same minimisers). At 1 its value,
  /// O(1e-3) where the impulse term vanishes, is of the order of Ipopt's initial barrier
  /// parameter (mu_init 1e-3), and the barrier dominates the first iterations (docs/benchmarks.md).
  double impact_objective_scale = 100.0;
  double min_duration = 1e-2;        ///< lower bound of T [s]
  int clearance_check_samples = 20;  ///< per interval, for OptimizationResult::min_clearance
  bool torque_constraints = true;    ///< torque rows when joints.max_torque is given
  /// The rows bound |tau| by (1 - torque_headroom) max_torque: the rest is left to the tracker's
  /// feedback (at 0 headroom the saturated servos of the torque drive lag and then overshoot the
  /// capture window).
  double torque_headroom = 0.1;
  bool torque_midpoints = true;      ///< also at the interval midpoints
  /// The rows on the Bezier control points of the rate between the knots (file comment "Rates
  /// between the knots"; HermiteSimpson only: the trapezoidal rate is linear between the knots, so
  /// its knot bounds hold everywhere). Off: the rate is bounded at the knots only.
  bool rate_rows = true;
  /// A converged result whose fine-resolution peak torque exceeds tau_max (1 + torque_tolerance),
  /// tau_max = (1 - torque_headroom) max_torque, is downgraded to Failed (the rows hold at the samples only).
  double torque_tolerance = 0.02;
  /// Torque rows only where they can bind (like the pair activation): when the warm start's
  /// fine-resolution peak torque is below torque_activation_fraction x tau_max the rows are left
  /// out, and the converged result's fine-resolution peak is checked against tau_max instead; a
  /// result above it is downgraded to Failed with torque_rows_needed set, and the caller re-solves
  /// with the rows (plan() does, once). 0 (default): the rows are always there when a limit is given.
  /// Left out, rows that cannot bind no longer dominate the Jacobian and the Hessian's cost (a
  /// problem whose planned peak is far below its limit).
  double torque_activation_fraction = 0.0;
};

enum class OptimizationStatus { Converged, Infeasible, IterationLimit, Failed };
const char* toString(OptimizationStatus s);

/// The contact state at t = T (dynamics/contact.hpp, on the symmetric model) and how far the
/// terminal posture is from the target.
struct TerminalState : ContactState {
  double axis_error = 0.0;             ///< wrapped phi_1 - alpha [rad] (0 without an axis)
  Vec2 position_error = Vec2::Zero();  ///< p_A(T) - (p_T + v_T T) [m]
};

struct OptimizationResult {
  OptimizationStatus status = OptimizationStatus::Failed;
  std::string message;
  std::string ipopt_status;  ///< the solver's own return status name
  int iterations = 0;
  int variables = 0;            ///< NLP size: decision variables, constraint rows, Jacobian nonzeros
  int constraints = 0;
  int jacobian_nonzeros = 0;
  int hessian_nonzeros = 0;     ///< lower triangle of the Lagrangian Hessian (0 with L-BFGS)
  double time = 0.0;         ///< wall-clock solve time [s]
  double max_constraint_violation = 0.0;  ///< unscaled, bounds and rows, at the returned point
  double duration = 0.0;     ///< T [s] of the solution point (also reported when not converged)
  Trajectory trajectory;     ///< EMPTY unless status == Converged: a failed solve is never a plan
  double objective = 0.0;    ///< Time: T [s]; Impact: p [N s]
  TerminalState contact;
  double min_clearance = std::numeric_limits<double>::infinity();  ///< fine resolution, all pairs [m]
  /// Largest |tau_j| over all n - 1 joints of the symmetric chain's true dynamics along the returned
  /// trajectory, clearance_check_samples per interval [N m] (0 without a trajectory).
  double peak_torque = 0.0;
  /// The fine-resolution check found a collision (status downgraded to Failed): between samples, or
  /// by a pair that pair_activation_distance left out (a re-solve with every pair can fix the latter).
  bool collision_between_samples = false;
  /// The torque rows were left out (CollocationOptions::torque_activation_fraction) and the
  /// fine-resolution peak exceeds tau_max (status downgraded to Failed): re-solve with the rows.
  bool torque_rows_needed = false;
};

/// Structure inertia about the CoM with joints locked, I_c = sum_i (I_i + m_i |r_i|^2) over ALL
/// links of the symmetric chain (half links twice, the odd middle link once) at posture q, and its
/// gradient dI/dq (size N, may be null). O(N), no allocation apart from nothing. Requires
/// computeJacobian(model, data, q) (uses data.phi, cos/sin, p_A).
double structureInertia(const SymmetricModel& model, const SymmetricData& data, double* grad_q);

/// d(J_v qdot)/dq (2 x N) at the posture of data (computeJacobian() first). O(N): with
/// phidot_j = sum_{i>=j} c_i qdot_i,  d v_X/dq_k = -c_k sum_{j<=k} l_j cos(phi_j) phidot_j,
/// d v_Y/dq_k = -c_k sum_{j<=k} M_j l_j sin(phi_j) phidot_j. `phidot` is a size-N scratch vector.
void velocityJacobianDerivative(const SymmetricModel& model, const SymmetricData& data, const RefVecConst& qdot,
                                RefVec phidot, PlanarJacobian& dv_dq);

class CollocationProblem {
 public:
  /// \param warm_start  initial guess (any Trajectory of dimension N; typically
  ///        PathProfile(waypoints, ...).sample(...)); also used to select pairs and for the
  ///        default goal set. Throws std::invalid_argument on invalid options or sizes.
  CollocationProblem(const DockingProblem& problem, const CollocationOptions& options, const Trajectory& warm_start);
  ~CollocationProblem();
  CollocationProblem(const CollocationProblem&) = delete;
  CollocationProblem& operator=(const CollocationProblem&) = delete;

  int numVariables() const { return n_var_; }
  int numConstraints() const { return n_con_; }
  int numJacobianNonzeros() const { return static_cast<int>(jac_rows_.size()); }
  int numNodes() const { return K_; }
  int dimension() const { return N_; }
  int numActivePairs() const { return static_cast<int>(active_pairs_.size()); }
  const std::vector<int>& activePairs() const { return active_pairs_; }
  int clearanceRowBegin() const { return row_clear_; }  ///< first clearance row
  int torqueRowBegin() const { return row_torque_; }    ///< first torque row (-1: none)
  int numTorqueRows() const { return n_torque_samples_ * N_; }
  int rateRowBegin() const { return row_rate_; }  ///< first row of the rates between the knots (-1: none)
  int numRateRows() const { return row_rate_ < 0 ? 0 : (K_ - 1) * N_; }
  /// A torque limit is given and enforced, but its rows were left out because the warm start's
  /// peak torque is far below it (CollocationOptions::torque_activation_fraction).
  bool torqueRowsDeferred() const { return torque_deferred_; }
  /// tau_max = (1 - torque_headroom) max_torque of the torque rows [N m] (requires joints.max_torque).
  double torqueBound() const { return (1.0 - options_.torque_headroom) * *problem_.joints.max_torque; }
  const CollocationOptions& options() const { return options_; }
  const DockingProblem& problem() const { return problem_; }
  const SymmetricModel& model() const { return model_; }
  const VecX& startPosture() const { return q_start_; }

  // Index helpers of the layout (file comment).
  static constexpr int kTimeIndex = 0;
  int qIndex(int k, int j) const { return 1 + 3 * N_ * k + j; }
  int qdIndex(int k, int j) const { return 1 + 3 * N_ * k + N_ + j; }
  int uIndex(int k, int j) const { return 1 + 3 * N_ * k + 2 * N_ + j; }

  void variableBounds(RefVec lower, RefVec upper) const;
  void constraintBounds(RefVec lower, RefVec upper) const;
  const VecX& initialGuess() const { return x0_; }
  /// Row / column of every Jacobian nonzero (0-based), in the order jacobianValues() fills.
  const std::vector<int>& jacobianRows() const { return jac_rows_; }
  const std::vector<int>& jacobianCols() const { return jac_cols_; }

  /// The Lagrangian Hessian sigma grad^2 f + sum_r lambda_r grad^2 g_r: its lower triangle
  /// (row >= col), each entry once, in a fixed order (built on the first call, planner/collocation_hessian.cpp).
  const std::vector<int>& hessianRows();
  const std::vector<int>& hessianCols();
  int numHessianNonzeros() { return static_cast<int>(hessianRows().size()); }
  /// Its values at (x, sigma, lambda) in that order (lambda: numConstraints() multipliers). No allocation.
  void hessianValues(const double* x, double sigma, const double* lambda, double* values);

  // Callbacks: no allocation; x has size numVariables().
  double objective(const double* x);
  void objectiveGradient(const double* x, double* grad);
  void constraints(const double* x, double* g);
  void jacobianValues(const double* x, double* values);

  /// Physical objective: T [s] (Time) or p [N s] (Impact).
  double physicalObjective(const double* x);
  TerminalState contact(const double* x);
  /// Largest violation of variable bounds and constraint rows at x (unscaled).
  double maxViolation(const double* x);
  Trajectory trajectory(const double* x) const;
  /// Smallest clearance over ALL pairs along the trajectory, samples_per_interval per interval.
  double minClearance(const Trajectory& trajectory, int samples_per_interval) const;
  /// Largest |tau_j| over all joints (symmetric chain, dynamics/symmetric_dynamics.hpp) along the
  /// trajectory, samples_per_interval per interval [N m].
  double peakTorque(const Trajectory& trajectory, int samples_per_interval) const;

  /// Fills the solver-independent parts of a result at x (trajectory only when converged). A
  /// converged result whose fine-resolution clearance is negative (a collision between samples,
  /// or by a pair dropped by pair_activation_distance) is downgraded to Failed, without trajectory.
  void fillResult(const double* x, OptimizationResult& result);

 private:
  struct Work;
  struct HessianWork;
  template <class Sink> void jacobianPass(const double* x, Sink&& sink);
  template <class Sink> void hessianPass(const double* x, double sigma, const double* lambda, Sink&& sink);
  void buildHessianStructure();
  /// Terminal block (q_K-1, qd_K-1) of the Lagrangian Hessian into hess_->H (2N x 2N).
  void terminalHessian(const double* x, double sigma, const double* lambda);
  bool hasTerminalBlock() const;
  void terminalKinematics(const double* x);  ///< fills the terminal-node quantities in work_
  void terminalKinematicsAt(const RefVecConst& q, const RefVecConst& qd);
  /// The plastic capture impulse |P|^2 and its gradient into work_ (no docking axis; after the
  /// terminal kinematics; inv_mT = 1/m_T).
  void plasticImpulse(double inv_mT);
  /// scale x d2|P|^2 over (q, qd) of node K-1 added into hess_->H (after terminalKinematicsAt(q, .)).
  void plasticImpulseHessian(const RefVecConst& q, double scale);
  void buildInitialGuess(const Trajectory& warm_start);
  void selectPairs(const Trajectory& warm_start);
  void midpoint(const double* x, int k, RefVec qc) const;
  /// v_s^2 of the no-axis speed row (file comment) [m^2/s^2].
  double speedRowScale() const { return problem_.target.capture_speed_max * problem_.target.capture_speed_max; }
  /// Midpoint rate and acceleration of interval k for the torque rows (file comment).
  void midpointRates(const double* x, int k, RefVec qdc, RefVec uc) const;

  DockingProblem problem_;
  CollocationOptions options_;
  SymmetricModel model_;
  std::unique_ptr<CollisionModel> collision_;  ///< null without clearance rows
  std::unique_ptr<SymmetricDynamics> dynamics_;  ///< of the symmetric chain (torque rows, peak torque)
  std::vector<int> active_pairs_;
  int N_ = 0, K_ = 0, n_var_ = 0, n_con_ = 0;
  int row_pos_ = -1, row_align_ = -1, row_vn_ = -1, row_vt_ = -1, row_speed_ = -1, row_clear_ = -1;
  int n_clear_samples_ = 0;
  int row_torque_ = -1, n_torque_samples_ = 0;
  int row_rate_ = -1;  ///< first row of the rates between the knots (-1: none)
  bool torque_deferred_ = false;
  bool has_axis_ = false;
  double axis_ = 0.0;
  VecX q_start_, x0_;
  std::vector<int> jac_rows_, jac_cols_;
  std::unique_ptr<Work> work_;
  std::unique_ptr<HessianWork> hess_;  ///< built by the first Hessian call
};

}  // namespace symdock
