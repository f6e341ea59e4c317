// symdock — the three-stage planning pipeline (docs/physics.md §9-§12):
//   1. sampling     (planner/sampling.hpp): a certified collision-free joint path start -> goal;
//      bound        (planner/bound/time_bound.hpp, time objective only, once per plan): the certified
//                   lower bound on T for the user's capture window, reported with stage 2;
//   2. optimization (planner/collocation.hpp + ipopt_solver.hpp): the time- or impact-minimal
//                   trajectory, warm-started from the path (PathProfile at options.collocation.nodes);
//   3. validation   (planner/validation.hpp): the trajectory flown on the true asymmetric dynamics.
// Outcome (PlanStatus), first failing stage wins:
//   InfeasibleTarget  target outside the symmetric workspace, or no valid IK goal configuration
//                     (sampling status InfeasibleTarget) — the optimiser is NOT run;
//   NoPath            sampling found no path (NoPath, or an invalid start configuration);
//   NlpFailed         the optimiser did not converge (its result is kept for the report, never a plan);
//   ValidationFailed  the true-dynamics flight did not capture, or its certified clearance is < 0
//                     (a collision), or its contact normal speed is outside the user's capture window
//                     [v_min, v_max] (target.capture_speed, no tolerance) after the re-plan below;
//   Planned           otherwise: "planned" means FLOWN inside the window.
// Capture window (docs/physics.md §9: a time-optimal plan rides the window's edge, and the
// flight's closing speed differs from the plan's by the tracker's deviation delta). The optimiser
// plans inside the planned window [v_min + m_lo, v_max - m_hi] (CollocationOptions::capture_window);
// the first plan uses m = window_margin (v_max - v_min) on each side (default 1e-4: the user's
// window less Ipopt's tolerance on the speed row, which would otherwise let a tracker that flies
// the plan exactly land 1e-10 m/s outside; m_lo stays 0 when v_n = |v_rel| has no sign, no
// docking axis and v_min = 0). The tracker's
// terminal hold (validation.hpp) keeps delta at the level of the true chain's mismatch (0-3 % of
// v_n on the shipped problems, docs/benchmarks.md). When the flight lands outside the user's window,
// delta = v_n,flown - v_n,planned is measured and the plan is re-solved (at most max_window_replans
// times, default 2) with the missed side's margin
// m = max(m, window_safety_factor |delta| + window_margin (v_max - v_min))
// (default 1.5: a re-plan's own deviation differs from the one measured by well under half of it
// on the shipped problems); it fails when the margins would close the window. A plan reported as
// planned has flown inside the user's window, with no tolerance. The reported lower bound is the
// one for the USER's window (CollocationProblem computes it from the target's own window), so the
// gap includes the cost of any margin.
// Clearance. The optimiser keeps planning.clearance from the obstacles and between the links; the
// flight on the true chain deviates from the plan and can come closer. When it touches (clearance
// < 0), the drop d = min clearance planned - min clearance flown is measured and the plan is
// re-solved with the required clearance raised by window_safety_factor x d, at most
// max_window_replans times (clearance_replans, planned_clearance); the window re-plans have their
// own count. Both kinds of re-plan are warm-started from the plan they replace: only a margin or
// the clearance changed, and the previous optimum is the nearest start (fewer iterations than the
// sampled path on every problem measured, the same T; docs/benchmarks.md).
// Rates between the knots (docs/physics.md §10: the limits hold on the whole trajectory). The
// collocation bounds the rate at the knots and, by the rows on the Bezier control points of the
// Hermite spline's quadratic rate (CollocationOptions::rate_rows, collocation.hpp), everywhere in
// between; the acceleration is linear between the knots, so its knot bounds hold everywhere.
// Retiming. Ipopt keeps bounds only to ~1e-8 relative (its bound relaxation), and the
// torque is checked at fine resolution against the full max_torque. The trajectory is therefore
// slowed uniformly (Trajectory::timeScaled) by retimeFactor() of its exact peaks (Trajectory::peaks)
// and of the collocation's fine-resolution peak torque (the free-floating torques have no gravity:
// they scale exactly by 1 / s^2): s - 1 is Ipopt's relaxation, ~1e-8, unless the torque binds, or up
// to max_accel h / (4 max_rate) without the rate rows. Everything downstream (validation,
// T, contact state, the optimisation stage's constraint violation, the lower-bound gap) refers to
// the retimed plan: T grows by s, v_n (stationary target) drops by 1 / s, the geometry and the
// clearance do not change. When the retimed contact speed leaves the planned window by more than
// the solution's own constraint violation, and because of the retiming, the optimiser's window
// (CollocationOptions::capture_window) is narrowed on that side by 1.1 times the shift (plus that
// violation) and the plan re-solved once (retime_replans; the flight's re-plan budget is separate;
// PlanResult::planned_window stays the window the retimed plan must meet).
// Witness start (time objective, static target; docs/physics.md §11.5). The bound's branch and
// bound ends with a witness of its relaxation: a goal posture and the time the relaxation needs to
// reach it. When the first converged plan's T exceeds that witness time by more than
// witness_start_gap, the sampled path's goal posture is likely a poor local choice (on long chains
// the inverse-kinematics branches are a few points of an (N - 2)-dimensional goal manifold): a path
// to the witness posture is sampled (SamplingOptions::goal_posture; skipped when the posture
// collides or is near-singular), the NLP solved from it, and the plan with the smaller T kept
// (witness_start; the iterations and time count both solves).
// Rest arrival (impact objective; docs/physics.md §10): without a docking axis, with v_min = 0 and
// a static target, the impulse's minimum, zero, is attained exactly by arriving at rest, and the
// NLP is the time objective with qdot(T) = 0 (the fastest zero-impulse arrival with the structure
// at rest) instead of the impact objective's (PlanResult::rest_arrival).
// Comparison (PlanOptions::compare_resolved_rate): once the pipeline ends with any status but
// InfeasibleTarget, the symmetric resolved-rate controller is flown from the same start for
// comparison (validation.hpp compareResolvedRate); it never changes the status.
// Stages that did not run are std::nullopt. Determinism: with a sampler that stops by its own
// criterion (sampling.hpp: the first solution, or the cost threshold) or by max_iterations, the same
// options give the identical plan (Ipopt and the simulation are deterministic).
// Threads. plan() may run on any number of threads at once (shared const problems and options are
// fine); PlanOptions::solver, when given, is used by one thread at a time (one per thread), and
// on_stage is called on the planning thread. The process-wide state a plan touches is guarded
// inside the planner library:
//   - MUMPS (Ipopt's linear solver; Debian's sequential MUMPS 5.5 keeps its state in Fortran module
//     variables): every call into it is serialised by one mutex (ipopt_solver.hpp "Threads"), the
//     factorizations and solves, the instance set-up (JOB = -1) and teardown (JOB = -2) inside
//     OptimizeTNLP, and the teardown of the last solve's instance in ~IpoptSolver. The Ipopt solves
//     of concurrent plans run one at a time; sampling, the bound, the transcription and the
//     flights run in parallel;
//   - OMPL's output handler (one per process): SamplingOptions::quiet opens a counted quiet scope
//     (sampling.hpp);
//   - OMPL's seed generator (mutex-protected inside OMPL): every random source of a sampling call is
//     seeded locally from SamplingOptions::seed, so concurrent calls do not change each other's draws;
//     setGlobalSeed() is serialised and never needed by plan();
//   - the planner keeps no other mutable static state: each stage allocates its own workspaces
//     (collision, IK, bound, collocation data; a CVODES context per flight).
// So a plan computed concurrently is identical to the serial one, under the determinism condition
// above and provided no wall-clock or CPU-time limit decides the outcome (SamplingOptions::time_limit,
// ChebyshevBoundOptions::max_seconds, IpoptOptions::max_cpu_time: Ipopt 3.11 counts the whole
// process's CPU time, which concurrent threads advance). Not guarded: a program that installs its own
// OMPL output handler while a quiet sampling call runs gets it replaced when the last quiet call ends.
#pragma once

#include "planner/collocation.hpp"
#include "planner/ipopt_solver.hpp"
#include "planner/robust_certificate.hpp"
#include "planner/sampling.hpp"
#include "planner/bound/time_bound.hpp"
#include "planner/validation.hpp"
#include "problems/errors.hpp"
#include "problems/problem.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace symdock {

/// NotCertified: a robust plan (campaign/robust.hpp) whose docked rate could not be proven within its
/// budget; the nominal pipeline never returns it.
enum class PlanStatus { Planned, InfeasibleTarget, NoPath, NlpFailed, ValidationFailed, NotCertified };
/// "planned", "infeasible_target", "no_path", "nlp_failed", "validation_failed", "not_certified".
const char* toString(PlanStatus s);
/// The exit code of a plan status (docs/exit-codes.md): kExitSuccess only for Planned.
ExitCode planExitCode(PlanStatus s);

struct PlanOptions {
  PlanningSpec::Objective objective = PlanningSpec::Objective::Time;
  SamplingOptions sampling;        ///< planner name, seed, ...
  /// nodes, scheme, ...; pair_activation_distance 0.25 m by default here (the clearance rows of the
  /// pairs that come within 0.25 m along the warm start: an order of magnitude faster on the
  /// obstacle problems than every pair), self pairs within 0.5 of their shorter link's length
  /// (collocation.hpp). A result that collides at fine resolution with that
  /// selection is re-solved once with every pair. The torque rows are there when the warm start's
  /// peak torque reaches half of the limit; a result above the limit without them is re-solved once
  /// with them.
  CollocationOptions collocation = [] {
    CollocationOptions c;
    c.pair_activation_distance = 0.25;
    c.pair_activation_self_fraction = 0.5;  // self pairs: within half the shorter link's length
    c.torque_activation_fraction = 0.5;     // torque rows when the warm start reaches half the limit
    return c;
  }();
  IpoptOptions ipopt;              ///< used when `solver` is null
  /// Box budgets and gap of the lower-bound proof (time_bound.hpp; terminal_rest / terminal_posture
  /// follow `collocation`). The proof stops at a 0.1 % relaxation gap (the library's default is
  /// 0.5 %): time plans land within ~0.05 % of the relaxation's witness on the shipped N = 6
  /// problems, so a 0.5 % proof gap would dominate the reported gap. The contact search's
  /// best-first stage gives up after 10,000 boxes without progress (the library's 20,000): the
  /// same bounds on every problem measured, 30 % less bound time on the long chains
  /// (docs/benchmarks.md).
  ChebyshevBoundOptions bound = [] {
    ChebyshevBoundOptions b;
    b.relative_gap = 0.001;
    b.contact_stall_boxes = 10'000;
    return b;
  }();
  /// An Ipopt application to reuse across plans (its own options apply); null: one per plan().
  IpoptSolver* solver = nullptr;
  ValidationOptions validation;
  /// Also fly the symmetric resolved-rate controller (validation.hpp compareResolvedRate, with
  /// validation.simulator) for comparison, whenever the target is inside the workspace.
  bool compare_resolved_rate = true;
  /// Margin of the first planned window as a fraction of the user's window width, in [0, 0.5), and
  /// the floor added to a re-plan's margin (file comment "Capture window").
  double window_margin = 1e-4;
  /// Absolute margins added to the first planned window's lower and upper side [m/s] (>= 0, finite;
  /// with window_margin they must leave the window open): the robust planner's speed margins
  /// (campaign/robust.hpp, docs/physics.md §14). 0 for a nominal plan.
  double speed_margin_lo = 0.0, speed_margin_hi = 0.0;
  /// Added to planning.clearance for the optimiser [m] (>= 0, finite): the robust planner's clearance
  /// margin; PlanResult::planned_clearance includes it. 0 for a nominal plan.
  double clearance_margin = 0.0;
  /// Re-plans with a tightened window when the flight's v_n leaves the user's window (file comment).
  int max_window_replans = 2;
  /// The missed side's margin after a flight outside the window: this factor times the measured
  /// deviation |v_n,flown - v_n,planned| (file comment), >= 1.
  double window_safety_factor = 1.5;
  /// The witness start (file comment) when T > (1 + witness_start_gap) x the bound's witness time;
  /// +infinity: never. >= 0.
  double witness_start_gap = 0.02;
  /// The rest arrival (file comment) for the impact objective when its impulse minimum is an arrival
  /// at rest; false: always the impact objective's NLP.
  bool rest_arrival = true;
  /// Called when a stage finishes: (stage 1..3, one-line summary). May be empty.
  std::function<void(int stage, const std::string& line)> on_stage;
  /// Wall-clock budget of the whole plan() [s], > 0 (inf: none). A steady-clock Deadline
  /// (problems/deadline.hpp) caps the sampler's time_limit and the bound's max_seconds, stops Ipopt
  /// from its intermediate callback and the flights between samples, and is checked between the
  /// stages; when it ends before the outcome is known plan() throws BudgetError (kExitBudget)
  /// naming the budget and the stage. When it ends during the resolved-rate comparison (flown
  /// once the status is known) the comparison is left out (PlanResult::resolved_rate empty). It
  /// makes the outcome depend on the machine (file comment, "Determinism"): tests use the
  /// iteration and box budgets.
  double max_seconds = std::numeric_limits<double>::infinity();
};

struct PlanResult {
  PlanStatus status = PlanStatus::NoPath;
  std::string message;
  PlanningSpec::Objective objective = PlanningSpec::Objective::Time;
  VecX q_start;                                  ///< symmetric start posture (size N)
  std::optional<SamplingResult> sampling;
  std::optional<OptimizationResult> optimization;
  std::optional<ValidationResult> validation;
  std::optional<ResolvedRateComparison> resolved_rate;  ///< the baseline (compare_resolved_rate)
  /// Its limited variant (rate changes within max_accel dT per sample; compare_resolved_rate).
  std::optional<ResolvedRateComparison> resolved_rate_limited;
  std::optional<DockingTimeBound> bound;         ///< the bound stage (time objective only)
  /// bound->value when the stage ran and found a goal posture (a proven lower bound on T for the
  /// user's window, in every bound status); std::nullopt otherwise.
  std::optional<double> lowerBound() const {
    return bound && std::isfinite(bound->value) ? std::optional<double>(bound->value) : std::nullopt;
  }
  /// bound->scope, or why there is none.
  std::string lowerBoundScope() const {
    if (bound) return bound->scope;
    return objective == PlanningSpec::Objective::Time ? "stage not run" : "time objective only";
  }
  /// The speed window [v_min, v_max] the returned plan was optimised in (file comment) [m/s].
  Vec2 planned_window = Vec2::Zero();
  int window_replans = 0;       ///< re-plans after a flight outside the window (0..max_window_replans)
  /// Re-plans after a flight that collided (file comment "Clearance"), and the clearance the
  /// returned plan was optimised with [m] (planning.clearance when none).
  int clearance_replans = 0;
  double planned_clearance = 0.0;
  /// v_n,flown - v_n,planned of every flight that left the user's window, in order [m/s]; the
  /// missed side's margin became window_safety_factor times its |deviation| (file comment).
  std::vector<double> window_deviations;
  /// The uniform slow-down s >= 1 applied to the optimiser's solution (file comment, retimeFactor);
  /// 1 when its exact peaks were within the limits (or no converged solution).
  double retime_factor = 1.0;
  /// The plan comes from the witness start (file comment): its NLP warm-started from a path to the
  /// bound's witness posture had the smaller T.
  bool witness_start = false;
  /// The impact objective was planned as the fastest arrival at rest (PlanOptions::rest_arrival);
  /// optimization->objective is then the impulse (zero), as for any impact plan.
  bool rest_arrival = false;
  int retime_replans = 0;       ///< re-plans after a retimed contact speed left the planned window (0 or 1)
  /// The optimiser re-solved with every clearance pair (a pair left out by the activation distance
  /// collided at fine resolution).
  bool resolved_all_pairs = false;
  /// The optimiser re-solved with the torque rows (left out by the activation, the peak torque
  /// came out above the limit).
  bool resolved_torque_rows = false;
  /// The robust planner's certificate (campaign/robust.hpp planRobust); std::nullopt for a nominal
  /// plan. Status Planned with a certificate means certified; NotCertified carries how close it came.
  std::optional<RobustCertificate> robust;
  double total_time = 0.0;                       ///< wall clock of plan() [s] (planRobust: of the whole robust planner)
};

/// The smallest uniform slow-down that brings a trajectory within the joint limits (file comment):
/// s = max(1, rate / max_rate, sqrt(accel / max_accel), sqrt(torque / max_torque) when a torque
/// limit is given) times (1 + 1e-12) against round-off, and exactly 1 when every peak is within
/// its limit. Positions cannot be retimed: they are not part of it.
/// \param peaks        Trajectory::peaks() of the trajectory
/// \param peak_torque  its largest |tau| (peakTorque, or OptimizationResult::peak_torque) [N m]
double retimeFactor(const TrajectoryPeaks& peaks, double peak_torque, const JointSpec& joints);

/// Runs the pipeline (file comment). Expected failures are statuses; caller mistakes (unknown
/// sampling planner, nodes < 3, ...) throw std::invalid_argument.
PlanResult plan(const DockingProblem& problem, const PlanOptions& options = {});

}  // namespace symdock
